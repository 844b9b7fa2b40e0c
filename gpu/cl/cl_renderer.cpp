#include "gpu/cl/cl_renderer.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <stdexcept>

#include <fmt/format.h>
#include <glm/geometric.hpp>

#include "common/camera.h"
#include "common/errors.h"
#include "common/timing.h"
#include "gpu/cl/cl_mesh.h"

namespace lbmtrace {
namespace cl_sources {
extern const char* const trace_source;
}

namespace gpu {

namespace {

constexpr double pi = std::numbers::pi;
/// The log buffer, in events (ray_log.h); a path with more is truncated and says so.
constexpr int log_capacity = 1 << 16;
constexpr int log_floats = 48;  // kernels/trace/ray_log.cl's LOG_FLOATS
/// Min/max blocks (dda.h's MinMaxGrid block size).
constexpr int block = 8;
/// Photons per launch: bounds one kernel's run time on a GPU with a watchdog.
constexpr std::int64_t photons_per_launch = std::int64_t{1} << 20;

/// An OpenCL C float literal that reads back as the float nearest `x`.
std::string float_literal(double x) {
    if (std::isinf(x)) return x > 0 ? "INFINITY" : "(-INFINITY)";
    return fmt::format("({:.9e}f)", float(x));
}

class Defines {
  public:
    void real(const std::string& name, double x) {
        text_ += "#define " + name + " " + float_literal(x) + "\n";
    }
    /// A double literal, for the kernel's optional double paths (cl_khr_fp64) alone.
    void real_double(const std::string& name, double x) {
        text_ += fmt::format("#define {} ({:.17e})\n", name, x);
    }
    void integer(const std::string& name, std::int64_t x) {
        text_ += fmt::format("#define {} {}\n", name, x);
    }
    void vec(const std::string& prefix, const glm::dvec3& v, const char* const names[3]) {
        for (int c = 0; c < 3; ++c) real(prefix + names[c], v[c]);
    }
    void xyz(const std::string& prefix, const glm::dvec3& v) {
        static const char* const names[3] = {"X", "Y", "Z"};
        vec(prefix, v, names);
    }
    void rgb(const std::string& prefix, const glm::dvec3& v) {
        static const char* const names[3] = {"R", "G", "B"};
        vec(prefix, v, names);
    }
    const std::string& text() const { return text_; }

