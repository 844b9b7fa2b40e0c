#include "gpu/gl/gl_renderer.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdlib>
#include <limits>
#include <optional>
#include <stdexcept>

#include <fmt/format.h>
#include <glm/geometric.hpp>

#include "common/camera.h"
#include "common/errors.h"
#include "common/timing.h"
#include "gpu/gl/gl_mesh.h"
#include "gpu/gl/gl_shaders.h"
#include "gpu/trace_host.h"

namespace lbmtrace::gpu {

namespace {

/// The storage buffer bindings of gpu/gl/shaders/README.md.
enum Binding : int {
    volume_binding = 0,
    ranges_binding = 1,
    boxes_binding = 2,
    environment_binding = 3,
    caustic_binding = 4,
    image_binding = 5,
    counts_binding = 6,
    photon_map_binding = 7,
    photon_stats_binding = 8,
    log_events_binding = 9,
    log_count_binding = 10,
    log_result_binding = 11,
    record_ids_binding = 13,
    record_out_binding = 14,
    sums_binding = 15,
    loop_guard_binding = 16,
    viewspace_layers_binding = 17,
    raster_ids_binding = 18,
    candidates_binding = 19,
};

/// The texture units of the fill levels' and the min/max grid's 3D textures, and the image unit
/// build_min_max.comp writes the grid through (trace/volume.glsl, FILL_TEXTURE).
constexpr int fill_texture_unit = 0;
constexpr int ranges_texture_unit = 1;
constexpr int ranges_image_unit = 0;

/// The invocations that share one of llvmpipe's SIMD vectors (trace/base.glsl, the loop guard):
/// its vector width over 32 bits, from the renderer's name ("llvmpipe (LLVM 15.0.6, 256 bits)");
/// 16, the widest, where the name does not say (a group of 16 holds whole vectors of 4 or 8).
int vector_lanes(const std::string& renderer) {
    const std::size_t bits = renderer.find(" bits)");
    if (bits == std::string::npos) return 16;
    std::size_t start = bits;
    while (start > 0 && std::isdigit(static_cast<unsigned char>(renderer[start - 1]))) --start;
    const int width = start < bits ? std::atoi(renderer.substr(start, bits - start).c_str()) : 0;
    return width == 128 || width == 256 || width == 512 ? width / 32 : 16;
}

/// A two-way switch from the environment: true for `yes`, false for `no`, `otherwise` where the
/// variable is unset or empty; InputError naming the variable, its value and `what` it chooses
/// for anything else.
bool environment_choice(const char* name, const char* yes, const char* no, bool otherwise,
                        const char* what) {
    const char* value = std::getenv(name);
    if (!value || !*value) return otherwise;
    const std::string choice = value;
    if (choice != yes && choice != no) {
        throw InputError(fmt::format("{}={}: expected {} or {} ({})", name, choice, yes, no, what));
    }
    return choice == yes;
}

/// gallivm's LP_MAX_TGSI_LOOP_ITERATIONS is 65535: llvmpipe ends every loop of a SIMD vector of
/// invocations once it has run 65534 iterations of all its loops together (base.glsl, "the loop
/// guard"; GlAdapter's tests: 50000 and 15534). The guard refuses on its sentinel; a limit set
/// for a test (LBMTRACE_GL_LOOP_LIMIT) stays below this.
constexpr int llvmpipe_loop_limit = 65534;

}  // namespace

struct GlRenderer::Impl {
    RenderSettings settings;
    Camera camera;
    GlContext context;
    TraceScene scene;
    std::string header;  ///< #version, extensions and the scene's defines
    std::optional<GlProgram> frame, recorder, photon_recorder;
    std::optional<GlProgram> layers_pass;  ///< viewspace: the front and back layers, then frame
    std::optional<GlProgram> raster;       ///< mesh: the first hits drawn (raster/first_hits.*)
    GlBuffer raster_ids;                   ///< per pixel the triangle drawn there, or -1
    GlBuffer volume, ranges, boxes, environment, map, image, counts, sums;
    GlBuffer candidates;  ///< the exact method's candidate bits (trace/volume.glsl)
    GlBuffer layers;      ///< viewspace: 8 floats a pixel (trace/viewspace.glsl)
    GlTexture fill;       ///< the fill levels as an R32F 3D texture (unit 0), unless in `volume`
    GlTexture ranges_texture;  ///< with `fill`: the min/max grid as RG32F (unit 1), not `ranges`
    GlBuffer loop_guard;       ///< llvmpipe: invocations at the loop limit, the largest count
    bool guard = false;        ///< the driver is llvmpipe: the shaders count their loops
    int loop_limit = 0;        ///< a lowered limit of the vectors' sums, for a test (0: none)
    std::uint32_t most_loop_iterations = 0;
    GlBuffer log_events, log_count, log_result;  ///< record()'s, made at its first call
    render::PhotonStats photons;
    double compile_seconds = 0;
    double upload_seconds = 0;  ///< the fill levels' upload, to the driver's finish
    bool reverse_photons = false;
    std::int64_t mesh_triangles_at = 0;  ///< mesh: where the triangles start in `volume` (floats)

