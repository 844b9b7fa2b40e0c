#pragma once
// The Whitted-style CPU reference tracer: camera rays into one Embree scene of floor, boxes and
// the liquid volume (a user geometry running the DDA and the exact per-cell root, see
// liquid_intersector.h), exact Fresnel splitting at the liquid into reflection and refraction
// (both traced, weighted by R and T; total internal reflection), Beer-Lambert absorption along
// the segments inside the liquid, a diffuse checkered floor and boxes under a point or
// directional light with shadow rays, and the sky colour (or environment map) for rays that
// escape.
//
// Depth is counted as other ray tracers count it: the camera ray is level 1, the rays a liquid
// hit spawns are one level deeper, and a ray past tracer.max_depth returns black. Shadow rays
// are not levels.
//
// Shadow rays treat the liquid as transparent (LiquidShadow::transparent) when the scene has no
// caustics: no refraction, no absorption on the way to the light, so the floor under the liquid
// is lit as if the liquid were not there.
//
// Caustics (settings.with_caustics() and a liquid): the constructor builds the photon map once
// (build_photon_map, photon_map.h; its time is PhotonStats::seconds, reported in RenderStats
// and not in the frame's seconds). Light that passes through the liquid is then the map's
// alone: shadow rays treat the liquid as opaque (LiquidShadow::opaque), so a floor point behind
// the liquid gets no direct light, and every floor hit (its lit, upward side, on the board)
// adds albedo / pi times the map's irradiance there to its direct light. Light is never counted
// twice: a path from the light that meets the liquid is either the shadow ray's (blocked) or a
// photon's, and a photon counts only after a specular event. Boxes get no caustic light (the
// photon map absorbs photons at boxes); the floor beyond the board neither (the map covers the
// board). Without caustics nothing of this runs and the image is the same as before, bit for
// bit.
//
// Origins after a hit: the new ray starts at normal distance eps = 1e-4 cell sizes from the hit,
// on the side it leaves towards. When the new direction is at least 0.01 (cosine) off the
// tangent plane the origin moves along the new direction by eps / cos, so a ray the surface
// does not bend (IOR 1) keeps its line exactly; otherwise it moves along the normal by eps.
//
// Absorption: Beer-Lambert applies to a ray's segment when the ray travels in the liquid. A ray
// that meets the liquid knows from the hit (starts_inside); one that meets the floor, a box or
// nothing takes it from its path: a reflected ray stays on its parent's side, a refracted one
// crosses over. Only a camera ray (or a caller's ray) asks the surface's contains() at its
// origin. (The side from the path, not from contains(), matters where they differ: the origin
// of a refracted ray lies 1e-4 cells inside the method's surface, which for cast and mesh is not
// the exact iso-surface that contains() tests.)
//
// Floor: the whole plane y = chessboard.origin.y, the board's squares on its extent and
// chessboard.outside_color beyond. The Embree scene holds the board's quad; the tracer tests the
// plane itself beside each scene query and shadow ray (with_floor_plane, floor_plane_blocks), so
// a ray that misses the board meets the floor beyond it. On the board the scene's answer stands
// (its floor hit has the plane's t), liquid resting on it included. The photon map covers the
// board only: no caustics beyond it.
//
// Contact: liquid resting on the floor or a box has its surface there too (outside samples are
// 0, so the iso-surface of a full bottom layer lies in the floor plane). A ray leaving the liquid
// is therefore checked against the opaque surfaces alone up to 2 eps past its exit point; one
// found there is what the ray hits (the liquid rests on it), not the zero-width gap between.
//
// Method (settings.tracer.method, render_settings.h): the liquid's surface is found by the exact
// DDA tracer (trace), by fixed-step casting (cast) or on the marching-cubes mesh (mesh); see
// surface_methods.h. The constructor prepares it (min/max grid; mesh extraction and BVH build)
// and times that (surface_stats()). Everything else is the same code for all three, so their
// frames differ only where the surface or its normal does. The photon map goes through the
// method's surface too. liquid() is the exact tracer's volume whatever the method.
//
// Single-ray log: radiance() and record() run the same recursion, trace(), parameterised on an
// event sink (trace_events.h). Rendering's sink is NoRayEvents, which the compiler removes;
// record() passes a BoundedRayLog, and the liquid query then hands Embree a per-query
// intersector that walks the same LiquidVolumeIntersector with that sink. So `lbmtrace ray`
// shows the path the frame was rendered with: the camera ray, each dual cell with its t range
// and corners, the root, the hit, contact, normal, Fresnel terms, the reflected and refracted
// rays with their throughput, total internal reflection, floor, box and sky leaves, shadow
// rays, absorption, the depth limit, and each ray's radiance when its subtree is done. Only
// the exact tracer (trace) walks dual cells; cast and mesh record everything else.
//
// The liquid (volume, DDA, roots, normals) and the optics run in T (float or double); scene
// queries and the radiance sums run in double. Each pixel's samples are traced and summed in a
// fixed order, and tiles of 16 x 16 pixels run on TBB, so the image is bitwise the same for any
// thread count.
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>

