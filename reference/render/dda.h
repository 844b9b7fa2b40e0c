#pragma once
// Amanatides & Woo traversal of the dual cells a ray crosses, in order, and its two-level form
// that skips blocks of a MinMaxGrid which cannot hold the iso-surface (OpenVDB's hierarchical
// DDA). Every boundary's t comes from that plane's own coordinate, t = (plane - origin) / d,
// never by accumulation, so long rays do not drift; zero components (+0 or -0) never step, and
// no 0 * inf is formed.
#include <algorithm>
#include <cstdint>
#include <limits>
#include <optional>
#include <utility>

#include <glm/vec3.hpp>

#include "reference/render/min_max_grid.h"
#include "reference/render/volume.h"

namespace lbmtrace::render {

/// The ray the DDA walks: origin + t * direction over t in [t_min, t_max]; the direction need not
/// be a unit vector (t is the ray's own parameter). Components must be finite.
template <class T>
struct DdaRay {
    glm::vec<3, T> origin{0};
    glm::vec<3, T> direction{0};
    T t_min = 0;
    T t_max = std::numeric_limits<T>::infinity();

    glm::vec<3, T> at(T t) const { return origin + t * direction; }
};

/// A piece [t_in, t_out] of a ray's parameter range.
template <class T>
struct RaySegment {
    T t_in;
    T t_out;
};

/// One dual cell a ray crosses, over [t_in, t_out] (t_in < t_out).
template <class T>
struct DualCellCrossing {
    glm::ivec3 dual_cell;
    T t_in;
    T t_out;
};

/// What a visitor tells the walk after each dual cell.
enum class WalkControl { proceed, stop };

/// What one walk did: dual cells visited, blocks walked through and blocks skipped.
struct WalkCounts {
    std::int64_t dual_cells = 0;
    std::int64_t blocks_entered = 0;
    std::int64_t blocks_skipped = 0;
};

/// Four lanes of T and of integers as wide as T (GCC's vector extension, which Clang shares), so
/// a comparison of Reals is a mask of Integers. LatticeWalk keeps its stepping state in them.
template <class T>
struct WalkLanes;
template <>
struct WalkLanes<float> {
    using Reals = float __attribute__((vector_size(16)));
    using Integers = std::int32_t __attribute__((vector_size(16)));
};
template <>
struct WalkLanes<double> {
    using Reals = double __attribute__((vector_size(32)));
    using Integers = std::int64_t __attribute__((vector_size(32)));
};

/// Boxes whose faces lie on half-integer planes: along axis a, box i spans
/// [offset_a + i * size + 0.5, offset_a + (i + 1) * size + 0.5], for lower_a <= i < upper_a.
/// Dual cells are boxes of size 1 (offset 0); MinMaxGrid blocks are boxes of size 8 whose
/// planes are dual-cell planes, so both levels compute the same t for a shared plane.
struct WalkLattice {
    glm::ivec3 offset{0};
    int size = 1;
    glm::ivec3 lower{0};
    glm::ivec3 upper{0};
};

/// The lattice of a grid's dual cells.
inline WalkLattice dual_lattice(const DualGrid& grid) {
    return {glm::ivec3(0), 1, grid.lower, grid.upper};
}

/// The lattice of a MinMaxGrid's blocks (block b at index b).
template <class T>
WalkLattice block_lattice(const MinMaxGrid<T>& grid) {
    return {grid.dual_grid().lower, MinMaxGrid<T>::block_size, glm::ivec3(0), grid.blocks()};
}

/// The t at which the ray meets plane number `plane` of the lattice along `axis`
/// (direction[axis] != 0). Exact plane coordinate, one subtraction, one division.
template <class T>
T lattice_plane_t(const WalkLattice& lattice, int axis, int plane, const glm::vec<3, T>& origin,
                  const glm::vec<3, T>& direction) {
    const T coordinate = T(lattice.offset[axis] + plane * lattice.size) + T(0.5);
    return (coordinate - origin[axis]) / direction[axis];
}

/// The part of [t_start, t_stop] where the ray is inside the lattice's closed box; nullopt if
/// that is empty or a single point. A zero component keeps the ray in or out on that axis.
template <class T>
std::optional<RaySegment<T>> clip_to_lattice(const WalkLattice& lattice,
                                             const glm::vec<3, T>& origin,
                                             const glm::vec<3, T>& direction, T t_start, T t_stop);

/// The part of the ray's [t_min, t_max] inside the dual grid's box (see clip_to_lattice).
template <class T>
std::optional<RaySegment<T>> clip_to_grid(const DualGrid& grid, const DdaRay<T>& ray) {
    return clip_to_lattice(dual_lattice(grid), ray.origin, ray.direction, ray.t_min, ray.t_max);
}

/// Amanatides & Woo stepping through the boxes of a lattice that the ray meets over
/// [t_start, t_stop], clipped to the lattice's box. The box at the start is the one the ray
/// heads into: a point on a face starts on the side the ray moves to. Where the ray crosses an
/// edge or a corner, the tied axes step at once, so no box is visited over zero length. On an
/// axis where the direction is 0 (+0 or -0) the box holding the origin is kept; a ray lying in a
/// face plane walks the boxes on the + side of it (the last layer, in the box's upper face).
template <class T>
class LatticeWalk {
  public:
    using Vec3 = glm::vec<3, T>;

