#pragma once
// The liquid as the tracer and the photon map query it, whichever method finds its iso-surface
// (render_settings.h, SurfaceMethod): the exact DDA tracer (liquid_intersector.h), or one of the
// baselines, `cast` and `mesh` (surface_methods.h). Everything else about a frame (the scene,
// the optics, the shading) is the same for all three, so their images differ only by where the
// surface is found and which normal it has there.
#include <cmath>
#include <optional>

#include <glm/vec3.hpp>

#include "reference/render/embree_adapter.h"  // LiquidHit, LiquidIntersector

namespace lbmtrace::render {

class LiquidSurface {
  public:
    virtual ~LiquidSurface() = default;

    /// The first hit of the world ray origin + t direction over [t_near, t_far]: its t, the
    /// world normal (unit; where the method has none, facing against the ray on entry and along
    /// it on exit) and whether the ray started in the liquid. Const and thread-safe.
    virtual std::optional<LiquidHit> intersect(const glm::dvec3& origin,
                                               const glm::dvec3& direction, double t_near,
                                               double t_far) const = 0;
    /// Whether a world point is in the liquid.
    virtual bool contains(const glm::dvec3& world) const = 0;

    /// A LiquidIntersector calling intersect() on this object (which must outlive it).
    LiquidIntersector callback() const {
        return [this](const glm::dvec3& origin, const glm::dvec3& direction, double t_near,
                      double t_far) { return intersect(origin, direction, t_near, t_far); };
    }
};

/// The normal a method reports where its own is undefined (zero): against the ray on entry,
/// along it on exit, so that refraction still has a side.
inline glm::dvec3 fallback_normal(const glm::dvec3& normal, const glm::dvec3& direction,
                                  bool starts_inside) {
    const double length2 = normal.x * normal.x + normal.y * normal.y + normal.z * normal.z;
    if (length2 > 0) return normal;
    const double length = std::sqrt(direction.x * direction.x + direction.y * direction.y +
                                    direction.z * direction.z);
    return (starts_inside ? 1.0 : -1.0) * direction / length;
}

}  // namespace lbmtrace::render
