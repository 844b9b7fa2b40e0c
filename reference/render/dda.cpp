#include "reference/render/dda.h"

#include <cmath>
#include <utility>

namespace lbmtrace::render {

template <class T>
std::optional<RaySegment<T>> clip_to_lattice(const WalkLattice& lattice,
                                             const glm::vec<3, T>& origin,
                                             const glm::vec<3, T>& direction, T t_start, T t_stop) {
    T t0 = t_start, t1 = t_stop;
    for (int a = 0; a < 3; ++a) {
        if (direction[a] == T(0)) {
            // Parallel to the slab (+0 or -0): inside or not, for all t. Never 0 * inf.
            const T lo = T(lattice.offset[a] + lattice.lower[a] * lattice.size) + T(0.5);
            const T hi = T(lattice.offset[a] + lattice.upper[a] * lattice.size) + T(0.5);
            if (!(origin[a] >= lo && origin[a] <= hi)) return std::nullopt;
            continue;
        }
        T t_lo = lattice_plane_t(lattice, a, lattice.lower[a], origin, direction);
        T t_hi = lattice_plane_t(lattice, a, lattice.upper[a], origin, direction);
        if (direction[a] < T(0)) std::swap(t_lo, t_hi);
        t0 = std::max(t0, t_lo);
        t1 = std::min(t1, t_hi);
    }
    if (!(t0 < t1)) return std::nullopt;
    return RaySegment<T>{t0, t1};
}

template <class T>
void LatticeWalk<T>::start(const WalkLattice& lattice, const Vec3& origin, const Vec3& direction,
                           T t_start, T t_stop) {
    const std::optional<RaySegment<T>> segment =
        clip_to_lattice(lattice, origin, direction, t_start, t_stop);
    done_ = !segment;  // start_inside sets every other member
    if (!segment) return;
    start_inside(lattice, origin, direction, segment->t_in, segment->t_out);
}

template <class T>
void LatticeWalk<T>::start_inside(const WalkLattice& lattice, const Vec3& origin,
                                  const Vec3& direction, T t_start, T t_stop) {
    lattice_ = lattice;
    origin_ = origin;
    direction_ = direction;
    exit_ = glm::ivec3(0);
    t_next_ = Vec3(std::numeric_limits<T>::infinity());
    t_in_ = t_start;
    t_stop_ = t_stop;
    for (int a = 0; a < 3; ++a) {
        const int lower = lattice.lower[a], upper = lattice.upper[a];
        const auto box_of = [&](T x) {
            const T i = std::floor((x - T(0.5) - T(lattice.offset[a])) / T(lattice.size));
            return int(std::clamp(i, T(lower), T(upper - 1)));
        };
        if (direction[a] == T(0)) {
            step_[a] = 0;
            cell_[a] = box_of(origin[a]);
            continue;  // t_next_[a] stays +inf
        }
        // The box whose entry plane the ray meets at or before t_in and whose exit plane after
        // it, decided on the same plane t's that advance() compares (not on the rounded point
        // origin + t_in * direction). A restart at any t then lands where stepping would be.
        int c = box_of(origin[a] + t_in_ * direction[a]);
        if (direction[a] > T(0)) {
            step_[a] = 1;
            exit_[a] = upper;
            while (c + 1 < upper && plane_t(a, c + 1) <= t_in_) ++c;
            while (c > lower && plane_t(a, c) > t_in_) --c;
            t_next_[a] = plane_t(a, c + 1);
        } else {
            step_[a] = -1;
            exit_[a] = lower - 1;
            while (c > lower && plane_t(a, c) <= t_in_) --c;
            while (c + 1 < upper && plane_t(a, c + 1) > t_in_) ++c;
            t_next_[a] = plane_t(a, c);
        }
        cell_[a] = c;
    }
    t_out_ = std::min(std::min(t_next_.x, t_next_.y), std::min(t_next_.z, t_stop_));
    done_ = false;
}

#define LBMTRACE_INSTANTIATE(T)                                                  \
    template std::optional<RaySegment<T>> clip_to_lattice(                       \
        const WalkLattice&, const glm::vec<3, T>&, const glm::vec<3, T>&, T, T); \
    template class LatticeWalk<T>;
LBMTRACE_INSTANTIATE(float)
LBMTRACE_INSTANTIATE(double)
#undef LBMTRACE_INSTANTIATE

}  // namespace lbmtrace::render
