#include "gpu/trace_host.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <stdexcept>

#include <fmt/format.h>
#include <glm/geometric.hpp>

#include "common/errors.h"

namespace lbmtrace::gpu {

namespace {

constexpr double pi = std::numbers::pi;

/// #define lines in the programs' dialect: floats as literals that read back as the float
/// nearest the value (OpenCL C and GLSL 4.50 both take the `f` suffix; GLSL has no INFINITY),
/// doubles with GLSL's `lf` suffix where that is the dialect.
class Defines {
  public:
    explicit Defines(ShaderDialect dialect) : dialect_(dialect) {}
    void real(const std::string& name, double x) {
        text_ += "#define " + name + " " + float_literal(x) + "\n";
    }
    /// A double literal, for the programs' double paths alone.
    void real_double(const std::string& name, double x) {
        text_ += fmt::format("#define {} ({:.17e}{})\n", name, x,
                             dialect_ == ShaderDialect::glsl ? "lf" : "");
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
    std::string float_literal(double x) const {
        if (std::isinf(x)) {
            const char* inf =
                dialect_ == ShaderDialect::glsl ? "uintBitsToFloat(0x7f800000u)" : "INFINITY";
            return x > 0 ? fmt::format("({})", inf) : fmt::format("(-{})", inf);
        }
        return fmt::format("({:.9e}f)", float(x));
    }
    ShaderDialect dialect_;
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

TraceScene prepare_trace_scene(const RenderSettings& settings, std::span<const float> values,
                               const std::string& backend) {
    TraceScene scene;
    const RenderSettings& s = settings;
    const glm::ivec3 cells = s.volume.cells;
    scene.liquid = !values.empty();
    if (s.tracer.method == SurfaceMethod::viewspace) {
        if (backend != "GL") {
            throw InputError(fmt::format(
                "--method viewspace: the GL port's only; the {} renderer has no view-space stage",
                backend));
        }
        if (s.camera.samples_per_pixel != 1) {
            throw InputError(fmt::format(
                "--method viewspace: one sample per pixel (its layers are per pixel); the frame "
                "asks for {} (give --spp 1)",
                s.camera.samples_per_pixel));
        }
    }
    if (scene.liquid && std::size_t(cells.x) * cells.y * cells.z != values.size()) {
        throw InputError(fmt::format("the {} renderer got {} fill values for a {}x{}x{} volume",
                                     backend, values.size(), cells.x, cells.y, cells.z));
    }
    scene.cells = scene.liquid ? cells : glm::ivec3(0);
    scene.blocks = scene.liquid ? (cells + 1 + trace_block - 1) / trace_block : glm::ivec3(1);
    scene.caustics = scene.liquid && s.with_caustics() && s.light.type != LightType::none;

    if (s.sky.with_environment_map()) {
        const Image& env = scene.environment.emplace(read_image(s.sky.environment_map));
        scene.environment_rgb.resize(std::size_t(env.width) * env.height * 3);
        for (int y = 0; y < env.height; ++y)
            for (int x = 0; x < env.width; ++x)
                for (int c = 0; c < 3; ++c)
                    scene.environment_rgb[3 * (std::size_t(y) * env.width + x) + c] =
                        env.pixels[env.index(x, y, env.channels >= 3 ? c : 0)];
    }
    if (scene.caustics) {
        scene.caustic_map = render::CausticMap::over_board(s);
        const double area = scene.caustic_map->texel_size() * scene.caustic_map->texel_size();
        scene.emitted = emission(s);
        const double total = max_channel(scene.emitted.power) * double(s.caustics.photons);
        // No texel, and no sum of photon powers, can exceed the power emitted: 2^62 units for
        // it leaves two bits of headroom in the 64-bit words.
        scene.fixed_scale = total > 0 ? std::ldexp(1.0, 62) / (total / area) : 1.0;
        scene.fixed_power_scale = total > 0 ? std::ldexp(1.0, 62) / total : 1.0;
    }
    for (const Box& box : s.boxes)
        for (const glm::dvec3& v : {box.min, box.max, box.color})
            for (int c = 0; c < 3; ++c) scene.boxes.push_back(float(v[c]));
    return scene;
}

std::string trace_defines(const RenderSettings& settings, const Camera& camera,
                          const TraceScene& scene, ShaderDialect dialect) {
    const RenderSettings& s = settings;
    if (s.tracer.method == SurfaceMethod::analytic) {
        throw std::invalid_argument(
            "trace_defines: the analytic method is the reference's only (cli::check_analytic)");
    }
    const Image* env = scene.environment ? &*scene.environment : nullptr;
    Defines d(dialect);
    d.integer("NX", scene.cells.x);
    d.integer("NY", scene.cells.y);
    d.integer("NZ", scene.cells.z);
    d.integer("BLOCK", trace_block);
    d.integer("BX", scene.blocks.x);
    d.integer("BY", scene.blocks.y);
    d.integer("BZ", scene.blocks.z);
    d.real("ISO", s.tracer.iso);
    d.xyz("VOLUME_ORIGIN_", s.volume.origin);
    d.real("CELL_SIZE", s.volume.cell_size);
    d.integer("NORMALS_SMOOTH", s.tracer.normals == NormalMode::smooth);
    d.integer("METHOD_CAST", s.tracer.method == SurfaceMethod::cast);
    d.integer("METHOD_MESH", s.tracer.method == SurfaceMethod::mesh && scene.liquid);
    d.integer("METHOD_VIEWSPACE", s.tracer.method == SurfaceMethod::viewspace);
    d.real("VS_STEP", viewspace_step_cells * s.volume.cell_size);
    d.integer("VS_BISECTION", viewspace_bisections);
    d.integer("MESH_AT", scene.mesh_at);
    d.integer("MESH_TRIANGLES", scene.mesh_triangles);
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

    d.integer("WITH_CAUSTICS", scene.caustics);
    if (scene.caustics) {
        const render::CausticMap& m = *scene.caustic_map;
        d.real("MAP_X0", m.origin().x);
        d.real("MAP_Z0", m.origin().y);
        d.real("MAP_TEXEL", m.texel_size());
        d.integer("MAP_NX", m.texels().x);
        d.integer("MAP_NZ", m.texels().y);
        d.real("KERNEL_RADIUS", s.caustics.kernel_radius);
        d.real("FIXED_SCALE", scene.fixed_scale);
        d.real("FIXED_POWER_SCALE", scene.fixed_power_scale);
        const Emission& e = scene.emitted;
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

void decode_photon_map(const RenderSettings& settings, TraceScene& scene,
                       std::span<const std::uint64_t> words,
                       std::span<const std::uint32_t, 8> counters, std::vector<float>& irradiance,
                       render::PhotonStats& stats) {
    const render::CausticMap& m = *scene.caustic_map;
    const std::size_t texels = std::size_t(m.texels().x) * m.texels().y;
    if (words.size() != texels * 3) {
        throw std::logic_error(
            fmt::format("decode_photon_map: {} words for {} texels", words.size(), texels));
    }
    irradiance.assign(texels * 3, 0.0f);
    render::CausticMap out = render::CausticMap::over_board(settings);
    for (int j = 0; j < m.texels().y; ++j)
        for (int i = 0; i < m.texels().x; ++i) {
            const std::size_t t = std::size_t(j) * m.texels().x + std::size_t(i);
            glm::dvec3 value;
            for (int c = 0; c < 3; ++c) {
                value[c] = double(words[3 * t + c]) / scene.fixed_scale;
                irradiance[3 * t + c] = float(value[c]);
            }
            out.set(i, j, value);
        }
    scene.caustic_map = std::move(out);
    const std::int64_t photon_count = settings.caustics.photons;
    stats.emitted = photon_count;
    stats.through_box = counters[0];
    stats.on_floor = counters[1];
    const Emission& e = scene.emitted;
    stats.emitted_power = e.power * double(photon_count);
    stats.box_power = e.power * double(counters[0]);
    for (int c = 0; c < 3; ++c) {
        const std::uint64_t word =
            std::uint64_t(counters[2 + 2 * c]) | (std::uint64_t(counters[3 + 2 * c]) << 32);
        stats.floor_power[c] = double(word) / scene.fixed_power_scale;
    }
}

RayRecording decode_ray_log(int count, std::span<const float> events, const float radiance[3],
                            const std::string& device_kind) {
    RayRecording out;
    const bool truncated = count > trace_log_capacity;
    const int kept = std::min(count, trace_log_capacity);
    if (events.size() < std::size_t(kept) * trace_log_floats) {
        throw std::logic_error(
            fmt::format("decode_ray_log: {} floats for {} events", events.size(), kept));
    }
    out.radiance = glm::dvec3(radiance[0], radiance[1], radiance[2]);
    const std::vector<RayEventKind>& kinds = all_ray_event_kinds();
    for (int i = 0; i < kept; ++i) {
        const float* f = events.data() + std::size_t(i) * trace_log_floats;
        const auto v3 = [&](int slot) { return glm::dvec3(f[slot], f[slot + 1], f[slot + 2]); };
        RayEvent e;
        const int kind = int(f[0]);
        if (kind < 0 || std::size_t(kind) >= kinds.size())
            throw std::runtime_error(
                fmt::format("the {}'s ray log has kind {} at event {}", device_kind, kind, i));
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
        note.detail = fmt::format("the {}'s log holds {} events; this path had {}", device_kind,
                                  trace_log_capacity, count);
        out.events.push_back(note);
    }
    return out;
}

std::vector<render::PhotonRecord> decode_photon_records(std::span<const float> values) {
    std::vector<render::PhotonRecord> out(values.size() / photon_record_floats);
    for (std::size_t k = 0; k < out.size(); ++k) {
        const float* v = values.data() + photon_record_floats * k;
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

PyramidLayout pyramid_layout(std::int64_t base) {
    PyramidLayout p;
    p.size = {base};
    p.at = {0};
    do {
        p.at.push_back(p.sums);
        p.size.push_back((p.size.back() + 7) / 8);
        p.sums += p.size.back();
    } while (p.size.back() > 1);
    return p;
}

MeshBufferLayout mesh_buffer_layout(std::int64_t fill_values, std::int64_t dual_cells,
                                    std::int64_t triangles, const std::string& backend) {
    MeshBufferLayout m;
    m.cells_at = fill_values;
    m.triangles_at = m.cells_at + 2 * dual_cells;
    m.floats = m.triangles_at + mesh_triangle_floats * triangles;
    if (m.floats > std::numeric_limits<std::int32_t>::max())
        throw InputError(fmt::format("the {} mesh of {} triangles is too large for 32-bit offsets",
                                     backend, triangles));
    return m;
}

MeshSoup decode_mesh_soup(std::span<const float> floats, std::int64_t dual_cells,
                          std::int64_t triangles) {
    if (floats.size() < std::size_t(2 * dual_cells + mesh_triangle_floats * triangles)) {
        throw std::logic_error(
            fmt::format("decode_mesh_soup: {} floats for {} dual cells and {} "
                        "triangles",
                        floats.size(), dual_cells, triangles));
    }
    MeshSoup soup;
    soup.first.resize(std::size_t(dual_cells));
    soup.count.resize(std::size_t(dual_cells));
    for (std::int64_t d = 0; d < dual_cells; ++d) {
        std::memcpy(&soup.first[std::size_t(d)], &floats[std::size_t(2 * d)], 4);
        std::memcpy(&soup.count[std::size_t(d)], &floats[std::size_t(2 * d + 1)], 4);
    }
    soup.positions.resize(std::size_t(3 * triangles));
    soup.normals.resize(std::size_t(3 * triangles));
    for (std::int64_t t = 0; t < triangles; ++t) {
        const float* f = floats.data() + 2 * dual_cells + mesh_triangle_floats * t;
        for (int r = 0; r < 3; ++r) {
            soup.positions[std::size_t(3 * t + r)] = {f[3 * r], f[3 * r + 1], f[3 * r + 2]};
            soup.normals[std::size_t(3 * t + r)] = {f[9 + 3 * r], f[10 + 3 * r], f[11 + 3 * r]};
        }
    }
    return soup;
}

Image frame_image(const Camera& camera) {
    Image image;
    image.width = camera.width();
    image.height = camera.height();
    image.channels = 3;
    image.pixels.resize(std::size_t(image.width) * image.height * 3);
    return image;
}

void frame_stats(std::span<const std::int32_t> counts, double seconds, const TraceScene& scene,
                 const render::PhotonStats& photons, render::RenderStats& stats) {
    stats.seconds = seconds;
    stats.rays = {};
    for (std::size_t p = 0; p + 3 < counts.size(); p += 4) {
        stats.rays.camera += counts[p];
        stats.rays.secondary += counts[p + 1];
        stats.rays.shadow += counts[p + 2];
        stats.rays.contact += counts[p + 3];
    }
    stats.caustics = scene.caustics;
    stats.photons = photons;
}

void check_recorded_pixel(const Camera& camera, int px, int py, int sample) {
    if (px < 0 || py < 0 || px >= camera.width() || py >= camera.height())
        throw std::out_of_range(fmt::format("pixel ({}, {}) is outside the {}x{} image", px, py,
                                            camera.width(), camera.height()));
    if (sample < 0 || sample >= camera.samples_per_pixel())
        throw std::out_of_range(
            fmt::format("sample {} is outside 0 to {}", sample, camera.samples_per_pixel() - 1));
}

}  // namespace lbmtrace::gpu
