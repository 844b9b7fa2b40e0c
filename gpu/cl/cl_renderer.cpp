#include "gpu/cl/cl_renderer.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

#include "common/camera.h"
#include "common/errors.h"
#include "common/timing.h"
#include "gpu/cl/cl_mesh.h"
#include "gpu/trace_host.h"

namespace lbmtrace {
namespace cl_sources {
extern const char* const trace_source;
}

namespace gpu {

struct ClRenderer::Impl {
    RenderSettings settings;
    Camera camera;
    ClContext context;
    ClProgram program;
    ClKernel frame, recorder;
    ClBuffer volume, ranges, boxes, environment, map, image, counts;
    ClBuffer log_events, log_count, log_result;  ///< record()'s, made at its first call
    TraceScene scene;
    render::PhotonStats photons;
    double mesh_compile_seconds = 0;  ///< mesh method: mesh.cl's build

    ClPhotonOrder photon_order = ClPhotonOrder::by_index;

    Impl(const RenderSettings& s, const std::string& device, ClPhotonOrder order)
        : settings(s), camera(s.camera), context(device), photon_order(order) {}

    void build_photon_map();
    ClBuffer upload(const std::vector<float>& values, const std::string& what) {
        const std::size_t bytes = std::max<std::size_t>(values.size(), 4) * sizeof(float);
        ClBuffer buffer = context.allocate(bytes, what);
        if (!values.empty()) context.write(buffer, values.data(), values.size() * sizeof(float));
        return buffer;
    }
    void bind_scene(ClKernel& kernel) {
        kernel.set_arg(0, volume);
        kernel.set_arg(1, ranges);
        kernel.set_arg(2, boxes);
        kernel.set_arg(3, environment);
        kernel.set_arg(4, map);
    }
};

void ClRenderer::Impl::build_photon_map() {
    Stopwatch watch;
    const render::CausticMap& m = *scene.caustic_map;
    const std::int64_t photon_count = settings.caustics.photons;
    const std::size_t texels = std::size_t(m.texels().x) * m.texels().y;
    ClBuffer fixed = context.allocate(texels * 3 * sizeof(std::uint64_t), "the caustic map");
    ClBuffer stats = context.allocate(8 * sizeof(std::uint32_t), "the photon counters");
    ClKernel kernel = context.kernel(program, "trace_photons");
    kernel.set_arg(0, volume);
    kernel.set_arg(1, ranges);
    kernel.set_arg(2, boxes);
    kernel.set_arg(3, fixed);
    kernel.set_arg(4, stats);
    for (std::int64_t first = 0; first < photon_count; first += photons_per_launch) {
        const std::int64_t count = std::min(photons_per_launch, photon_count - first);
        kernel.set_arg(5, std::int64_t(first));
        kernel.set_arg(6, std::int64_t(count));
        kernel.set_arg(7, std::int64_t(photon_count));
        kernel.set_arg(8, std::int32_t(photon_order == ClPhotonOrder::reversed));
        const std::size_t group = 64;
        context.run(kernel, {std::size_t((count + group - 1) / group * group), 1, 1},
                    {group, 1, 1});
    }
    std::vector<std::uint64_t> values(texels * 3);
    context.read(fixed, values.data(), values.size() * sizeof(std::uint64_t));
    std::array<std::uint32_t, 8> counters{};
    context.read(stats, counters.data(), sizeof(counters));
    std::vector<float> irradiance;
    decode_photon_map(settings, scene, values, counters, irradiance, photons);
    map = upload(irradiance, "the caustic map");
    photons.seconds = watch.seconds();
}

ClRenderer::ClRenderer(const RenderSettings& settings, std::span<const float> values,
                       const std::string& device, ClPhotonOrder photon_order)
    : impl_(std::make_unique<Impl>(settings, device, photon_order)) {
    Impl& m = *impl_;
    const RenderSettings& s = m.settings;
    const glm::ivec3 cells = s.volume.cells;
    m.scene = prepare_trace_scene(s, values, "OpenCL");
    const glm::ivec3 blocks = m.scene.blocks;
    // The liquid's buffer: the fill levels, then for the mesh method its triangles by dual cell
    // (kernels/trace/mesh_intersect.cl), extracted on the device into it (cl_mesh.h).
    if (m.scene.liquid && s.tracer.method == SurfaceMethod::mesh) {
        ClBuffer fill =
            m.upload(std::vector<float>(values.begin(), values.end()), "the fill levels");
        ClMesh mesh(m.context, cells, fill, s.tracer.iso, s.tracer.mesh_refine, s.tracer.normals);
        const MeshBufferLayout layout = mesh_buffer_layout(
            std::int64_t(values.size()), mesh.dual_cells(), mesh.triangles(), "OpenCL");
        m.volume = m.context.allocate(std::size_t(layout.floats) * sizeof(float),
                                      "the fill levels and the mesh");
        m.context.write(m.volume, values.data(), values.size() * sizeof(float));
        mesh.write(m.volume, layout.cells_at, layout.triangles_at);
        m.scene.mesh_at = layout.cells_at;
        m.scene.mesh_triangles = mesh.triangles();
        m.mesh_compile_seconds = mesh.compile_seconds();
    } else {
        m.volume = m.upload(std::vector<float>(values.begin(), values.end()), "the fill levels");
    }
    const char* float_only = std::getenv("LBMTRACE_CL_FLOAT_ONLY");
    const bool force_float = float_only && *float_only && std::string(float_only) != "0";
    const std::string source = (force_float ? "#define LBMTRACE_FLOAT_ONLY 1\n" : "") +
                               trace_defines(s, m.camera, m.scene, ShaderDialect::opencl_c) +
                               cl_sources::trace_source;  // its parts' own #line directives
    m.program =
        m.context.build("trace.cl", source, "-cl-std=CL1.2 -cl-fp32-correctly-rounded-divide-sqrt");

    // The blocks' (min, max), then one bit per dual cell: may it hold the iso value
    // (kernels/trace/volume.cl, may_hold_iso).
    const std::size_t block_floats = std::size_t(blocks.x) * blocks.y * blocks.z * 2;
    const std::size_t candidate_words =
        std::size_t((m.scene.cells.x + 32) / 32) * (m.scene.cells.y + 1) * (m.scene.cells.z + 1);
    m.ranges = m.context.allocate((block_floats + (m.scene.liquid ? candidate_words : 0)) * 4,
                                  "the min/max grid and the candidate cells");
    if (m.scene.liquid) {
        ClKernel min_max = m.context.kernel(m.program, "build_min_max");
        min_max.set_arg(0, m.volume);
        min_max.set_arg(1, m.ranges);
        m.context.run(min_max,
                      {std::size_t(blocks.x), std::size_t(blocks.y), std::size_t(blocks.z)},
                      {0, 0, 0});
        ClKernel candidates = m.context.kernel(m.program, "build_candidates");
        candidates.set_arg(0, m.volume);
        candidates.set_arg(1, m.ranges);
        m.context.run(candidates, {candidate_words, 1, 1}, {0, 0, 0});
    }
    m.boxes = m.upload(m.scene.boxes, "the boxes");
    m.environment = m.upload(m.scene.environment_rgb, "the environment map");
    m.map = m.upload({}, "the caustic map");
    if (m.scene.caustics) m.build_photon_map();

    const std::size_t pixels = std::size_t(m.camera.width()) * m.camera.height();
    m.image = m.context.allocate(pixels * 3 * sizeof(float), "the frame");
    m.counts = m.context.allocate(pixels * 4 * sizeof(std::int32_t), "the ray counts");
    m.frame = m.context.kernel(m.program, "render_frame");
    m.bind_scene(m.frame);
    m.frame.set_arg(5, m.image);
    m.frame.set_arg(6, m.counts);
    m.recorder = m.context.kernel(m.program, "record_ray");
    m.bind_scene(m.recorder);
    m.context.finish();
}

ClRenderer::~ClRenderer() = default;

Image ClRenderer::render(render::RenderStats* stats) {
    Impl& m = *impl_;
    Stopwatch watch;
    const int w = m.camera.width(), h = m.camera.height();
    constexpr std::size_t tile = 8;
    const auto round_up = [](int n) { return (std::size_t(n) + tile - 1) / tile * tile; };
    m.context.run(m.frame, {round_up(w), round_up(h), 1}, {tile, tile, 1});
    Image image = frame_image(m.camera);
    m.context.read(m.image, image.pixels.data(), image.pixels.size() * sizeof(float));
    if (stats) {
        std::vector<std::int32_t> counts(std::size_t(w) * h * 4);
        m.context.read(m.counts, counts.data(), counts.size() * sizeof(std::int32_t));
        frame_stats(counts, watch.seconds(), m.scene, m.photons, *stats);
    }
    return image;
}

RayRecording ClRenderer::record(int px, int py, int sample) {
    Impl& m = *impl_;
    check_recorded_pixel(m.camera, px, py, sample);
    // The log's buffers, once per renderer (the kernel writes every event it counts, so they
    // need no clearing between samples).
    ClBuffer& events = m.log_events;
    ClBuffer& count = m.log_count;
    ClBuffer& result = m.log_result;
    if (!events) {
        events = m.context.allocate(
            std::size_t(trace_log_capacity) * trace_log_floats * sizeof(float), "the ray log");
        count = m.context.allocate(sizeof(std::int32_t), "the ray log's length");
        result = m.context.allocate(4 * sizeof(float), "the sample's radiance");
        m.recorder.set_arg(8, events);
        m.recorder.set_arg(9, std::int32_t(trace_log_capacity));
        m.recorder.set_arg(10, count);
        m.recorder.set_arg(11, result);
    }
    m.recorder.set_arg(5, std::int32_t(px));
    m.recorder.set_arg(6, std::int32_t(py));
    m.recorder.set_arg(7, std::int32_t(sample));
    m.context.run(m.recorder, {1, 1, 1}, {1, 1, 1});
    std::int32_t n = 0;
    m.context.read(count, &n, sizeof(n));
    float radiance[3];
    m.context.read(result, radiance, sizeof(radiance));
    const int kept = std::min(n, trace_log_capacity);
    std::vector<float> raw(std::size_t(std::max(kept, 0)) * trace_log_floats);
    if (kept > 0) m.context.read(events, raw.data(), raw.size() * sizeof(float));
    return decode_ray_log(n, raw, radiance, "device");
}

std::vector<render::PhotonRecord> ClRenderer::record_photons(
    std::span<const std::int64_t> photons) {
    Impl& m = *impl_;
    if (!m.scene.caustics)
        throw std::logic_error("ClRenderer::record_photons: this renderer traces no photons");
    if (photons.empty()) return {};
    constexpr std::size_t fields = photon_record_floats;
    ClBuffer list = m.context.allocate(photons.size() * sizeof(std::int64_t), "photon indices");
    m.context.write(list, photons.data(), photons.size() * sizeof(std::int64_t));
    ClBuffer records =
        m.context.allocate(photons.size() * fields * sizeof(float), "photon records");
    ClKernel kernel = m.context.kernel(m.program, "record_photons");
    kernel.set_arg(0, m.volume);
    kernel.set_arg(1, m.ranges);
    kernel.set_arg(2, m.boxes);
    kernel.set_arg(3, list);
    kernel.set_arg(4, records);
    kernel.set_arg(5, std::int64_t(photons.size()));
    const std::size_t group = 64;
    m.context.run(kernel, {(photons.size() + group - 1) / group * group, 1, 1}, {group, 1, 1});
    std::vector<float> values(photons.size() * fields);
    m.context.read(records, values.data(), values.size() * sizeof(float));
    return decode_photon_records(values);
}

const render::CausticMap* ClRenderer::caustic_map() const {
    return impl_->scene.caustic_map && impl_->scene.caustics ? &*impl_->scene.caustic_map : nullptr;
}

const render::PhotonStats& ClRenderer::photon_stats() const {
    return impl_->photons;
}

double ClRenderer::compile_seconds() const {
    return impl_->program.build_seconds() + impl_->mesh_compile_seconds;
}

const ClDeviceInfo& ClRenderer::device() const {
    return impl_->context.device();
}

}  // namespace gpu
}  // namespace lbmtrace