#include <glm/vec3.hpp>

#include "common/camera.h"
#include "common/image_io.h"
#include "common/ray_log.h"
#include "common/render_settings.h"
#include "common/render_stats.h"
#include "reference/render/embree_adapter.h"
#include "reference/render/liquid_intersector.h"
#include "reference/render/photon_map.h"
#include "reference/render/surface_methods.h"
#include "reference/render/trace_events.h"
#include "reference/render/volume.h"

namespace lbmtrace::render {

/// What preparing the liquid's surface took (once per Tracer, not per frame).
struct SurfaceStats {
    SurfaceMethod method = SurfaceMethod::trace;
    double exact_seconds = 0.0;  ///< the exact volume's min/max grid (every method has it)
    MeshSurfaceStats mesh;       ///< mesh: extraction and BVH build (zero otherwise)
    /// The method's own preparation: trace the min/max grid, cast nothing, mesh extraction and
    /// BVH build.
    double prepare_seconds() const {
        switch (method) {
            case SurfaceMethod::trace:
                return exact_seconds;
            case SurfaceMethod::cast:
            case SurfaceMethod::analytic:
            case SurfaceMethod::viewspace:
                return 0.0;
            case SurfaceMethod::mesh:
                return mesh.prepare_seconds();
        }
        return 0.0;
    }
};

/// The tile edge, in pixels.
inline constexpr int tracer_tile_size = 16;

template <class T>
class Tracer {
  public:
    /// The scene of `settings` with `volume` as its liquid (its cells must be settings.volume's
    /// cells), or with no liquid at all when `volume` is empty. Reads the environment map if
    /// the sky has one (InputError if it cannot be read). With settings.with_caustics() and a
    /// liquid, builds the photon map (on the current TBB arena). Throws EmbreeError on Embree
    /// failure.
    Tracer(const RenderSettings& settings, std::optional<Volume<T>> volume);
    ~Tracer();
    Tracer(const Tracer&) = delete;
    Tracer& operator=(const Tracer&) = delete;