  private:
    std::string text_;
};

/// EV_<NAME> for every ray_log.h kind, so the kernel never holds a hand copy of the enum.
std::string event_defines() {
    std::string text;
    for (const RayEventKind kind : all_ray_event_kinds()) {
        std::string name = ray_event_kind_name(kind);
        for (char& c : name) c = char(std::toupper(static_cast<unsigned char>(c)));
        text += fmt::format("#define EV_{} {}\n", name, int(kind));
    }
    return text;
}

/// How photons leave the light (photon_map.h, "Emission"), in double on the host.
struct Emission {
    glm::dvec3 axis{0.0}, u{0.0}, v{0.0};
    double cos_max = 1.0;
    double a_min = 0, b_min = 0, a_size = 0, b_size = 0, s_start = 0;
    glm::dvec3 power{0.0};  ///< per photon
};

void perpendicular_pair(const glm::dvec3& w, glm::dvec3& u, glm::dvec3& v) {
    const glm::dvec3 helper = std::abs(w.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
    u = glm::normalize(glm::cross(helper, w));
    v = glm::cross(w, u);
}

Emission emission(const RenderSettings& settings) {
    Emission e;
    const glm::dvec3 lo = settings.volume.box_min(), hi = settings.volume.box_max();
    const double photons = double(settings.caustics.photons);
    const Light& light = settings.light;
    if (light.type == LightType::point) {
        const glm::dvec3 to_centre = 0.5 * (lo + hi) - light.position;
        const double distance = glm::length(to_centre);
        const double radius = 0.5 * glm::length(hi - lo);
        if (distance <= radius || distance == 0.0) {
            e.axis = {0, -1, 0};
            e.cos_max = -1.0;  // the whole sphere of directions
        } else {
            e.axis = to_centre / distance;
            const double s = radius / distance;
            e.cos_max = std::sqrt(std::max(0.0, 1.0 - s * s));
        }
        perpendicular_pair(e.axis, e.u, e.v);
        e.power = light.color * (light.intensity * 2 * pi * (1 - e.cos_max) / photons);
        return e;
    }
    e.axis = glm::normalize(light.direction);
    perpendicular_pair(e.axis, e.u, e.v);
    double s_min = std::numeric_limits<double>::infinity();
    glm::dvec2 a_range(s_min, -s_min), b_range(s_min, -s_min);
    for (int corner = 0; corner < 8; ++corner) {
        const glm::dvec3 p((corner & 1) ? hi.x : lo.x, (corner & 2) ? hi.y : lo.y,
                           (corner & 4) ? hi.z : lo.z);
        s_min = std::min(s_min, glm::dot(p, e.axis));
        const double a = glm::dot(p, e.u), b = glm::dot(p, e.v);
        a_range = {std::min(a_range.x, a), std::max(a_range.y, a)};
        b_range = {std::min(b_range.x, b), std::max(b_range.y, b)};
    }
    e.a_min = a_range.x;
    e.a_size = a_range.y - a_range.x;
    e.b_min = b_range.x;
    e.b_size = b_range.y - b_range.x;
    e.s_start = s_min - settings.volume.cell_size;
    e.power = light.color * (light.intensity * e.a_size * e.b_size / photons);
    return e;
}

double max_channel(const glm::dvec3& v) {
    return std::max(v.x, std::max(v.y, v.z));
}

const char* root_detail(int code) {
    switch (code) {
        case 1:
            return "at_start";
        case 2:
            return "crossing";
        case 3:
            return "tangent";
    }
    return "none";
}

}  // namespace

struct ClRenderer::Impl {
    RenderSettings settings;
    Camera camera;
    ClContext context;
    ClProgram program;
    ClKernel frame, recorder;
    ClBuffer volume, ranges, boxes, environment, map, image, counts;
    ClBuffer log_events, log_count, log_result;  ///< record()'s, made at its first call
    bool liquid = false;
    bool caustics = false;
    std::optional<render::CausticMap> caustic_map;
    render::PhotonStats photons;
    Emission emitted;  ///< caustics: how photons leave the light
    double fixed_scale = 1.0, fixed_power_scale = 1.0;
    std::int64_t mesh_at = 0, mesh_triangles = 0;  ///< mesh method: its data's offset, triangles
    double mesh_compile_seconds = 0;               ///< mesh method: mesh.cl's build

    ClPhotonOrder photon_order = ClPhotonOrder::by_index;

    Impl(const RenderSettings& s, const std::string& device, ClPhotonOrder order)
        : settings(s), camera(s.camera), context(device), photon_order(order) {}

