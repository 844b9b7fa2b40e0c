#pragma once
// The OpenCL port of the renderer (gpu/cl/kernels/trace/*.cl): the same frames as the reference
// tracer (reference/render/tracer.h) from the same render settings and fill levels, in float,
// one work-item per pixel; the photon map traced and splatted on the device; and one sample's
// path as ray_log.h events, recorded by the tracer kernel itself.
//
// What it covers: methods trace, cast and mesh (the mesh is the port's own marching cubes,
// cl_mesh.h, extracted on the device by dual cell and traced there), gradient and smooth
// normals, point and directional lights, boxes, absorption, the environment map and
// the caustic map. The scene geometry is analytic on the device (no Embree). The photon map is
// built once, in the constructor, as the reference's Tracer does.
//
// Precision: the walk, the roots, normals and optics run in float. Ray origins, hit points, the
// floor and box planes and the camera ray are double where the device has cl_khr_fp64 (as the
// reference's scene is double), float where it has not; LBMTRACE_CL_FLOAT_ONLY=1 in the
// environment takes the float path anyway.
//
// Ray log: the events are the reference tracer's kinds in its order (Tracer<T>::record, tracer.h).
// Two differences in what they carry: the device walks the liquid only up to the nearest opaque
// surface (Embree may call the reference's liquid callback before or after it finds that
// surface, so the reference may list a few more dual cells past it). Neither writes `note`
// events about its walk (the reference records the walk it renders with, not a second one);
// the device writes one when its log buffer overflows.
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "common/caustic_map.h"
#include "common/image_io.h"
#include "common/ray_log.h"
#include "common/render_settings.h"
#include "common/render_stats.h"
#include "gpu/cl/opencl_adapter.h"

namespace lbmtrace::gpu {

/// The order in which the photon kernel's work-items take the photons: by index, or reversed
/// (work-item k traces photon N - 1 - k), for the test that the map does not depend on it.
enum class ClPhotonOrder { by_index, reversed };

class ClRenderer {
  public:
    /// `volume`: the fill levels of settings.volume.cells, x fastest (empty: no liquid).
    /// `device` as for choose_opencl_device. Throws InputError for a volume of the wrong size
    /// or no matching device, std::runtime_error with the build log when the
    /// kernels do not compile.
    ClRenderer(const RenderSettings& settings, std::span<const float> volume,
               const std::string& device = "",
               ClPhotonOrder photon_order = ClPhotonOrder::by_index);
    ~ClRenderer();
    ClRenderer(const ClRenderer&) = delete;
    ClRenderer& operator=(const ClRenderer&) = delete;

    /// The frame, RGB linear, camera.width x camera.height. Stats as the reference's: seconds
    /// is the frame's kernel and read-back, photons the device's photon map build.
    Image render(render::RenderStats* stats = nullptr);
    /// Sample `sample` of pixel (px, py) as events; std::out_of_range outside the image. A path
    /// with more events than the log buffer holds ends in a `note` saying so.
    RayRecording record(int px, int py, int sample = 0);

    /// The paths of the photons with these indices, as the device traces them for the map
    /// (PhotonRecord); std::logic_error when this renderer traces no photons.
    std::vector<render::PhotonRecord> record_photons(std::span<const std::int64_t> photons);
    /// The caustic map the device built, or null without one.
    const render::CausticMap* caustic_map() const;
    const render::PhotonStats& photon_stats() const;
    /// Seconds the OpenCL compiler took for this scene's programs (the tracer; mesh.cl too for
    /// the mesh method).
    double compile_seconds() const;
    const ClDeviceInfo& device() const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace lbmtrace::gpu
