#pragma once
// The liquid volume's intersection in world space: the ray is mapped into cell coordinates with
// the scene's VolumePlacement, the dual cells it crosses are walked with the MinMaxGrid block
// skip, and the first root of each cell's cubic (iso_intersect) is the hit; its normal comes from
// surface_normal. Usable as the EmbreeScene's LiquidIntersector (callback()).
//
// Cell coordinates are volume.h's: cell (i, j, k) covers [i, i + 1] x [j, j + 1] x [k, k + 1].
// The world ray o + t d becomes (o - origin) / h + t d / h, so t is the same parameter in both.
#include <cstdint>
#include <optional>
#include <vector>

#include <glm/vec3.hpp>

#include "common/render_settings.h"
#include "reference/render/dda.h"
#include "reference/render/embree_adapter.h"
#include "reference/render/iso_intersect.h"
#include "reference/render/liquid_surface.h"
#include "reference/render/min_max_grid.h"
#include "reference/render/trace_events.h"
#include "reference/render/volume.h"

namespace lbmtrace::render {

/// A hit of the iso-surface, in cell coordinates.
template <class T>
struct VolumeHit {
    T t = 0;                         ///< the ray's parameter
    glm::vec<3, T> position{0};      ///< cell coordinates
    glm::ivec3 dual_cell{0};         ///< the dual cell whose cubic held the root
    glm::vec<3, T> normal{0};        ///< outward unit normal (liquid to gas)
    bool starts_inside = false;      ///< the interpolant at the ray's t_min is >= iso
    RootKind kind = RootKind::none;  ///< how iso_intersect found the root
};

/// Owns a volume and its MinMaxGrid; queries are const and thread-safe. Not movable: callback()
/// refers to this object.
template <class T>
class LiquidVolumeIntersector final : public LiquidSurface {
  public:
    using Vec3 = glm::vec<3, T>;

    /// `placement.cells` must equal the volume's cell counts (std::invalid_argument otherwise).
    /// `skip_blocks` false walks every dual cell (the block skip never changes a hit) and builds
    /// no min/max grid (min_max_grid() is then empty).
    LiquidVolumeIntersector(Volume<T> volume, const VolumePlacement& placement, T iso,
                            NormalMode normals, bool skip_blocks = true);
    LiquidVolumeIntersector(const LiquidVolumeIntersector&) = delete;
    LiquidVolumeIntersector& operator=(const LiquidVolumeIntersector&) = delete;

    const Volume<T>& volume() const { return volume_; }
    const MinMaxGrid<T>& min_max_grid() const { return min_max_; }
    const VolumePlacement& placement() const { return placement_; }
    T iso() const { return iso_; }
    NormalMode normal_mode() const { return normals_; }

    /// The first hit of the ray (cell coordinates) over [t_min, t_max]; `counts` (if given)
    /// adds the walk's dual cells and blocks.
    std::optional<VolumeHit<T>> intersect_cells(const DdaRay<T>& ray,
                                                WalkCounts* counts = nullptr) const;
    /// The same, telling `events` each dual cell walked (its t range, corners and whether it
    /// holds the iso value) and the root found (trace_events.h). Instantiated for NoRayEvents
    /// and LevelledEvents<BoundedRayLog>.
    template <class Events>
    std::optional<VolumeHit<T>> intersect_cells(const DdaRay<T>& ray, WalkCounts* counts,
                                                Events& events) const;
    /// The same for a world-space ray; the normal is the world normal (uniform scaling keeps
    /// it). Where the gradient vanishes the normal faces against the ray on entry, along it
    /// on exit.
    std::optional<LiquidHit> intersect(const glm::dvec3& origin, const glm::dvec3& direction,
                                       double t_near, double t_far) const override;
    /// The same, telling `events` the walk (as intersect_cells).
    template <class Events>
    std::optional<LiquidHit> intersect(const glm::dvec3& origin, const glm::dvec3& direction,
                                       double t_near, double t_far, Events& events) const;
    /// Whether a world point is in the liquid (the interpolant there is >= iso).
    bool contains(const glm::dvec3& world) const override;
    /// The world point in cell coordinates, in T.
    Vec3 to_cells(const glm::dvec3& world) const { return Vec3(placement_.to_cells(world)); }

  private:
    /// Index of dual cell `d` (of volume_.dual_grid(), which starts at -1) in candidates_.
    std::size_t candidate_index(const glm::ivec3& d) const {
        const glm::ivec3 n = volume_.cells() + 1, i = d + 1;
        return std::size_t(i.x) + std::size_t(n.x) * (std::size_t(i.y) + std::size_t(n.y) * i.z);
    }
    /// Whether dual cell `d` may hold the iso value: a byte per dual cell, the same test as the
    /// walk's value_range(corners), so the block-skipping walk reads one byte, not eight
    /// corners, for each cell that cannot hold the surface.
    bool may_hold_iso(const glm::ivec3& d) const { return candidates_[candidate_index(d)]; }

    Volume<T> volume_;
    MinMaxGrid<T> min_max_;
    std::vector<std::uint8_t> candidates_;  ///< with skip_blocks_: may_hold_iso per dual cell
    VolumePlacement placement_;
    T iso_;
    NormalMode normals_;
    bool skip_blocks_;
};

extern template class LiquidVolumeIntersector<float>;
extern template class LiquidVolumeIntersector<double>;

}  // namespace lbmtrace::render
