#pragma once
// The `analytic` method (issue 13): the liquid as the scene describes it at step 0, the shapes
// themselves instead of a sampled volume. The liquid is the union of the scene's liquid shapes
// minus its gas shapes, within the domain box [0, n] (cells), the set whose boundary the initial
// fill's 0.5 level approximates (common/initial_state.cpp: d = 0 lies on every shape's surface
// whatever its ramp). Rays meet it exactly in double: every shape (box, sphere, half-sphere) is
// convex, so a ray is inside it over one interval with closed-form ends and normals, and the
// first end after t_near where the set's membership changes is the hit. Its normal is the exact
// outward normal of the shape whose end that is (a gas shape's negated).
//
// Cell coordinates are volume.h's; the world ray o + t d becomes (o - origin) / h + t d / h, so t
// is the same parameter in both. A scene with obstacles has no analytic liquid (their solid
// cells are voxels, not shapes): the constructor refuses it.
#include <optional>
#include <vector>

#include <glm/vec3.hpp>

#include "common/render_settings.h"
#include "common/scene.h"
#include "reference/render/liquid_surface.h"

namespace lbmtrace::render {

/// Where a ray is inside one convex shape: (t_in, t_out) with the outward normals there.
/// t_in may be -infinity and t_out +infinity (a half-space), never both missing.
struct ShapeInterval {
    double t_in = 0.0, t_out = 0.0;
    glm::dvec3 normal_in{0.0}, normal_out{0.0};
};

/// The ray o + t d (cells; d need not be unit) against one shape: nullopt when it misses or
/// only grazes it.
std::optional<ShapeInterval> shape_interval(const Shape& shape, const glm::dvec3& origin,
                                            const glm::dvec3& direction);

class AnalyticSurface final : public LiquidSurface {
  public:
    /// The liquid of `liquid` minus `gas` (cell units, as a scene's shapes) in the domain of
    /// `placement`. std::invalid_argument when `liquid` is empty or `obstacles` is not.
    AnalyticSurface(std::vector<Shape> liquid, std::vector<Shape> gas,
                    const std::vector<Shape>& obstacles, const VolumePlacement& placement);

    std::optional<LiquidHit> intersect(const glm::dvec3& origin, const glm::dvec3& direction,
                                       double t_near, double t_far) const override;
    bool contains(const glm::dvec3& world) const override;

    /// The same in cell coordinates: the first hit's t, its outward normal (unit) and whether
    /// the ray starts in the liquid.
    std::optional<LiquidHit> intersect_cells(const glm::dvec3& origin, const glm::dvec3& direction,
                                             double t_near, double t_far) const;
    /// Whether a point in cell coordinates is in the liquid.
    bool contains_cells(const glm::dvec3& p) const;

  private:
    std::vector<Shape> liquid_, gas_;
    Shape domain_;
    VolumePlacement placement_;
};

}  // namespace lbmtrace::render
