#include "tools/lbmtrace/render_backend.h"

#include <fmt/format.h>

#include "common/errors.h"
#include "common/timing.h"
#if LBMTRACE_WITH_OPENCL
#include "gpu/cl/cl_mesh.h"
#include "gpu/cl/cl_renderer.h"
#endif

namespace lbmtrace::cli {

void throw_no_opencl() {
    throw InputError("--backend opencl: this build has no OpenCL (LBMTRACE_OPENCL=OFF)");
}

void check_render_backend(const std::string& backend, const std::string& precision,
                          const std::string& device) {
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
        throw InputError(fmt::format("--backend {}: expected reference or opencl", backend));
    if (!device.empty())
        throw InputError("--device " + device + ": only the opencl backend takes a device");
}

OpenClFrame render_opencl_frame(const RenderSettings& settings, std::span<const float> values,
                                const std::string& device, int runs) {
#if LBMTRACE_WITH_OPENCL
    OpenClFrame frame;
    Stopwatch setup;
    gpu::ClRenderer renderer(settings, values, device);
    frame.setup_seconds = setup.seconds();
    frame.compile_seconds = renderer.compile_seconds();
    frame.device = renderer.device().device;
    for (int run = 0; run < std::max(1, runs); ++run) {
        render::RenderStats stats;
        Image image = renderer.render(&stats);
        frame.run_seconds.push_back(stats.seconds);
        if (run > 0) continue;
        frame.image = std::move(image);
        frame.stats = stats;
    }
    return frame;
#else
    (void)settings;
    (void)values;
    (void)device;
    (void)runs;
    throw_no_opencl();
#endif
}

OpenClExtraction time_opencl_extraction(const glm::ivec3& cells, std::span<const float> values,
                                        double iso, int refine, NormalMode normals,
                                        const std::string& device, int runs) {
#if LBMTRACE_WITH_OPENCL
    ClContext context(device);
    OpenClExtraction out;
    out.device = context.device().device;
    for (int run = 0; run < std::max(1, runs); ++run) {
        const gpu::MeshSoup soup =
            gpu::extract_mesh_soup(context, cells, values, iso, refine, normals);
        out.run_seconds.push_back(soup.seconds);
        out.triangles = soup.triangles();
    }
    return out;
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

}  // namespace lbmtrace::cli
