#pragma once
// The GL port of the renderer (gpu/gl/shaders/trace/*.glsl, compute shaders): the same frames as
// the reference tracer (reference/render/tracer.h) and the OpenCL port from the same render
// settings and fill levels, one invocation per pixel; the photon map traced and splatted with
// integer atomics; one sample's path as ray_log.h events, recorded by the tracer shader itself.
//
// What it covers: methods trace, cast, mesh (the GL port's own marching cubes, gl_mesh.h,
// extracted in compute shaders by dual cell and traced there, as the OpenCL port does) and
// viewspace (the paper's 2.5D approximation in two passes, gl/shaders/trace/viewspace.glsl; one
// sample per pixel, no ray log), gradient and smooth normals, point and directional lights,
// boxes, absorption, the environment map and the caustic map. Precision as the OpenCL port's: the
// walk, roots, normals and optics in float, positions between bounces in double (GLSL 4.50 has
// doubles); LBMTRACE_GL_FLOAT_ONLY=1 in the environment takes the float path.
//
// On Mesa's llvmpipe an invocation runs at most 65535 loop iterations in all (the driver then
// ends every loop silently); the shaders count theirs there, and a result that reached the
// limit is refused with InputError (gpu/gl/shaders/trace/base.glsl, "the loop guard").
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "common/caustic_map.h"
#include "common/image_io.h"
#include "common/ray_log.h"
#include "common/render_settings.h"
#include "common/render_stats.h"
#include "gpu/gl/gl_adapter.h"

namespace lbmtrace::gpu {

class GlRenderer {
  public:
    /// `volume`: the fill levels of settings.volume.cells, x fastest (empty: no liquid).
    /// `device` as for GlContext. Throws InputError for a volume of the wrong size or no usable
    /// context, std::runtime_error with the named log when a shader does not compile.
    /// `reverse_photons`: invocation k traces photon N - 1 - k (the test that the map does not
    /// depend on the order in which photons arrive).
    GlRenderer(const RenderSettings& settings, std::span<const float> volume,
               const std::string& device = "", bool reverse_photons = false);
    ~GlRenderer();
    GlRenderer(const GlRenderer&) = delete;
    GlRenderer& operator=(const GlRenderer&) = delete;

    /// The frame, RGB linear, camera.width x camera.height; stats as the OpenCL port's.
    Image render(render::RenderStats* stats = nullptr);
    /// Sample `sample` of pixel (px, py) as events; std::out_of_range outside the image.
    RayRecording record(int px, int py, int sample = 0);
    /// The paths of the photons with these indices, as the shader traces them for the map.
    std::vector<render::PhotonRecord> record_photons(std::span<const std::int64_t> photons);
    /// The viewspace method's layers of the last render(), 8 floats a pixel, x fastest: front
    /// t, front normal, back t, back normal (world units; t < 0 where the pixel's ray meets no
    /// liquid before the opaque scene, a back normal of 0 where the back layer is the opaque
    /// scene, gl/shaders/trace/viewspace.glsl). std::logic_error for any other method.
    std::vector<float> viewspace_layers();
    const render::CausticMap* caustic_map() const;
    const render::PhotonStats& photon_stats() const;
    /// On llvmpipe, the most loop iterations one invocation has run so far (the shaders count
    /// them: past 65535 the driver ends every loop, and render, record and the photon map
    /// throw InputError instead of returning a wrong result); 0 on other drivers.
    std::uint32_t most_loop_iterations() const;
    /// Seconds the driver took to compile and link this scene's programs so far.
    double compile_seconds() const;
    /// Seconds the fill levels took from the host to the driver (the buffer's upload, to
    /// glFinish): with the OpenCL simulation, the GL end of the host-copy hand-over.
    double upload_seconds() const;
    /// Whether the shaders read the fill levels from an R32F 3D texture and the min/max grid
    /// from an RG32F one (the default except on llvmpipe; LBMTRACE_GL_FILL=texture|buffer
    /// chooses) rather than from storage buffers.
    bool fill_in_texture() const;
    /// How the mesh method's camera rays find their first hits: "raster" (the raster pipeline
    /// draws the mesh, the drawn triangle is re-intersected exactly; one sample per pixel, the
    /// default there) or "traced" (walked over the dual cells as every other ray is; always so
    /// for the other methods). LBMTRACE_GL_FIRST_HITS=raster|traced chooses.
    std::string first_hits() const;
    /// With rasterised first hits, the last render()'s drawn triangle per pixel (x fastest, top
    /// row first; -1 where none covers the pixel's centre); std::logic_error otherwise.
    std::vector<std::int32_t> drawn_triangles();
    /// The mesh method's triangles as the tracer reads them: 18 floats each (3 positions, then
    /// 3 unit vertex normals, in cells); std::logic_error for any other method.
    std::vector<float> mesh_triangles();
    const GlInfo& device() const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace lbmtrace::gpu
