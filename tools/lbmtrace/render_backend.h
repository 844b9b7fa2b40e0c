#pragma once
// The one dispatch point for the render backends: the CPU reference (float or double, Embree),
// the OpenCL port (float, gpu/cl/cl_renderer.h) or the GL port (float, gpu/gl/gl_renderer.h),
// for render, ray, golden and bench render.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "common/image_io.h"
#include "common/ray_log.h"
#include "common/render_settings.h"
#include "reference/render/tracer.h"

namespace lbmtrace::cli {

/// Throws the InputError of a build without OpenCL (LBMTRACE_OPENCL=OFF) asked for it.
[[noreturn]] void throw_no_opencl();

/// Throws the InputError of a build without GL (LBMTRACE_GL=OFF) asked for it.
[[noreturn]] void throw_no_gl();

/// InputError for a backend other than reference, opencl or gl, double precision on a GPU
/// backend, or a --device for the reference. An empty precision is each backend's default.
void check_render_backend(const std::string& backend, const std::string& precision,
                          const std::string& device);

/// One frame from a GPU renderer (OpenCL or GL), with what it took.
struct GpuFrame {
    Image image;
    std::string device;            ///< the device's name
    double setup_seconds = 0.0;    ///< the renderer's construction: compile, upload, photon map
    double compile_seconds = 0.0;  ///< of it, the OpenCL compiler or the GL driver's
    double upload_seconds = 0.0;   ///< GL: of it, the fill levels' upload (GlRenderer)
    /// The first run's (seconds: its kernel and read-back).
    render::RenderStats stats;
    std::vector<double> run_seconds;  ///< every timed run's
    /// GL on llvmpipe: the most loop iterations one invocation ran (its limit is 65535); else 0.
    std::uint32_t loop_iterations = 0;
    /// GL, mesh method: "raster" where the camera rays' first hits came from the raster
    /// pipeline (GlRenderer::first_hits); else "traced".
    std::string first_hits = "traced";
};

/// Renders `values` (the fill levels of settings.volume.cells, or empty for no liquid) on the
/// OpenCL device `device`, `runs` times (>= 1). InputError when this build has no OpenCL.
GpuFrame render_opencl_frame(const RenderSettings& settings, std::span<const float> values,
                             const std::string& device, int runs = 1);

/// The same on the GL renderer (`device` as for GlContext). InputError when this build has no
/// GL, no usable context exists or the method is mesh.
GpuFrame render_gl_frame(const RenderSettings& settings, std::span<const float> values,
                         const std::string& device, int runs = 1);

/// render_opencl_frame or render_gl_frame, as `backend` ("opencl" or "gl") says.
GpuFrame render_gpu_frame(const std::string& backend, const RenderSettings& settings,
                          std::span<const float> values, const std::string& device, int runs = 1);

/// The OpenCL HistoPyramid extraction of `values` at `iso`, `runs` times (>= 1) on one context:
/// each run's seconds (the kernel compile excluded) and the triangles of the last. InputError
/// when this build has no OpenCL.
struct GpuExtraction {
    std::string device;
    std::vector<double> run_seconds;
    std::size_t triangles = 0;
};
GpuExtraction time_opencl_extraction(const glm::ivec3& cells, std::span<const float> values,
                                     double iso, int refine, NormalMode normals,
                                     const std::string& device, int runs);

/// GL: how long this process took to build the HistoPyramid's count table, once, at its first
/// extraction (gpu::gl_count_table_seconds); 0 before any, or without GL.
double gl_count_table_seconds();

/// The same for the GL HistoPyramid (gpu/gl/gl_mesh.h). InputError when this build has no GL.
GpuExtraction time_gl_extraction(const glm::ivec3& cells, std::span<const float> values, double iso,
                                 int refine, NormalMode normals, const std::string& device,
                                 int runs);

/// `ray --backend both` and the crossval compare t to this many cells (issue 4).
inline constexpr double ray_log_t_tolerance_cells = 1e-4;

/// Records sample `sample` of pixel (px, py) on the OpenCL device (InputError without OpenCL,
/// std::out_of_range for a pixel outside the image).
RayRecording record_opencl_ray(const RenderSettings& settings, std::span<const float> values,
                               const std::string& device, int px, int py, int sample);

/// The same on the GL renderer (InputError without GL).
RayRecording record_gl_ray(const RenderSettings& settings, std::span<const float> values,
                           const std::string& device, int px, int py, int sample);

}  // namespace lbmtrace::cli