    LatticeWalk(const WalkLattice& lattice, const Vec3& origin, const Vec3& direction, T t_start,
                T t_stop) {
        start(lattice, origin, direction, t_start, t_stop);
    }
    /// A walk that is already done().
    LatticeWalk() = default;
    /// Starts this walk anew, as the constructor does.
    void start(const WalkLattice& lattice, const Vec3& origin, const Vec3& direction, T t_start,
               T t_stop);
    /// The same for a range [t_start, t_stop] (t_start < t_stop) that clip_to_lattice would keep
    /// whole, such as a part of a clipped range: skips the clip, with the same result.
    void start_inside(const WalkLattice& lattice, const Vec3& origin, const Vec3& direction,
                      T t_start, T t_stop);

    /// True once the ray has left the lattice's box or reached t_stop.
    bool done() const { return done_; }
    /// The current box and the ray's range in it.
    glm::ivec3 cell() const { return {int(cell_[0]), int(cell_[1]), int(cell_[2])}; }
    T t_in() const { return t_in_; }
    T t_out() const { return t_out_; }

    /// Steps to the next box.
    void advance() {
        if (done_) return;
        if (t_out_ >= t_stop_) {
            done_ = true;
            return;
        }
        step_from(cell_, after_plane_, t_next_, t_after_, Reals{} + t_out_);
        t_in_ = t_out_;
        t_out_ = t_out_of(t_next_);
    }

    /// Steps on from the current box while it comes before `t_limit` and `pass(cell)` holds,
    /// and returns how many boxes it stepped over. It stops at the first box that is not passed,
    /// at t_limit or when done(). The same boxes and t's as advance(), with the walk's state in
    /// locals, so a run of passed boxes costs no stores.
    template <class Pass>
    std::int64_t advance_while(Pass&& pass, T t_limit) {
        if (done_) return 0;
        Lanes cell = cell_;
        Reals after_plane = after_plane_, t_next = t_next_, t_after = t_after_;
        // t_out here is the nearest plane's t, not yet clipped to t_stop (the clip matters only
        // once t_out >= t_stop, which ends the walk), and t_exit holds it in every lane: the
        // step's critical path (compare, select, minimum) never leaves the vector registers.
        T t_in = t_in_, t_out = t_out_;
        Reals t_exit = Reals{} + t_out;
        std::int64_t passed = 0;
        bool done = false;
        while (t_in < t_limit && pass(glm::ivec3(int(cell[0]), int(cell[1]), int(cell[2])))) {
            ++passed;
            if (t_out >= t_stop_) {
                done = true;
                break;
            }
            step_from(cell, after_plane, t_next, t_after, t_exit);
            t_in = t_out;
            t_exit = lane_min(t_next);
            t_out = t_exit[0];
        }
        cell_ = cell;
        after_plane_ = after_plane;
        t_next_ = t_next;
        t_after_ = t_after;
        t_in_ = t_in;
        t_out_ = std::min(t_out, t_stop_);
        done_ = done;
        return passed;
    }

