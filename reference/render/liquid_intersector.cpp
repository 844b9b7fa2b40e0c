#include "reference/render/liquid_intersector.h"

#include <cmath>
#include <stdexcept>

#include <fmt/format.h>
#include <tbb/parallel_for.h>
#include <glm/geometric.hpp>

#include "reference/render/normals.h"

namespace lbmtrace::render {

namespace {

/// A walk's event of `kind` in `dual_cell` (its level is the caller's, see LevelledEvents).
RayEvent walk_event(RayEventKind kind, const glm::ivec3& dual_cell) {
    RayEvent e;
    e.kind = kind;
    e.cell = dual_cell;
    return e;
}

}  // namespace

template <class T>
LiquidVolumeIntersector<T>::LiquidVolumeIntersector(Volume<T> volume,
                                                    const VolumePlacement& placement, T iso,
                                                    NormalMode normals, bool skip_blocks)
    : volume_(std::move(volume)),
      placement_(placement),
      iso_(iso),
      normals_(normals),
      skip_blocks_(skip_blocks) {
    if (placement_.cells != volume_.cells()) {
        throw std::invalid_argument(
            fmt::format("liquid volume: {}x{}x{} cells, but the scene places {}x{}x{}",
                        volume_.cells().x, volume_.cells().y, volume_.cells().z, placement_.cells.x,
                        placement_.cells.y, placement_.cells.z));
    }
    if (!(placement_.cell_size > 0)) {
        throw std::invalid_argument("liquid volume: the cell size must be > 0");
    }
    if (!skip_blocks_) return;
    // Only the block-skipping walk reads these; the plain walk tests every cell's corners.
    min_max_.rebuild(volume_);
    const DualGrid dual = volume_.dual_grid();
    candidates_.resize(candidate_index(dual.upper - 1) + 1);
    tbb::parallel_for(dual.lower.z, dual.upper.z, [&](int k) {
        for (int j = dual.lower.y; j < dual.upper.y; ++j)
            for (int i = dual.lower.x; i < dual.upper.x; ++i) {
                const glm::ivec3 d(i, j, k);
                candidates_[candidate_index(d)] = value_range(volume_.corners(d)).contains(iso_);
            }
    });
}

template <class T>
std::optional<VolumeHit<T>> LiquidVolumeIntersector<T>::intersect_cells(const DdaRay<T>& ray,
                                                                        WalkCounts* counts) const {
    NoRayEvents none;
    return intersect_cells(ray, counts, none);
}

template <class T>
template <class Events>
std::optional<VolumeHit<T>> LiquidVolumeIntersector<T>::intersect_cells(const DdaRay<T>& ray,
                                                                        WalkCounts* counts,
                                                                        Events& events) const {
    std::optional<VolumeHit<T>> found;
    const auto visit = [&](const DualCellCrossing<T>& crossing) {
        const std::array<T, 8> corners = volume_.corners(crossing.dual_cell);
        // Without events the block-skipping walk visits only cells its candidate byte passed.
        const bool candidate =
            (!Events::enabled && skip_blocks_) || value_range(corners).contains(iso_);
        if constexpr (Events::enabled) {
            RayEvent cell = walk_event(RayEventKind::dual_cell, crossing.dual_cell);
            cell.t_in = double(crossing.t_in);
            cell.t_out = double(crossing.t_out);
            for (std::size_t i = 0; i < 8; ++i) cell.corners[i] = double(corners[i]);
            cell.candidate = candidate;
            events.push_back(std::move(cell));
        }
        if (!candidate) return WalkControl::proceed;
        // Rebased at the cell's entry point, so the cubic is well conditioned however far the
        // ray's origin is.
        const Vec3 entry = ray.at(crossing.t_in);
        const Vec3 local = entry - Volume<T>::dual_cell_origin(crossing.dual_cell);
        const Cubic<T> cubic = ray_cubic(corners, iso_, local, ray.direction, T(0));
        const T value_scale = corner_value_scale(corners, iso_);
        const T s_end = crossing.t_out - crossing.t_in;
        if constexpr (!Events::enabled) {
            // Most candidate cells hold no root along the ray; settle those without the root
            // finder (the ray log keeps the full answer, extrema included, for every cell).
            if (clear_of_zero(cubic, s_end, value_scale)) return WalkControl::proceed;
        }
        const IsoIntersection<T> root =
            iso_intersect(cubic, value_scale, ray.direction, T(0), s_end);
        if (!root.hit()) return WalkControl::proceed;
        VolumeHit<T> hit;
        hit.t = crossing.t_in + root.t;
        hit.position = ray.at(hit.t);
        hit.dual_cell = crossing.dual_cell;
        hit.kind = root.kind;
        found = hit;
        if constexpr (Events::enabled) {
            RayEvent found_root = walk_event(RayEventKind::root, crossing.dual_cell);
            found_root.t = double(hit.t);
            found_root.detail = root_kind_name(root.kind);
            events.push_back(std::move(found_root));
        }
        return WalkControl::stop;
    };
    // Without events, cells that cannot hold the iso value are stepped over inside the walk;
    // the ray log records every cell.
    const auto skip = [&](const glm::ivec3& d) {
        if constexpr (Events::enabled) {
            return false;
        } else {
            return !may_hold_iso(d);
        }
    };
    const WalkCounts walked = skip_blocks_ ? walk_dual_cells(min_max_, iso_, ray, skip, visit)
                                           : walk_dual_cells(volume_.dual_grid(), ray, visit);
    if (counts) {
        counts->dual_cells += walked.dual_cells;
        counts->blocks_entered += walked.blocks_entered;
        counts->blocks_skipped += walked.blocks_skipped;
    }
    if (!found) return found;
    found->starts_inside = volume_.sample(ray.at(ray.t_min)) >= iso_;
    Vec3 normal = surface_normal(volume_, found->dual_cell, found->position, normals_);
    if (normal == Vec3(0)) {
        const Vec3 along = glm::normalize(ray.direction);
        normal = found->starts_inside ? along : -along;
    }
    found->normal = normal;
    return found;
}

template <class T>
std::optional<LiquidHit> LiquidVolumeIntersector<T>::intersect(const glm::dvec3& origin,
                                                               const glm::dvec3& direction,
                                                               double t_near, double t_far) const {
    NoRayEvents none;
    return intersect(origin, direction, t_near, t_far, none);
}

template <class T>
template <class Events>
std::optional<LiquidHit> LiquidVolumeIntersector<T>::intersect(const glm::dvec3& origin,
                                                               const glm::dvec3& direction,
                                                               double t_near, double t_far,
                                                               Events& events) const {
    DdaRay<T> ray;
    ray.origin = to_cells(origin);
    ray.direction = Vec3(direction / placement_.cell_size);
    ray.t_min = T(t_near);
    ray.t_max = T(t_far);  // inf stays inf
    const std::optional<VolumeHit<T>> hit = intersect_cells(ray, nullptr, events);
    if (!hit) return std::nullopt;
    return LiquidHit{double(hit->t), glm::dvec3(hit->normal), hit->starts_inside};
}

template <class T>
bool LiquidVolumeIntersector<T>::contains(const glm::dvec3& world) const {
    return volume_.sample(to_cells(world)) >= iso_;
}

template class LiquidVolumeIntersector<float>;
template class LiquidVolumeIntersector<double>;

// The recording sink's walk (Tracer<T>::record); the no-op sink's is used above.
#define LBMTRACE_RECORDING_INTERSECT(T)                                                       \
    template std::optional<VolumeHit<T>> LiquidVolumeIntersector<T>::intersect_cells(         \
        const DdaRay<T>&, WalkCounts*, LevelledEvents<BoundedRayLog>&) const;                 \
    template std::optional<LiquidHit> LiquidVolumeIntersector<T>::intersect(                  \
        const glm::dvec3&, const glm::dvec3&, double, double, LevelledEvents<BoundedRayLog>&) \
        const;
LBMTRACE_RECORDING_INTERSECT(float)
LBMTRACE_RECORDING_INTERSECT(double)
#undef LBMTRACE_RECORDING_INTERSECT

}  // namespace lbmtrace::render
