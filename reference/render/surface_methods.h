#pragma once
// The baselines' liquid surfaces (issue 3, "baselines"), behind the same LiquidSurface interface
// as the exact tracer, so a frame of any method is shaded by the same Tracer code:
//
// - CastSurface: fixed-step ray casting (cast_ray, volume_cast.h) through the exact tracer's
//   volume, in cells; its normal is the central-difference normal at the hit.
// - MeshSurface: marching cubes (marching_cubes.h) on the dual grid, optionally on a 2x or 4x
//   refined grid, the mesh traced with Embree in its own scene. The hit's t is recomputed in
//   double from the triangle's plane (Embree's float t only chose the triangle); its normal is the
//   barycentric blend of the vertex normals (the triangle's own where that blend vanishes); the
//   ray starts inside when it leaves through the triangle's back (triangles wind
//   counter-clockwise seen from outside). Extraction and BVH build happen in the constructor and
//   are timed (MeshSurface::stats).
//
// Both take `contains` (the side of a point, for absorption along rays that end on the floor
// or a box) from the interpolant, as the exact tracer does.
#include <memory>
#include <optional>

#include "reference/render/embree_adapter.h"
#include "reference/render/liquid_intersector.h"
#include "reference/render/liquid_surface.h"
#include "reference/render/marching_cubes.h"
#include "reference/render/volume_cast.h"

namespace lbmtrace::render {

template <class T>
class CastSurface final : public LiquidSurface {
  public:
    /// Casts through `exact`'s volume, placement and iso value (`exact` must outlive this).
    /// std::invalid_argument for settings cast_ray rejects.
    CastSurface(const LiquidVolumeIntersector<T>& exact, const CastSettings<T>& settings);

    std::optional<LiquidHit> intersect(const glm::dvec3& origin, const glm::dvec3& direction,
                                       double t_near, double t_far) const override;
    bool contains(const glm::dvec3& world) const override { return exact_.contains(world); }

    const CastSettings<T>& settings() const { return settings_; }

  private:
    const LiquidVolumeIntersector<T>& exact_;
    CastSettings<T> settings_;
};

/// What building a MeshSurface took.
struct MeshSurfaceStats {
    MarchingCubesStats extraction;  ///< extract_seconds: marching cubes
    double bvh_seconds = 0.0;       ///< Embree scene build and commit
    std::size_t vertices = 0, triangles = 0;
    double prepare_seconds() const { return extraction.extract_seconds + bvh_seconds; }
};

template <class T>
class MeshSurface final : public LiquidSurface {
  public:
    /// Extracts the mesh of `exact`'s volume at `exact`'s iso value with `refine` (1, 2 or 4)
    /// and `normals`, and builds its BVH on `device` (both must outlive this).
    MeshSurface(const LiquidVolumeIntersector<T>& exact, const EmbreeDevice& device, int refine,
                NormalMode normals);
    ~MeshSurface() override;

    std::optional<LiquidHit> intersect(const glm::dvec3& origin, const glm::dvec3& direction,
                                       double t_near, double t_far) const override;
    bool contains(const glm::dvec3& world) const override { return exact_.contains(world); }

    const TriangleMesh& mesh() const { return mesh_; }
    const MeshSurfaceStats& stats() const { return stats_; }

  private:
    const LiquidVolumeIntersector<T>& exact_;
    TriangleMesh mesh_;
    std::unique_ptr<EmbreeMeshScene> scene_;
    MeshSurfaceStats stats_;
};

extern template class CastSurface<float>;
extern template class CastSurface<double>;
extern template class MeshSurface<float>;
extern template class MeshSurface<double>;

}  // namespace lbmtrace::render