  private:
    // The stepping state in vector lanes (WalkLanes; lane 3 is padding that never
    // moves): all three axes' plane t's come from one vector division, which costs what a
    // scalar one does.
    using Reals = typename WalkLanes<T>::Reals;
    using Lanes = typename WalkLanes<T>::Integers;

    /// lattice_plane_t of each lane's plane, in one division (inf or NaN where the direction
    /// is 0; callers mask those lanes).
    Reals plane_ts(const Lanes& plane) const { return coordinate_ts(plane_coordinates(plane)); }
    /// Each lane's plane coordinate, offset + plane * size + 0.5 (exact), as lattice_plane_t
    /// forms it.
    Reals plane_coordinates(const Lanes& plane) const {
        return __builtin_convertvector(offset_ + plane * size_, Reals) + T(0.5);
    }
    /// The t at which the ray meets each lane's plane coordinate.
    Reals coordinate_ts(const Reals& coordinate) const {
        return (coordinate - origin_) / direction_;
    }
    /// The smallest lane, in every lane: two shuffles and two minimums, no lane taken out of
    /// the vector. The same value as a scalar chain of std::min, the lanes being plane t's after
    /// t_in or inf (the padding lane and still axes), never NaN; only a tie of -0 and +0 could
    /// pick another zero, and that needs two planes at t = 0 after t_in, so t_in < 0, which the
    /// tracer never passes.
    static Reals lane_min(const Reals& v) {
        const Reals halves = __builtin_shufflevector(v, v, 2, 3, 0, 1);
        const Reals m = halves < v ? halves : v;
        const Reals pairs = __builtin_shufflevector(m, m, 1, 0, 3, 2);
        return pairs < m ? pairs : m;
    }
    T t_out_of(const Reals& t_next) const { return std::min(lane_min(t_next)[0], t_stop_); }
    /// One step out of the box `cell` at t = its t_out (the smallest of `t_next`): every axis
    /// whose next plane is at t steps (ties step together), its next plane becomes the one after
    /// (`t_after`, computed a step ahead) and the plane after that is computed, lane by lane as
    /// lattice_plane_t does (so bitwise the same t's: the plane's coordinate moves by the box
    /// size, an exact sum of integers and a half, where lattice_plane_t forms it from the plane's
    /// number; the multiply and conversion left the path to the division). Without branches on
    /// the axis (which axis steps is what a branch predictor cannot guess), and with the
    /// division a step ahead, so the step's critical path is a compare, a select and a min (of
    /// the lanes, in the lanes: lane_min). An axis that does not move
    /// (direction 0, and the padding lane) has t_next = inf, never equal to the finite t.
    /// The walk never steps out of the lattice's box: its range ends at or before the ray's
    /// exit (clip_to_lattice, or start_inside's contract), and the exit plane's t is the clip's
    /// own, so the walk is done (t_out >= t_stop) before that step.
    void step_from(Lanes& cell, Reals& after_plane, Reals& t_next, Reals& t_after,
                   const Reals& t) const {
        const Lanes moves = t_next == t;
        cell += moves & step_;
        after_plane += moves ? plane_step_ : Reals{};
        const Reals after = coordinate_ts(after_plane);
        t_next = moves ? t_after : t_next;
        t_after = moves ? after : t_after;
    }

