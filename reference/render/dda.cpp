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
    t_in_ = t_start;
    t_stop_ = t_stop;
    // Lane 3 never moves: direction 1 (its division is harmless), t_next inf.
    origin_ = Reals{origin.x, origin.y, origin.z, T(0)};
    direction_ = Reals{direction.x, direction.y, direction.z, T(1)};
    offset_ = Lanes{lattice.offset.x, lattice.offset.y, lattice.offset.z, 0};
    size_ = Lanes{lattice.size, lattice.size, lattice.size, 0};
    const Reals zero{};
    const Lanes moving = (direction_ != zero) & Lanes{-1, -1, -1, 0};
    const Lanes rising = direction_ > zero;
    // The box of the rounded point origin + t_in * direction (a zero direction adds +-0, t_in
    // being finite: the origin's box).
    Reals x = origin_ + t_in_ * direction_ - T(0.5) - __builtin_convertvector(offset_, Reals);
    if (lattice.size != 1) x /= T(lattice.size);  // x / 1 is x
    Lanes cell{}, lower{}, upper{};
    for (int a = 0; a < 3; ++a) {
        lower[a] = lattice.lower[a];
        upper[a] = lattice.upper[a];
        cell[a] = int(std::clamp(std::floor(x[a]), T(lower[a]), T(upper[a] - 1)));
    }
    // The box whose entry plane the ray meets at or before t_in and whose exit plane after it,
    // decided on the same plane t's that stepping compares (not on the rounded point), so a
    // restart at any t lands where stepping would be. The rounded point's box is that box but
    // within rounding of a plane; there a lane steps on, plane by plane, each plane's t computed
    // once as lattice_plane_t computes it (the last one compared is the box's exit plane).
    const Lanes up = rising & 1;
    Reals t_exit = plane_ts(cell + up), t_entry = plane_ts(cell + 1 - up);
    const Reals t0 = zero + t_in_;
    const Lanes more_up = cell + 1 < upper, more_down = cell > lower;
    const Lanes steps_on =
        moving & (rising ? (more_up & (t_exit <= t0)) | (more_down & (t_entry > t0))
                         : (more_down & (t_exit <= t0)) | (more_up & (t_entry > t0)));
    if (steps_on[0] | steps_on[1] | steps_on[2]) {
        // Rare: worked out in scalars and moved back into the lanes whole (lanes written one by
        // one would keep the vectors in memory on the common path too).
        int c[3] = {int(cell[0]), int(cell[1]), int(cell[2])};
        T exit[3] = {t_exit[0], t_exit[1], t_exit[2]},
          entry[3] = {t_entry[0], t_entry[1], t_entry[2]};
        for (int a = 0; a < 3; ++a) {
            if (!steps_on[a]) continue;
            const auto plane = [&](int p) {
                return lattice_plane_t(lattice, a, p, origin, direction);
            };
            const int lo = lattice.lower[a], hi = lattice.upper[a];
            int& i = c[a];
            T &out = exit[a], &in = entry[a];
            if (rising[a]) {
                while (i + 1 < hi && out <= t_in_) in = std::exchange(out, plane(++i + 1));
                while (i > lo && in > t_in_) out = std::exchange(in, plane(--i));
            } else {
                while (i > lo && out <= t_in_) in = std::exchange(out, plane(--i));
                while (i + 1 < hi && in > t_in_) out = std::exchange(in, plane(++i + 1));
            }
        }
        cell = Lanes{c[0], c[1], c[2], 0};
        t_exit = Reals{exit[0], exit[1], exit[2], t_exit[3]};
    }
    cell_ = cell;
    step_ = moving & (rising ? Lanes{} + 1 : Lanes{} - 1);
    // The plane after the next, relative to the cell: 2 up, -1 down (the cell spans planes
    // cell and cell + 1), 0 on a still axis.
    const Lanes ahead = moving & (rising ? Lanes{} + 2 : Lanes{} - 1);
    after_plane_ = plane_coordinates(cell + ahead);
    plane_step_ = __builtin_convertvector(step_ * size_, Reals);
    const Reals none = zero + std::numeric_limits<T>::infinity();
    t_next_ = moving ? t_exit : none;
    t_after_ = moving ? coordinate_ts(after_plane_) : none;
    t_out_ = t_out_of(t_next_);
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