    Impl(const RenderSettings& s, const std::string& device, bool reverse)
        : settings(s), camera(s.camera), context(device), reverse_photons(reverse) {}

    GlProgram program(const char* entry) {
        GlProgram p = context.compile(entry, header, gl_trace_program(entry));
        compile_seconds += p.build_seconds();
        return p;
    }
    GlBuffer upload(std::span<const float> values, const std::string& what) {
        GlBuffer buffer =
            context.allocate(std::max<std::size_t>(values.size(), 1) * sizeof(float), what);
        if (!values.empty()) context.write(buffer, values.data(), values.size() * sizeof(float));
        return buffer;
    }
    /// Throws when an invocation of `what` since the last check reached llvmpipe's loop limit.
    void check_loop_guard(const char* what) {
        if (!guard) return;
        std::uint32_t values[2] = {0, 0};
        context.read(loop_guard, values, sizeof(values));
        most_loop_iterations = std::max(most_loop_iterations, values[1]);
        if (values[0] == 0) return;
        const std::uint32_t zero[2] = {0, 0};
        context.write(loop_guard, zero, sizeof(zero));
        // The device cannot render this scene as asked: refused like a missing device (exit 2).
        throw InputError(fmt::format(
            "--backend gl on {}: {} invocations of {} found llvmpipe's loop count run out{} "
            "(it silently ends every loop of a SIMD vector after 65535 iterations of all its "
            "loops together, Mesa gallivm's LP_MAX_TGSI_LOOP_ITERATIONS); the result could be "
            "wrong, so none is returned. Lower the depth (--depth), the volume's resolution or "
            "the samples per pixel, or use --backend opencl",
            context.info().renderer, values[0], what,
            loop_limit > 0 ? fmt::format(" or reached the limit of {} loop iterations per "
                                         "vector set by LBMTRACE_GL_LOOP_LIMIT",
                                         loop_limit)
                           : std::string()));
    }
    void bind_scene() {
        if (guard) context.bind(loop_guard, loop_guard_binding);
        context.bind(volume, volume_binding);
        if (fill) context.bind(fill, fill_texture_unit);
        if (ranges_texture) context.bind(ranges_texture, ranges_texture_unit);
        context.bind(ranges, ranges_binding);
        context.bind(candidates, candidates_binding);
        context.bind(boxes, boxes_binding);
        context.bind(environment, environment_binding);
        context.bind(map, caustic_binding);
    }
    void build_photon_map();
    std::string choose_first_hits();
};

/// The mesh method's camera rays: their first hits from the raster pipeline (the triangles drawn
/// with a depth test, then the drawn triangle re-intersected exactly, trace/mesh_intersect.glsl)
/// wherever it can serve them, else walked like every other ray. It serves one sample per pixel
/// (the raster samples pixel centres) of a mesh the eye lies in front of (the near plane);
/// LBMTRACE_GL_FIRST_HITS=traced walks them anyway. Returns the defines the programs need, empty
/// where the rays are walked.
std::string GlRenderer::Impl::choose_first_hits() {
    const bool raster = environment_choice("LBMTRACE_GL_FIRST_HITS", "raster", "traced", true,
                                           "how the GL mesh method finds its camera rays' first "
                                           "hits");
    const RenderSettings& s = settings;
    if (!raster || !scene.liquid || s.tracer.method != SurfaceMethod::mesh ||
        scene.mesh_triangles == 0 || camera.samples_per_pixel() != 1 ||
        context.info().max_vertex_storage_blocks < 1) {
        return "";
    }
    // Camera-space depth of the dual grid's box (the triangles lie in it, in cells -1 to N).
    double nearest = std::numeric_limits<double>::infinity(), farthest = 0;
    for (int corner = 0; corner < 8; ++corner) {
        const glm::dvec3 c((corner & 1) ? s.volume.cells.x + 1 : -2,
                           (corner & 2) ? s.volume.cells.y + 1 : -2,
                           (corner & 4) ? s.volume.cells.z + 1 : -2);
        const glm::dvec3 world = s.volume.origin + s.volume.cell_size * c;
        const double z = glm::dot(world - camera.position(), camera.forward());
        nearest = std::min(nearest, z);
        farthest = std::max(farthest, z);
    }
    if (!(nearest > 0)) return "";
    return fmt::format(
        "#define RASTER_FIRST_HITS 1\n#define RASTER_NEAR {:.9e}f\n"
        "#define RASTER_FAR {:.9e}f\n",
        0.5 * nearest, 2.0 * farthest);
}

void GlRenderer::Impl::build_photon_map() {
    Stopwatch watch;
    const render::CausticMap& m = *scene.caustic_map;
    const std::int64_t photon_count = settings.caustics.photons;
    const std::size_t texels = std::size_t(m.texels().x) * m.texels().y;
    GlBuffer fixed = context.allocate(texels * 3 * sizeof(std::uint64_t), "the caustic map");
    GlBuffer stats = context.allocate(8 * sizeof(std::uint32_t), "the photon counters");
    GlProgram kernel = program("trace_photons.comp");
    bind_scene();
    context.bind(fixed, photon_map_binding);
    context.bind(stats, photon_stats_binding);
    for (std::int64_t first = 0; first < photon_count; first += photons_per_launch) {
        const std::int64_t count = std::min(photons_per_launch, photon_count - first);
        context.uniform(kernel, 0, std::int64_t(first));
        context.uniform(kernel, 1, std::int64_t(count));
        context.uniform(kernel, 2, std::int64_t(photon_count));
        context.uniform(kernel, 3, std::int32_t(reverse_photons));
        context.run(kernel, {groups_for(count, 64), 1, 1});
    }
    check_loop_guard("the photon tracer");
    std::vector<std::uint64_t> words(texels * 3);
    context.read(fixed, words.data(), words.size() * sizeof(std::uint64_t));
    std::array<std::uint32_t, 8> counters{};
    context.read(stats, counters.data(), sizeof(counters));
    std::vector<float> irradiance;
    decode_photon_map(settings, scene, words, counters, irradiance, photons);
    map = upload(irradiance, "the caustic map");
    photons.seconds = watch.seconds();
}

GlRenderer::GlRenderer(const RenderSettings& settings, std::span<const float> values,
                       const std::string& device, bool reverse_photons) {
    impl_ = std::make_unique<Impl>(settings, device, reverse_photons);
    Impl& m = *impl_;
    const RenderSettings& s = m.settings;
    m.scene = prepare_trace_scene(s, values, "GL");
    // The liquid's buffer: the fill levels, then for the mesh method its triangles by dual cell
    // (shaders/trace/mesh_intersect.glsl), extracted by the GL HistoPyramid into it (gl_mesh.h),
    // before the tracer's defines, which say where the mesh is.
    Stopwatch upload;
    if (m.scene.liquid && s.tracer.method == SurfaceMethod::mesh) {
        const GlBuffer fill = m.upload(values, "the fill levels");
        m.context.finish();
        m.upload_seconds = upload.seconds();
        GlMesh mesh(m.context, s.volume.cells, fill, s.tracer.iso, s.tracer.mesh_refine,
                    s.tracer.normals);
        const MeshBufferLayout layout = mesh_buffer_layout(
            std::int64_t(values.size()), mesh.dual_cells(), mesh.triangles(), "GL");
        m.volume = m.context.allocate_unset(std::size_t(layout.floats) * sizeof(float),
                                            "the fill levels and the mesh");
        m.context.write(m.volume, values.data(), values.size() * sizeof(float));
        mesh.write(m.volume, layout.cells_at, layout.triangles_at);
        m.scene.mesh_at = layout.cells_at;
        m.mesh_triangles_at = layout.triangles_at;
        m.scene.mesh_triangles = mesh.triangles();
        m.compile_seconds += mesh.compile_seconds();
    }
    // The fill levels and the min/max grid as 3D textures (texel fetches), except on llvmpipe,
    // where the storage buffers are as fast or faster (bench render --backend gl: trace 694
    // against 697 ms, cast 9.9 against 4.7 s); LBMTRACE_GL_FILL=texture or buffer chooses. A
    // volume past the driver's 3D texture size stays in the buffers.
    const bool llvmpipe = m.context.info().renderer.find("llvmpipe") != std::string::npos;
    bool in_texture = environment_choice("LBMTRACE_GL_FILL", "texture", "buffer", !llvmpipe,
                                         "where the GL tracer keeps the fill levels");
    const glm::ivec3 cells = s.volume.cells;
    const int texture_limit = m.context.info().max_3d_texture_size;
    in_texture = in_texture && m.scene.liquid && cells.x <= texture_limit &&
                 cells.y <= texture_limit && cells.z <= texture_limit;
    if (in_texture) {
        Stopwatch texture;
        m.fill = m.context.texture_3d(cells, values.data(), "the fill levels");
        m.context.finish();
        if (s.tracer.method == SurfaceMethod::mesh) m.upload_seconds += texture.seconds();
    }
    if (!(m.scene.liquid && s.tracer.method == SurfaceMethod::mesh)) {
        m.volume = in_texture ? m.upload({}, "the volume buffer (empty: the fill is a texture)")
                              : m.upload(values, "the fill levels");
        m.context.finish();
        m.upload_seconds = upload.seconds();
    }
    const char* float_only = std::getenv("LBMTRACE_GL_FLOAT_ONLY");
    const bool force_float = float_only && *float_only && std::string(float_only) != "0";
    m.guard = llvmpipe;
    // LBMTRACE_GL_LOOP_LIMIT sets a limit of the vectors' sums below the driver's, for the test
    // of the refusal (otherwise the guard refuses on its sentinel alone: trace/base.glsl).
    if (const char* limit = std::getenv("LBMTRACE_GL_LOOP_LIMIT"); limit && m.guard) {
        m.loop_limit = std::clamp(std::atoi(limit), 1, llvmpipe_loop_limit);
    }
    // [0] invocations at the limit, [1] the largest vector's count, [2] the sentinel's 2
    // iterations (trace/base.glsl).
    m.loop_guard = m.context.allocate(3 * sizeof(std::uint32_t), "the loop guard");
    const std::uint32_t sentinel = 2;
    m.context.write(m.loop_guard, &sentinel, sizeof(sentinel), 2 * sizeof(std::uint32_t));
    const std::string raster_defines = m.choose_first_hits();
    m.header = gl_trace_header() + (force_float ? "#define LBMTRACE_FLOAT_ONLY 1\n" : "") +
               raster_defines + (in_texture ? "#define FILL_TEXTURE 1\n" : "") +
               (m.guard ? fmt::format("#define LOOP_GUARD 1\n#define LOOP_LIMIT {}\n#define "
                                      "LOOP_LANES {}\n",
                                      m.loop_limit, vector_lanes(m.context.info().renderer))
                        : std::string()) +
               trace_defines(s, m.camera, m.scene, ShaderDialect::glsl);

    const glm::ivec3 blocks = m.scene.blocks;
    // The min/max grid goes where the fill levels go: a storage buffer, or an RG32F texture
    // written through an image (build_min_max.comp).
    if (in_texture) {
        m.ranges_texture = m.context.texture_3d(blocks, nullptr, "the min/max grid", 2);
        m.ranges = m.context.allocate(4, "the min/max buffer (unused: the grid is a texture)");
    } else {
        m.ranges = m.context.allocate(
            std::size_t(blocks.x) * blocks.y * blocks.z * 2 * sizeof(float), "the min/max grid");
    }
    // One bit a dual cell, -1 .. N - 1 per axis: (N_x + 32) / 32 words a row (trace/volume.glsl);
    // only the exact method's walk reads them.
    const bool exact = m.scene.liquid && s.tracer.method != SurfaceMethod::cast &&
                       s.tracer.method != SurfaceMethod::mesh;
    const std::size_t candidate_words =
        exact ? std::size_t((cells.x + 32) / 32) * (cells.y + 1) * (cells.z + 1) : 1;
    m.candidates = m.context.allocate(candidate_words * sizeof(std::uint32_t),
                                      "the candidate bits of the dual cells");
    m.boxes = m.upload(m.scene.boxes, "the boxes");
    m.environment = m.upload(m.scene.environment_rgb, "the environment map");
    m.map = m.upload({}, "the caustic map");
    if (m.scene.liquid) {
        GlProgram min_max = m.program("build_min_max.comp");
        m.bind_scene();
        if (m.ranges_texture) m.context.bind_image(m.ranges_texture, ranges_image_unit);
        m.context.run(min_max,
                      {groups_for(blocks.x, 4), groups_for(blocks.y, 4), groups_for(blocks.z, 4)});
    }
    if (exact) {
        GlProgram candidates = m.program("build_candidates.comp");
        m.bind_scene();
        m.context.run(candidates, {groups_for(std::int64_t(candidate_words), 64), 1, 1});
    }
    if (m.scene.caustics) m.build_photon_map();

    const std::size_t pixels = std::size_t(m.camera.width()) * m.camera.height();
    m.image = m.context.allocate(pixels * 3 * sizeof(float), "the frame");
    m.counts = m.context.allocate(pixels * 4 * sizeof(std::int32_t), "the ray counts");
    m.sums = m.context.allocate(pixels * 3 * sizeof(float), "the pixels' sums of samples");
    // The view-space method renders in two passes (trace/viewspace.glsl); with no liquid it is
    // the trace method's frame.
    if (s.tracer.method == SurfaceMethod::viewspace && m.scene.liquid) {
        m.layers = m.context.allocate(pixels * 8 * sizeof(float), "the view-space layers");
        m.layers_pass = m.program("viewspace_layers.comp");
        m.frame = m.program("viewspace_frame.comp");
    } else {
        m.frame = m.program("trace_frame.comp");
    }
    if (!raster_defines.empty()) {
        m.raster = m.context.compile_raster("the mesh's first hits (raster)", m.header,
                                            gl_raster_vertex(), gl_raster_fragment());
        m.compile_seconds += m.raster->build_seconds();
        m.raster_ids = m.context.allocate(pixels * sizeof(std::int32_t), "the drawn triangles");
    }
    m.context.finish();
}

GlRenderer::~GlRenderer() = default;

Image GlRenderer::render(render::RenderStats* stats) {
    Impl& m = *impl_;
    Stopwatch watch;
    const int w = m.camera.width(), h = m.camera.height();
    m.bind_scene();
    m.context.bind(m.image, image_binding);
    m.context.bind(m.counts, counts_binding);
    m.context.bind(m.sums, sums_binding);
    if (m.raster) {
        m.context.draw_ids(*m.raster, 3 * m.scene.mesh_triangles, w, h, m.raster_ids);
        m.context.bind(m.raster_ids, raster_ids_binding);
    }
    if (m.layers_pass) {
        m.context.bind(m.layers, viewspace_layers_binding);
        m.context.run(*m.layers_pass, {groups_for(w, 8), groups_for(h, 8), 1});
        m.context.run(*m.frame, {groups_for(w, 8), groups_for(h, 8), 1});
    }
    // One dispatch per sample, in order (trace_frame.comp says why).
    for (int sample = 0; !m.layers_pass && sample < m.camera.samples_per_pixel(); ++sample) {
        m.context.uniform(*m.frame, 0, std::int32_t(sample));
        m.context.run(*m.frame, {groups_for(w, 8), groups_for(h, 8), 1});
    }
    m.check_loop_guard("the frame");
    Image image = frame_image(m.camera);
    m.context.read(m.image, image.pixels.data(), image.pixels.size() * sizeof(float));
    if (stats) {
        std::vector<std::int32_t> counts(std::size_t(w) * h * 4);
        m.context.read(m.counts, counts.data(), counts.size() * sizeof(std::int32_t));
        frame_stats(counts, watch.seconds(), m.scene, m.photons, *stats);
    }
    return image;
}

RayRecording GlRenderer::record(int px, int py, int sample) {
    Impl& m = *impl_;
    check_recorded_pixel(m.camera, px, py, sample);
    if (m.settings.tracer.method == SurfaceMethod::viewspace) {
        throw InputError(
            "ray --backend gl: the ray log records the trace method's path; the viewspace "
            "method has none");
    }
    if (!m.recorder) {
        m.recorder = m.program("record_ray.comp");
        m.log_events = m.context.allocate(
            std::size_t(trace_log_capacity) * trace_log_floats * sizeof(float), "the ray log");
        m.log_count = m.context.allocate(sizeof(std::int32_t), "the ray log's length");
        m.log_result = m.context.allocate(4 * sizeof(float), "the sample's radiance");
    }
    m.bind_scene();
    m.context.bind(m.log_events, log_events_binding);
    m.context.bind(m.log_count, log_count_binding);
    m.context.bind(m.log_result, log_result_binding);
    m.context.uniform(*m.recorder, 0, std::int32_t(px));
    m.context.uniform(*m.recorder, 1, std::int32_t(py));
    m.context.uniform(*m.recorder, 2, std::int32_t(sample));
    m.context.uniform(*m.recorder, 3, std::int32_t(trace_log_capacity));
    m.context.run(*m.recorder, {1, 1, 1});
    m.check_loop_guard("the ray recorder");
    std::int32_t n = 0;
    m.context.read(m.log_count, &n, sizeof(n));
    float radiance[3];
    m.context.read(m.log_result, radiance, sizeof(radiance));
    const int kept = std::min(n, trace_log_capacity);
    std::vector<float> raw(std::size_t(std::max(kept, 0)) * trace_log_floats);
    if (kept > 0) m.context.read(m.log_events, raw.data(), raw.size() * sizeof(float));
    return decode_ray_log(n, raw, radiance, "GL shader");
}

std::vector<render::PhotonRecord> GlRenderer::record_photons(
    std::span<const std::int64_t> photons) {
    Impl& m = *impl_;
    if (!m.scene.caustics)
        throw std::logic_error("GlRenderer::record_photons: this renderer traces no photons");
    if (photons.empty()) return {};
    if (!m.photon_recorder) m.photon_recorder = m.program("record_photons.comp");
    GlBuffer list = m.context.allocate(photons.size() * sizeof(std::int64_t), "photon indices");
    m.context.write(list, photons.data(), photons.size() * sizeof(std::int64_t));
    GlBuffer records =
        m.context.allocate(photons.size() * photon_record_floats * sizeof(float), "photon records");
    m.bind_scene();
    m.context.bind(list, record_ids_binding);
    m.context.bind(records, record_out_binding);
    m.context.uniform(*m.photon_recorder, 0, std::int64_t(photons.size()));
    m.context.run(*m.photon_recorder, {groups_for(std::int64_t(photons.size()), 64), 1, 1});
    m.check_loop_guard("the photon recorder");
    std::vector<float> values(photons.size() * photon_record_floats);
    m.context.read(records, values.data(), values.size() * sizeof(float));
    return decode_photon_records(values);
}

std::vector<float> GlRenderer::viewspace_layers() {
    Impl& m = *impl_;
    if (!m.layers_pass)
        throw std::logic_error("GlRenderer::viewspace_layers: the method is not viewspace");
    std::vector<float> values(std::size_t(m.camera.width()) * m.camera.height() * 8);
    m.context.read(m.layers, values.data(), values.size() * sizeof(float));
    return values;
}

const render::CausticMap* GlRenderer::caustic_map() const {
    return impl_->scene.caustic_map && impl_->scene.caustics ? &*impl_->scene.caustic_map : nullptr;
}

const render::PhotonStats& GlRenderer::photon_stats() const {
    return impl_->photons;
}

std::uint32_t GlRenderer::most_loop_iterations() const {
    return impl_->most_loop_iterations;
}

double GlRenderer::compile_seconds() const {
    return impl_->compile_seconds;
}

double GlRenderer::upload_seconds() const {
    return impl_->upload_seconds;
}

std::vector<std::int32_t> GlRenderer::drawn_triangles() {
    Impl& m = *impl_;
    if (!m.raster)
        throw std::logic_error("GlRenderer::drawn_triangles: the first hits are not rasterised");
    const int w = m.camera.width(), h = m.camera.height();
    std::vector<std::int32_t> bottom_up(std::size_t(w) * h), ids(bottom_up.size());
    m.context.read(m.raster_ids, bottom_up.data(), bottom_up.size() * sizeof(std::int32_t));
    for (int py = 0; py < h; ++py)
        std::copy_n(bottom_up.begin() + std::ptrdiff_t(w) * (h - 1 - py), w,
                    ids.begin() + std::ptrdiff_t(w) * py);
    return ids;
}

std::vector<float> GlRenderer::mesh_triangles() {
    Impl& m = *impl_;
    if (m.settings.tracer.method != SurfaceMethod::mesh || !m.scene.liquid)
        throw std::logic_error("GlRenderer::mesh_triangles: the method is not mesh");
    std::vector<float> values(std::size_t(m.scene.mesh_triangles) * mesh_triangle_floats);
    if (!values.empty())
        m.context.read(m.volume, values.data(), values.size() * sizeof(float),
                       std::size_t(m.mesh_triangles_at) * sizeof(float));
    return values;
}

std::string GlRenderer::first_hits() const {
    return impl_->raster ? "raster" : "traced";
}

bool GlRenderer::fill_in_texture() const {
    return bool(impl_->fill);
}

const GlInfo& GlRenderer::device() const {
    return impl_->context.info();
}

}  // namespace lbmtrace::gpu