    std::string defines(const glm::ivec3& cells, const glm::ivec3& blocks, const Image* env) const;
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

std::string ClRenderer::Impl::defines(const glm::ivec3& cells, const glm::ivec3& blocks,
                                      const Image* env) const {
    const RenderSettings& s = settings;
    Defines d;
    d.integer("NX", cells.x);
    d.integer("NY", cells.y);
    d.integer("NZ", cells.z);
    d.integer("BLOCK", block);
    d.integer("BX", blocks.x);
    d.integer("BY", blocks.y);
    d.integer("BZ", blocks.z);
    d.real("ISO", s.tracer.iso);
    d.xyz("VOLUME_ORIGIN_", s.volume.origin);
    d.real("CELL_SIZE", s.volume.cell_size);
    d.integer("NORMALS_SMOOTH", s.tracer.normals == NormalMode::smooth);
    d.integer("METHOD_CAST", s.tracer.method == SurfaceMethod::cast);
    d.integer("METHOD_MESH", s.tracer.method == SurfaceMethod::mesh && liquid);
    d.integer("MESH_AT", mesh_at);
    d.integer("MESH_TRIANGLES", mesh_triangles);
    d.real("CAST_STEP", s.tracer.cast_step);
    d.integer("CAST_BISECTION", s.tracer.cast_bisection);
    d.integer("MAX_DEPTH", s.tracer.max_depth);
    d.real("IOR", s.liquid.ior);
    d.rgb("ABSORPTION_", s.liquid.absorption);
    d.integer("WITH_ABSORPTION", s.liquid.absorption != glm::dvec3(0.0));
    d.real("OFFSET", tracer_offset_cells * s.volume.cell_size);

    const Chessboard& board = s.chessboard;
    d.real("FLOOR_Y", board.origin.y);
    d.real("FLOOR_X0", board.origin.x);
    d.real("FLOOR_X1", board.origin.x + board.extent.x);
    d.real("FLOOR_Z0", board.origin.z);
    d.real("FLOOR_Z1", board.origin.z + board.extent.y);
    d.real("BOARD_SQUARE", board.square_size);
    d.rgb("BOARD_COLOR0_", board.colors[0]);
    d.rgb("BOARD_COLOR1_", board.colors[1]);
    d.rgb("OUTSIDE_", board.outside_color);
    d.integer("UNLIT", board.shading == SurfaceShading::unlit);
    d.integer("BOX_COUNT", std::int64_t(s.boxes.size()));

    const Light& light = s.light;
    d.integer("LIGHT_TYPE", light.type == LightType::none    ? 0
                            : light.type == LightType::point ? 1
                                                             : 2);
    d.xyz("LIGHT_", light.type == LightType::directional ? light.direction : light.position);
    d.rgb("LIGHT_", light.color * light.intensity);
    d.rgb("SKY_", s.sky.color);
    d.integer("WITH_ENV_MAP", env != nullptr);
    d.integer("ENV_W", env ? env->width : 1);
    d.integer("ENV_H", env ? env->height : 1);

    d.integer("WITH_CAUSTICS", caustics);
    if (caustics) {
        const render::CausticMap& m = *caustic_map;
        d.real("MAP_X0", m.origin().x);
        d.real("MAP_Z0", m.origin().y);
        d.real("MAP_TEXEL", m.texel_size());
        d.integer("MAP_NX", m.texels().x);
        d.integer("MAP_NZ", m.texels().y);
        d.real("KERNEL_RADIUS", s.caustics.kernel_radius);
        d.real("FIXED_SCALE", fixed_scale);
        d.real("FIXED_POWER_SCALE", fixed_power_scale);
        const Emission& e = emitted;
        d.xyz("EMIT_A", e.axis);
        d.xyz("EMIT_U", e.u);
        d.xyz("EMIT_V", e.v);
        d.real("EMIT_COS_MAX", e.cos_max);
        d.real("EMIT_A_MIN", e.a_min);
        d.real("EMIT_A_SIZE", e.a_size);
        d.real("EMIT_B_MIN", e.b_min);
        d.real("EMIT_B_SIZE", e.b_size);
        d.real("EMIT_S_START", e.s_start);
        d.rgb("EMIT_POWER_", e.power);
    }

    d.integer("WIDTH", camera.width());
    d.integer("HEIGHT", camera.height());
    d.integer("SPP", camera.samples_per_pixel());
    d.integer("SEED", s.camera.seed);
    const glm::ivec2 strata = sample_strata(camera.samples_per_pixel());
    d.integer("STRATA_X", strata.x);
    d.integer("STRATA_Y", strata.y);
    d.xyz("CAM_P", camera.position());
    d.xyz("CAM_F", camera.forward());
    d.xyz("CAM_R", camera.right());
    d.xyz("CAM_U", camera.up());
    const double tan_h = std::tan(0.5 * s.camera.fov_deg * pi / 180.0);
    d.real("CAM_TAN_H", tan_h);
    d.real("CAM_TAN_W", tan_h * double(camera.width()) / camera.height());
    const char* const axes[3] = {"X", "Y", "Z"};
    for (int c = 0; c < 3; ++c) {
        d.real_double(std::string("CAMD_P") + axes[c], camera.position()[c]);
        d.real_double(std::string("CAMD_F") + axes[c], camera.forward()[c]);
        d.real_double(std::string("CAMD_R") + axes[c], camera.right()[c]);
        d.real_double(std::string("CAMD_U") + axes[c], camera.up()[c]);
    }
    d.real_double("CAMD_TAN_H", tan_h);
    d.real_double("CAMD_TAN_W", tan_h * double(camera.width()) / camera.height());
    return d.text() + event_defines();
}

void ClRenderer::Impl::build_photon_map() {
    Stopwatch watch;
    const render::CausticMap& m = *caustic_map;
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
    std::uint32_t counters[8];
    context.read(stats, counters, sizeof(counters));
    std::vector<float> irradiance(texels * 3);
    render::CausticMap out = render::CausticMap::over_board(settings);
    for (int j = 0; j < m.texels().y; ++j)
        for (int i = 0; i < m.texels().x; ++i) {
            const std::size_t t = std::size_t(j) * m.texels().x + std::size_t(i);
            glm::dvec3 value;
            for (int c = 0; c < 3; ++c) {
                value[c] = double(values[3 * t + c]) / fixed_scale;
                irradiance[3 * t + c] = float(value[c]);
            }
            out.set(i, j, value);
        }
    caustic_map = std::move(out);
    map = upload(irradiance, "the caustic map");
    photons.emitted = photon_count;
    photons.through_box = counters[0];
    photons.on_floor = counters[1];
    const Emission& e = emitted;
    photons.emitted_power = e.power * double(photon_count);
    photons.box_power = e.power * double(counters[0]);
    for (int c = 0; c < 3; ++c) {
        const std::uint64_t word =
            std::uint64_t(counters[2 + 2 * c]) | (std::uint64_t(counters[3 + 2 * c]) << 32);
        photons.floor_power[c] = double(word) / fixed_power_scale;
    }
    photons.seconds = watch.seconds();
}

ClRenderer::ClRenderer(const RenderSettings& settings, std::span<const float> values,
                       const std::string& device, ClPhotonOrder photon_order)
    : impl_(std::make_unique<Impl>(settings, device, photon_order)) {
    Impl& m = *impl_;
    const RenderSettings& s = m.settings;
    const glm::ivec3 cells = s.volume.cells;
    m.liquid = !values.empty();
    if (m.liquid && std::size_t(cells.x) * cells.y * cells.z != values.size())
        throw InputError(fmt::format("the OpenCL renderer got {} fill values for a {}x{}x{} volume",
                                     values.size(), cells.x, cells.y, cells.z));
    const glm::ivec3 device_cells = m.liquid ? cells : glm::ivec3(0);
    const glm::ivec3 blocks = m.liquid ? (cells + 1 + block - 1) / block : glm::ivec3(1);
    m.caustics = m.liquid && s.with_caustics() && s.light.type != LightType::none;

    std::optional<Image> env;
    if (s.sky.with_environment_map()) env = read_image(s.sky.environment_map);
    std::vector<float> env_rgb;
    if (env) {
        env_rgb.resize(std::size_t(env->width) * env->height * 3);
        for (int y = 0; y < env->height; ++y)
            for (int x = 0; x < env->width; ++x)
                for (int c = 0; c < 3; ++c)
                    env_rgb[3 * (std::size_t(y) * env->width + x) + c] =
                        env->pixels[env->index(x, y, env->channels >= 3 ? c : 0)];
    }
    if (m.caustics) {
        m.caustic_map = render::CausticMap::over_board(s);
        const double area = m.caustic_map->texel_size() * m.caustic_map->texel_size();
        m.emitted = emission(s);
        const double total = max_channel(m.emitted.power) * double(s.caustics.photons);
        // No texel, and no sum of photon powers, can exceed the power emitted: 2^62 units for
        // it leaves two bits of headroom in the 64-bit words.
        m.fixed_scale = total > 0 ? std::ldexp(1.0, 62) / (total / area) : 1.0;
        m.fixed_power_scale = total > 0 ? std::ldexp(1.0, 62) / total : 1.0;
    }
    // The liquid's buffer: the fill levels, then for the mesh method its triangles by dual cell
    // (kernels/trace/mesh_intersect.cl), extracted on the device into it (cl_mesh.h).
    if (m.liquid && s.tracer.method == SurfaceMethod::mesh) {
        ClBuffer fill =
            m.upload(std::vector<float>(values.begin(), values.end()), "the fill levels");
        ClMesh mesh(m.context, cells, fill, s.tracer.iso, s.tracer.mesh_refine, s.tracer.normals);
        const std::int64_t cells_at = std::int64_t(values.size());
        const std::int64_t triangles_at = cells_at + 2 * mesh.dual_cells();
        const std::int64_t floats = triangles_at + mesh_triangle_floats * mesh.triangles();
        if (floats > std::numeric_limits<std::int32_t>::max())
            throw InputError(
                fmt::format("the OpenCL mesh of {} triangles is too large for 32-bit "
                            "offsets",
                            mesh.triangles()));
        m.volume =
            m.context.allocate(std::size_t(floats) * sizeof(float), "the fill levels and the mesh");
        m.context.write(m.volume, values.data(), values.size() * sizeof(float));
        mesh.write(m.volume, cells_at, triangles_at);
        m.mesh_at = cells_at;
        m.mesh_triangles = mesh.triangles();
        m.mesh_compile_seconds = mesh.compile_seconds();
    } else {
        m.volume = m.upload(std::vector<float>(values.begin(), values.end()), "the fill levels");
    }
    const char* float_only = std::getenv("LBMTRACE_CL_FLOAT_ONLY");
    const bool force_float = float_only && *float_only && std::string(float_only) != "0";
    const std::string source = (force_float ? "#define LBMTRACE_FLOAT_ONLY 1\n" : "") +
                               m.defines(device_cells, blocks, env ? &*env : nullptr) +
                               cl_sources::trace_source;  // its parts' own #line directives
    m.program =
        m.context.build("trace.cl", source, "-cl-std=CL1.2 -cl-fp32-correctly-rounded-divide-sqrt");

    m.ranges = m.context.allocate(std::size_t(blocks.x) * blocks.y * blocks.z * 2 * sizeof(float),
                                  "the min/max grid");
    if (m.liquid) {
        ClKernel min_max = m.context.kernel(m.program, "build_min_max");
        min_max.set_arg(0, m.volume);
        min_max.set_arg(1, m.ranges);
        m.context.run(min_max,
                      {std::size_t(blocks.x), std::size_t(blocks.y), std::size_t(blocks.z)},
                      {0, 0, 0});
    }
    std::vector<float> box_data;
    for (const Box& box : s.boxes)
        for (const glm::dvec3& v : {box.min, box.max, box.color})
            for (int c = 0; c < 3; ++c) box_data.push_back(float(v[c]));
    m.boxes = m.upload(box_data, "the boxes");
    m.environment = m.upload(env_rgb, "the environment map");
    m.map = m.upload({}, "the caustic map");
    if (m.caustics) m.build_photon_map();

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
    Image image;
    image.width = w;
    image.height = h;
    image.channels = 3;
    image.pixels.resize(std::size_t(w) * h * 3);
    m.context.read(m.image, image.pixels.data(), image.pixels.size() * sizeof(float));
    if (stats) {
        std::vector<std::int32_t> counts(std::size_t(w) * h * 4);
        m.context.read(m.counts, counts.data(), counts.size() * sizeof(std::int32_t));
        stats->seconds = watch.seconds();
        stats->rays = {};
        for (std::size_t p = 0; p < counts.size(); p += 4) {
            stats->rays.camera += counts[p];
            stats->rays.secondary += counts[p + 1];
            stats->rays.shadow += counts[p + 2];
            stats->rays.contact += counts[p + 3];
        }
        stats->caustics = m.caustics;
        stats->photons = m.photons;
    }
    return image;
}

RayRecording ClRenderer::record(int px, int py, int sample) {
    Impl& m = *impl_;
    if (px < 0 || py < 0 || px >= m.camera.width() || py >= m.camera.height())
        throw std::out_of_range(fmt::format("pixel ({}, {}) is outside the {}x{} image", px, py,
                                            m.camera.width(), m.camera.height()));
    if (sample < 0 || sample >= m.camera.samples_per_pixel())
        throw std::out_of_range(
            fmt::format("sample {} is outside 0 to {}", sample, m.camera.samples_per_pixel() - 1));
    // The log's buffers, once per renderer (the kernel writes every event it counts, so they
    // need no clearing between samples).
    ClBuffer& events = m.log_events;
    ClBuffer& count = m.log_count;
    ClBuffer& result = m.log_result;
    if (!events) {
        events = m.context.allocate(std::size_t(log_capacity) * log_floats * sizeof(float),
                                    "the ray log");
        count = m.context.allocate(sizeof(std::int32_t), "the ray log's length");
        result = m.context.allocate(4 * sizeof(float), "the sample's radiance");
        m.recorder.set_arg(8, events);
        m.recorder.set_arg(9, std::int32_t(log_capacity));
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
    RayRecording out;
    const bool truncated = n > log_capacity;
    const int kept = std::min(n, log_capacity);
    std::vector<float> raw(std::size_t(kept) * log_floats);
    if (kept > 0) m.context.read(events, raw.data(), raw.size() * sizeof(float));
    out.radiance = glm::dvec3(radiance[0], radiance[1], radiance[2]);
    const std::vector<RayEventKind>& kinds = all_ray_event_kinds();
    for (int i = 0; i < kept; ++i) {
        const float* f = raw.data() + std::size_t(i) * log_floats;
        const auto v3 = [&](int slot) { return glm::dvec3(f[slot], f[slot + 1], f[slot + 2]); };
        RayEvent e;
        const int kind = int(f[0]);
        if (kind < 0 || std::size_t(kind) >= kinds.size())
            throw std::runtime_error(
                fmt::format("the device's ray log has kind {} at event {}", kind, i));
        e.kind = kinds[std::size_t(kind)];
        e.level = int(f[1]);
        e.pixel_x = int(f[2]);
        e.pixel_y = int(f[3]);
        e.sample = int(f[4]);
        e.origin = v3(5);
        e.direction = v3(8);
        e.cell = glm::ivec3(int(f[11]), int(f[12]), int(f[13]));
        e.t_in = f[14];
        e.t_out = f[15];
        for (int c = 0; c < 8; ++c) e.corners[std::size_t(c)] = f[16 + c];
        e.candidate = f[24] != 0.0f;
        e.t = f[25];
        e.position = v3(26);
        e.normal = v3(29);
        e.inside = f[32] != 0.0f;
        e.cosine = f[33];
        e.n1 = f[34];
        e.n2 = f[35];
        e.reflectance = f[36];
        e.transmittance = f[37];
        e.color = v3(38);
        e.box = int(f[41]);
        e.visible = f[42] != 0.0f;
        e.throughput = v3(43);
        const int detail = int(f[46]);
        if (e.kind == RayEventKind::root) e.detail = root_detail(detail);
        if (e.kind == RayEventKind::contact) e.detail = hit_kind_name(HitKind(detail - 10));
        out.events.push_back(std::move(e));
    }
    if (truncated) {
        RayEvent note;
        note.kind = RayEventKind::note;
        note.detail =
            fmt::format("the device's log holds {} events; this path had {}", log_capacity, n);
        out.events.push_back(note);
    }
    return out;
}

std::vector<render::PhotonRecord> ClRenderer::record_photons(
    std::span<const std::int64_t> photons) {
    Impl& m = *impl_;
    if (!m.caustics)
        throw std::logic_error("ClRenderer::record_photons: this renderer traces no photons");
    std::vector<render::PhotonRecord> out(photons.size());
    if (photons.empty()) return out;
    constexpr std::size_t fields = 10;  // record_photons in trace.cl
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
    for (std::size_t k = 0; k < photons.size(); ++k) {
        const float* v = values.data() + fields * k;
        render::PhotonRecord& r = out[k];
        r.outcome = int(v[0]);
        r.liquid_hits = int(v[1]);
        r.first_liquid_hit = glm::dvec3(v[2], v[3], v[4]);
        r.x = v[5];
        r.z = v[6];
        r.power = glm::dvec3(v[7], v[8], v[9]);
    }
    return out;
}

const render::CausticMap* ClRenderer::caustic_map() const {
    return impl_->caustic_map && impl_->caustics ? &*impl_->caustic_map : nullptr;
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
