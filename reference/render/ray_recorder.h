#pragma once
// The CPU reference tracer's single-ray debugger: one pixel sample's whole path (the camera ray
// and every reflected and refracted ray it spawns) as ray_log.h events.
//
// Which way: Tracer<T> has no hook point, and rendering must not change, so the recorder
// RE-TRACES the sample beside the tracer instead of instrumenting it. It builds its own Embree
// scene of the same geometry (scene_geometry() plus the same liquid box rule as the tracer) and
// passes a recording liquid intersector per query (EmbreeScene::intersect(ray, liquid)). That
// intersector hands Embree exactly the tracer's hit, LiquidVolumeIntersector::intersect(), and
// beside it walks the same dual cells with the same functions (walk_dual_cells over the
// MinMaxGrid, Volume::corners, iso_intersect) to record each dual cell and root; a walk whose root
// differs from intersect()'s hit adds a `note` event. The recursion (depth limit, contact check,
// Fresnel split, origin offsets, Beer-Lambert) repeats tracer.cpp's steps with optics.h's
// functions in T. The radiance of a ray ending on the floor, a box or the sky is the tracer's own
// (Tracer::radiance on that ray), so shading, shadows and environment lookups are never
// re-implemented; the shadow event is the recorder's own occlusion query.
//
// What it could miss: a change to tracer.cpp's recursion that is not repeated here (the test
// compares the recorded radiance with Tracer::radiance for the same sample to catch that);
// dual cells visited by Embree's liquid callback for a query whose nearer floor or box hit wins
// are recorded although no liquid hit follows (they are what the tracer walked too); anything
// inside Tracer::surface() beyond the shadow test (caustics, when they arrive) shows only in the
// radiance, not as events.
#include <cstddef>
#include <limits>
#include <memory>
#include <vector>

#include <glm/vec3.hpp>

#include "common/camera.h"
#include "common/ray_log.h"
#include "reference/render/embree_device.h"
#include "reference/render/embree_scene.h"
#include "reference/render/tracer.h"

namespace lbmtrace::render {

/// One sample's recorded path.
struct RayRecording {
    std::vector<RayEvent> events;
    glm::dvec3 radiance{0.0};  ///< the sample's radiance, as Tracer::radiance computes it
};

template <class T>
class RayRecorder {
  public:
    /// Records paths through `tracer`'s scene; the tracer must outlive the recorder. A path of
    /// more than `max_events` events throws RayLogFull. Throws EmbreeError on Embree failure.
    explicit RayRecorder(const Tracer<T>& tracer,
                         std::size_t max_events = std::numeric_limits<std::size_t>::max());
    ~RayRecorder();
    RayRecorder(const RayRecorder&) = delete;
    RayRecorder& operator=(const RayRecorder&) = delete;

    /// The path of sample `sample` of pixel (px, py): Camera::primary_ray(px, py, sample).
    /// std::out_of_range for a pixel outside the image or a sample outside [0, spp).
    RayRecording record(int px, int py, int sample = 0) const;
    /// The path of any ray at recursion level `level` (camera ray: 1).
    RayRecording record_ray(const Ray& ray, int level = 1) const;

  private:
    glm::dvec3 trace(const Ray& ray, int level, const glm::dvec3& throughput,
                     std::optional<bool> in_liquid, BoundedRayLog& events) const;
    Hit intersect_recording(const Ray& ray, int level, BoundedRayLog& events) const;
    void record_shadow(const Hit& hit, int level, BoundedRayLog& events) const;
    glm::dvec3 leave(const glm::dvec3& point, const glm::dvec3& side_normal,
                     const glm::dvec3& direction) const;

    const Tracer<T>& tracer_;
    std::size_t max_events_;
    std::unique_ptr<EmbreeDevice> device_;
    std::unique_ptr<EmbreeScene> scene_;
};

extern template class RayRecorder<float>;
extern template class RayRecorder<double>;

}  // namespace lbmtrace::render