    Reals origin_{}, direction_{};
    Lanes cell_{}, step_{};
    /// Coordinate of the plane of t_after, and what it moves by in a step (the box size, up or
    /// down; 0 on a still axis and the padding lane).
    Reals after_plane_{}, plane_step_{};
    Lanes offset_{}, size_{};
    Reals t_next_{}, t_after_{};  ///< the next plane's t and the one after it, per axis
    T t_in_ = 0, t_out_ = 0, t_stop_ = 0;
    bool done_ = true;
};

extern template class LatticeWalk<float>;
extern template class LatticeWalk<double>;

/// Visits the dual cells of `grid` that the ray crosses, in order of t, until the visitor
/// returns WalkControl::stop. visit(const DualCellCrossing<T>&) -> WalkControl.
template <class T, class Visit>
WalkCounts walk_dual_cells(const DualGrid& grid, const DdaRay<T>& ray, Visit&& visit) {
    WalkCounts counts;
    for (LatticeWalk<T> walk(dual_lattice(grid), ray.origin, ray.direction, ray.t_min, ray.t_max);
         !walk.done(); walk.advance()) {
        ++counts.dual_cells;
        if (visit(DualCellCrossing<T>{walk.cell(), walk.t_in(), walk.t_out()}) == WalkControl::stop)
            break;
    }
    return counts;
}

/// As walk_dual_cells over grid.dual_grid(), but skips every block whose value range does not
/// contain `iso`. The cells visited in the other blocks, and their t ranges, are bitwise those of
/// the plain walk: a skipped block holds no cell whose corner range contains iso. Cells for which
/// skip(dual_cell) is true are counted but not visited (a finer test the caller knows, such as a
/// per-cell flag); the walk steps over a run of them without leaving its inner loop.
///
/// One plain walk over the whole grid runs alongside the block walk. Through a run of entered
/// blocks it simply goes on (block planes are dual-cell planes, so it leaves a block at the same
/// t the block walk does); only the first entered block after a skipped one restarts it.
template <class T, class Skip, class Visit>
WalkCounts walk_dual_cells(const MinMaxGrid<T>& grid, T iso, const DdaRay<T>& ray, Skip&& skip,
                           Visit&& visit) {
    WalkCounts counts;
    const std::optional<RaySegment<T>> segment = clip_to_grid(grid.dual_grid(), ray);
    if (!segment) return counts;
    const WalkLattice cells = dual_lattice(grid.dual_grid());
    LatticeWalk<T> walk;
    bool restart = true;  // the walk is not in the next entered block
    // The blocks' box holds the grid's, so the clipped segment needs no second clip.
    LatticeWalk<T> block;
    block.start_inside(block_lattice(grid), ray.origin, ray.direction, segment->t_in,
                       segment->t_out);
    const auto empty = [&](const glm::ivec3& b) { return !grid.may_contain(b, iso); };
    for (; !block.done(); block.advance()) {
        // A run of skipped blocks in the walk's locals, as the cells' run below.
        if (const std::int64_t skipped =
                block.advance_while(empty, std::numeric_limits<T>::infinity())) {
            counts.blocks_skipped += skipped;
            restart = true;
            if (block.done()) break;
        }
        ++counts.blocks_entered;
        // A restart at the block's t_in picks the cell the plain walk is in at that t: both
        // decide by comparing the same plane t's.
        if (restart) {
            walk.start_inside(cells, ray.origin, ray.direction, block.t_in(), segment->t_out);
            restart = false;
        }
        for (; !walk.done() && walk.t_in() < block.t_out(); walk.advance()) {
            counts.dual_cells += walk.advance_while(skip, block.t_out());
            if (walk.done() || !(walk.t_in() < block.t_out())) break;
            ++counts.dual_cells;
            if (visit(DualCellCrossing<T>{walk.cell(), walk.t_in(), walk.t_out()}) ==
                WalkControl::stop)
                return counts;
        }
    }
    return counts;
}

/// The same, visiting every cell of the entered blocks.
template <class T, class Visit>
WalkCounts walk_dual_cells(const MinMaxGrid<T>& grid, T iso, const DdaRay<T>& ray, Visit&& visit) {
    return walk_dual_cells(
        grid, iso, ray, [](const glm::ivec3&) { return false; }, visit);
}

}  // namespace lbmtrace::render
