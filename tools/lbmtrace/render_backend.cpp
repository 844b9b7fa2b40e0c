#include "tools/lbmtrace/render_backend.h"

#include <algorithm>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>

#include "common/errors.h"
#include "common/timing.h"
#include "gpu/trace_host.h"  // MeshSoup
#if LBMTRACE_WITH_OPENCL
#include "gpu/cl/cl_mesh.h"
#include "gpu/cl/cl_renderer.h"
#endif
#if LBMTRACE_WITH_GL
#include "gpu/gl/gl_mesh.h"
#include "gpu/gl/gl_renderer.h"
#endif

namespace lbmtrace::cli {

void throw_no_opencl() {
    throw InputError("--backend opencl: this build has no OpenCL (LBMTRACE_OPENCL=OFF)");
}

void throw_no_gl() {
    throw InputError("--backend gl: this build has no GL (LBMTRACE_GL=OFF)");
}

void check_render_backend(const std::string& backend, const std::string& precision,
                          const std::string& device) {
    if (backend == "gl") {
        if (precision == "double")
            throw InputError(
                "--precision double: the GL backend renders in float only (use --backend "
                "reference for double)");
#if !LBMTRACE_WITH_GL
        throw_no_gl();
#endif
        return;
    }
    if (backend == "opencl") {
        if (precision == "double")
            throw InputError(
                "--precision double: the OpenCL backend renders in float only (use --backend "
                "reference for double)");
#if !LBMTRACE_WITH_OPENCL
        throw_no_opencl();
#endif
        return;
    }
    if (backend != "reference")
        throw InputError(fmt::format("--backend {}: expected reference, opencl or gl", backend));
    if (!device.empty())
        throw InputError("--device " + device + ": only the opencl and gl backends take a device");
}

namespace {

/// Renders `runs` frames on a constructed GPU renderer, keeping the first.
template <class Renderer>
void render_runs(Renderer& renderer, int runs, GpuFrame& frame) {
    frame.compile_seconds = renderer.compile_seconds();
    for (int run = 0; run < std::max(1, runs); ++run) {
        render::RenderStats stats;
        Image image = renderer.render(&stats);
        frame.run_seconds.push_back(stats.seconds);
        if (run > 0) continue;
        frame.image = std::move(image);
        frame.stats = stats;
    }
}

/// `runs` (>= 1) extractions' seconds and the last one's triangles.
template <class Extract>
[[maybe_unused]] GpuExtraction time_extractions(std::string device, int runs, Extract&& extract) {
    GpuExtraction out;
    out.device = std::move(device);
    for (int run = 0; run < std::max(1, runs); ++run) {
        const gpu::MeshSoup soup = extract();
        out.run_seconds.push_back(soup.seconds);
        out.triangles = soup.triangles();
    }
    return out;
}

}  // namespace

GpuFrame render_opencl_frame(const RenderSettings& settings, std::span<const float> values,
                             const std::string& device, int runs) {
#if LBMTRACE_WITH_OPENCL
    GpuFrame frame;
    Stopwatch setup;
    gpu::ClRenderer renderer(settings, values, device);
    frame.setup_seconds = setup.seconds();
    frame.device = renderer.device().device;
    render_runs(renderer, runs, frame);
    return frame;
#else
    (void)settings;
    (void)values;
    (void)device;
    (void)runs;
    throw_no_opencl();
#endif
}

GpuFrame render_gl_frame([[maybe_unused]] const RenderSettings& settings,
                         [[maybe_unused]] std::span<const float> values,
                         [[maybe_unused]] const std::string& device, [[maybe_unused]] int runs) {
#if LBMTRACE_WITH_GL
    GpuFrame frame;
    Stopwatch setup;
    gpu::GlRenderer renderer(settings, values, device);
    frame.setup_seconds = setup.seconds();
    frame.upload_seconds = renderer.upload_seconds();
    frame.device = renderer.device().renderer;
    render_runs(renderer, runs, frame);
    frame.loop_iterations = renderer.most_loop_iterations();
    frame.first_hits = renderer.first_hits();
    return frame;
#else
    throw_no_gl();
#endif
}

GpuFrame render_gpu_frame(const std::string& backend, const RenderSettings& settings,
                          std::span<const float> values, const std::string& device, int runs) {
    if (backend == "gl") return render_gl_frame(settings, values, device, runs);
    if (backend == "opencl") return render_opencl_frame(settings, values, device, runs);
    throw std::logic_error("render_gpu_frame: backend " + backend);
}

double gl_count_table_seconds() {
#if LBMTRACE_WITH_GL
    return gpu::gl_count_table_seconds();
#else
    return 0;
#endif
}

GpuExtraction time_gl_extraction([[maybe_unused]] const glm::ivec3& cells,
                                 [[maybe_unused]] std::span<const float> values,
                                 [[maybe_unused]] double iso, [[maybe_unused]] int refine,
                                 [[maybe_unused]] NormalMode normals,
                                 [[maybe_unused]] const std::string& device,
                                 [[maybe_unused]] int runs) {
#if LBMTRACE_WITH_GL
    GlContext context(device);
    return time_extractions(context.info().renderer, runs, [&] {
        return gpu::extract_gl_mesh_soup(context, cells, values, iso, refine, normals);
    });
#else
    throw_no_gl();
#endif
}

GpuExtraction time_opencl_extraction(const glm::ivec3& cells, std::span<const float> values,
                                     double iso, int refine, NormalMode normals,
                                     const std::string& device, int runs) {
#if LBMTRACE_WITH_OPENCL
    ClContext context(device);
    return time_extractions(context.device().device, runs, [&] {
        return gpu::extract_mesh_soup(context, cells, values, iso, refine, normals);
    });
#else
    (void)cells;
    (void)values;
    (void)iso;
    (void)refine;
    (void)normals;
    (void)device;
    (void)runs;
    throw_no_opencl();
#endif
}

RayRecording record_opencl_ray(const RenderSettings& settings, std::span<const float> values,
                               const std::string& device, int px, int py, int sample) {
#if LBMTRACE_WITH_OPENCL
    gpu::ClRenderer renderer(settings, values, device);
    return renderer.record(px, py, sample);
#else
    (void)settings;
    (void)values;
    (void)device;
    (void)px;
    (void)py;
    (void)sample;
    throw_no_opencl();
#endif
}

RayRecording record_gl_ray([[maybe_unused]] const RenderSettings& settings,
                           [[maybe_unused]] std::span<const float> values,
                           [[maybe_unused]] const std::string& device, [[maybe_unused]] int px,
                           [[maybe_unused]] int py, [[maybe_unused]] int sample) {
#if LBMTRACE_WITH_GL
    gpu::GlRenderer renderer(settings, values, device);
    return renderer.record(px, py, sample);
#else
    throw_no_gl();
#endif
}

}  // namespace lbmtrace::cli
