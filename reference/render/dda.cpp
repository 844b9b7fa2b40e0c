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
    glm_origin_ = origin;
    glm_direction_ = direction;
    t_in_ = t_start;
    t_stop_ = t_stop;
    const T inf = std::numeric_limits<T>::infinity();
    // Lane 3 never moves: t_next inf, direction 1 (its division is harmless).
    origin_ = Reals{origin.x, origin.y, origin.z, T(0)};
    direction_ = Reals{direction.x, direction.y, direction.z, T(1)};
    offset_ = Lanes{lattice.offset.x, lattice.offset.y, lattice.offset.z, 0};
    size_ = Lanes{lattice.size, lattice.size, lattice.size, 0};
    // The common case in lanes: the box of the rounded point origin + t_in * direction is the
    // one the plane t's decide (below) on every axis, so the walk starts there with the planes'
    // t's from two divisions. Where it is not (the point within rounding of a plane), the scalar
    // loop below steps to it.
    {
        const Reals zero{};
        const Lanes moving = (direction_ != zero) & Lanes{-1, -1, -1, 0};
        const Lanes rising = direction_ > zero;
        // A zero direction adds +-0 (t_in is finite): the origin's box, as below.
        Reals x = origin_ + t_in_ * direction_ - T(0.5) - __builtin_convertvector(offset_, Reals);
        if (lattice.size != 1) x /= T(lattice.size);  // x / 1 is x
        Lanes cell{}, lower{}, upper{};
        for (int a = 0; a < 3; ++a) {
            lower[a] = lattice.lower[a];
            upper[a] = lattice.upper[a];
            cell[a] = int(std::clamp(std::floor(x[a]), T(lower[a]), T(upper[a] - 1)));
        }
        const Lanes up = rising & 1;
        const Reals t_exit = plane_ts(cell + up), t_entry = plane_ts(cell + 1 - up);
        const Reals t0 = zero + t_in_;
        const Lanes more_up = cell + 1 < upper, more_down = cell > lower;
        const Lanes steps_on = rising ? (more_up & (t_exit <= t0)) | (more_down & (t_entry > t0))
                                      : (more_down & (t_exit <= t0)) | (more_up & (t_entry > t0));
        const Lanes settled = ~(moving & steps_on);
        if (settled[0] & settled[1] & settled[2]) {
            cell_ = cell;
            step_ = moving & (rising ? Lanes{} + 1 : Lanes{} - 1);
            ahead_ = moving & (rising ? Lanes{} + 2 : Lanes{} - 1);
            const Reals none = zero + inf;
            t_next_ = moving ? t_exit : none;
            t_after_ = moving ? plane_ts(cell + ahead_) : none;
            t_out_ = t_out_of(t_next_);
            done_ = false;
            return;
        }
    }
    // Worked out in scalars, then moved into the lanes whole (a lane written alone would make
    // the next whole-vector load wait for the store).
    glm::ivec3 cell(0), step(0), ahead(0);
    Vec3 t_next(inf), t_after(inf);
    for (int a = 0; a < 3; ++a) {
        const int lower = lattice.lower[a], upper = lattice.upper[a];
        const auto box_of = [&](T x) {
            T i = x - T(0.5) - T(lattice.offset[a]);
            if (lattice.size != 1) i /= T(lattice.size);  // x / 1 is x
            return int(std::clamp(std::floor(i), T(lower), T(upper - 1)));
        };
        if (direction[a] == T(0)) {
            cell[a] = box_of(origin[a]);
            continue;  // t_next[a] stays +inf
        }
        // The box whose entry plane the ray meets at or before t_in and whose exit plane after
        // it, decided on the same plane t's that stepping compares (not on the rounded point
        // origin + t_in * direction). A restart at any t then lands where stepping would be.
        // Each plane's t is computed once: the last one compared is the box's exit plane.
        int c = box_of(origin[a] + t_in_ * direction[a]);
        if (direction[a] > T(0)) {
            step[a] = 1;
            ahead[a] = 2;
            T t_exit = plane_t(a, c + 1);
            while (c + 1 < upper && t_exit <= t_in_) t_exit = plane_t(a, ++c + 1);
            for (T t_entry = plane_t(a, c); c > lower && t_entry > t_in_;)
                t_exit = std::exchange(t_entry, plane_t(a, --c));
            t_next[a] = t_exit;
            t_after[a] = plane_t(a, c + 2);
        } else {
            step[a] = -1;
            ahead[a] = -1;
            T t_exit = plane_t(a, c);
            while (c > lower && t_exit <= t_in_) t_exit = plane_t(a, --c);
            for (T t_entry = plane_t(a, c + 1); c + 1 < upper && t_entry > t_in_;)
                t_exit = std::exchange(t_entry, plane_t(a, ++c + 1));
            t_next[a] = t_exit;
            t_after[a] = plane_t(a, c - 1);
        }
        cell[a] = c;
    }
    cell_ = Lanes{cell.x, cell.y, cell.z, 0};
    step_ = Lanes{step.x, step.y, step.z, 0};
    ahead_ = Lanes{ahead.x, ahead.y, ahead.z, 0};
    t_next_ = Reals{t_next.x, t_next.y, t_next.z, inf};
    t_after_ = Reals{t_after.x, t_after.y, t_after.z, inf};
    t_out_ = std::min(std::min(t_next.x, t_next.y), std::min(t_next.z, t_stop_));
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