    /// The frame, RGB linear, camera.width x camera.height.
    Image render(RenderStats* stats = nullptr) const;
    /// The mean radiance of one pixel's samples (as render() computes it).
    glm::dvec3 pixel(int px, int py, RayCounts& counts) const;
    /// The radiance arriving along a ray (unit direction) at recursion level `level` (camera
    /// ray: 1). `in_liquid`: whether the ray travels in the liquid, as the path that spawned it
    /// knows (see "Absorption"); empty: the liquid's contains() at the origin decides.
    glm::dvec3 radiance(const Ray& ray, int level, RayCounts& counts,
                        std::optional<bool> in_liquid = std::nullopt) const;
    /// Sample `sample` of pixel (px, py) traced by the same recursion as render(), with a
    /// recording sink (see "Single-ray log"): every step as a ray_log.h event, and the
    /// radiance. A path of more than `max_events` events throws RayLogFull; a pixel outside
    /// the image or a sample outside [0, spp) throws std::out_of_range.
    RayRecording record(int px, int py, int sample = 0,
                        std::size_t max_events = std::numeric_limits<std::size_t>::max()) const;
    /// The same for any ray at recursion level `level` (camera ray: 1).
    RayRecording record_ray(const Ray& ray, int level = 1,
                            std::size_t max_events = std::numeric_limits<std::size_t>::max()) const;
    /// The nearest surface the ray meets (no shading): what a camera ray hits first.
    Hit first_hit(const Ray& ray) const;

    const RenderSettings& settings() const { return settings_; }
    const Camera& camera() const { return camera_; }
    /// The liquid's exact volume intersector, or null when the scene has none.
    const LiquidVolumeIntersector<T>* liquid() const { return liquid_.get(); }
    /// The liquid's surface as settings.tracer.method finds it, or null without a liquid.
    const LiquidSurface* surface() const { return surface_; }
    const SurfaceStats& surface_stats() const { return surface_stats_; }
    /// The world distance origins leave a surface by (tracer_offset_cells cell sizes).
    double offset() const { return offset_; }
    /// The caustic map, or null when the tracer has none (caustics off, or no liquid).
    const CausticMap* caustic_map() const { return caustics_ ? &*caustics_ : nullptr; }
    /// The photon map's build (all zero without one).
    const PhotonStats& photon_stats() const { return photon_stats_; }

  private:
    /// The one recursion behind radiance() and record(): `throughput` is what the camera sees
    /// of this ray's radiance (events only), and `events` hears each step (trace_events.h).
    template <class Events>
    glm::dvec3 trace(const Ray& ray, int level, const glm::dvec3& throughput,
                     std::optional<bool> in_liquid, RayCounts& counts, Events& events) const;
    /// first_hit(), telling `events` the exact tracer's walk of dual cells.
    template <class Events>
    Hit intersect(const Ray& ray, int level, Events& events) const;
    glm::dvec3 sky(const glm::dvec3& direction) const;
    template <class Events>
    glm::dvec3 surface(const Hit& hit, const glm::dvec3& color, int level, RayCounts& counts,
                       Events& events) const;
    /// The light's direct irradiance at a floor or box hit, with its shadow ray.
    template <class Events>
    glm::dvec3 direct_irradiance(const Hit& hit, LiquidShadow liquid, int level, RayCounts& counts,
                                 Events& events) const;
    /// Fresnel's split at a liquid hit into the reflected and refracted rays, each traced.
    template <class Events>
    glm::dvec3 liquid_surface(const Ray& ray, const Hit& hit, int level,
                              const glm::dvec3& throughput, RayCounts& counts,
                              Events& events) const;
    glm::dvec3 leave(const glm::dvec3& point, const glm::dvec3& side_normal,
                     const glm::dvec3& direction) const;

    RenderSettings settings_;
    Camera camera_;
    double offset_;
    std::unique_ptr<LiquidVolumeIntersector<T>> liquid_;
    std::unique_ptr<EmbreeDevice> device_;
    std::unique_ptr<LiquidSurface> method_surface_;  ///< cast or mesh (refers to liquid_)
    const LiquidSurface* surface_ = nullptr;         ///< liquid_ or method_surface_
    SurfaceStats surface_stats_;
    std::unique_ptr<EmbreeScene> scene_;
    std::optional<Image> environment_;
    std::optional<CausticMap> caustics_;
    bool shade_caustics_ = false;  ///< caustics_ shades the board (not only --full-pipeline's)
    bool full_pipeline_ = false;
    PhotonStats photon_stats_;
};

extern template class Tracer<float>;
extern template class Tracer<double>;

}  // namespace lbmtrace::render
