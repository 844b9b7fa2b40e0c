#include "common/render_settings.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <string_view>
#include <system_error>

#include <fmt/format.h>
#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "common/json_fields.h"

namespace lbmtrace {

// ---------------------------------------------------------------------------------------------
// Settings

glm::dvec3 Chessboard::color_at(double x, double z) const {
    const double u = x - origin.x;
    const double v = z - origin.z;
    // Written so that NaN lands outside too.
    if (!(u >= 0.0 && u < extent.x && v >= 0.0 && v < extent.y)) return outside_color;
    const auto i = std::int64_t(std::floor(u / square_size));
    const auto k = std::int64_t(std::floor(v / square_size));
    return colors[(i + k) & 1];
}

bool RenderSettings::needs_liquid_tracing() const {
    return liquid.ior != 1.0 || liquid.absorption != glm::dvec3(0.0);
}

bool RenderSettings::with_caustics() const {
    // Photons count after a specular event, which needs an interface that bends or reflects.
    return caustics.enabled && liquid.ior > 1.0 && light.type != LightType::none &&
           chessboard.shading == SurfaceShading::lit;
}

bool RenderSettings::with_shadow_rays() const {
    return light.type != LightType::none && chessboard.shading == SurfaceShading::lit;
}

const char* shading_name(SurfaceShading shading) {
    switch (shading) {
        case SurfaceShading::lit:
            return "lit";
        case SurfaceShading::unlit:
            return "unlit";
    }
    return "?";
}

const char* light_type_name(LightType type) {
    switch (type) {
        case LightType::none:
            return "none";
        case LightType::point:
            return "point";
        case LightType::directional:
            return "directional";
    }
    return "?";
}

const char* surface_method_name(SurfaceMethod method) {
    switch (method) {
        case SurfaceMethod::trace:
            return "trace";
        case SurfaceMethod::cast:
            return "cast";
        case SurfaceMethod::mesh:
            return "mesh";
        case SurfaceMethod::analytic:
            return "analytic";
        case SurfaceMethod::viewspace:
            return "viewspace";
    }
    return "?";
}

const char* normal_mode_name(NormalMode mode) {
    switch (mode) {
        case NormalMode::gradient:
            return "gradient";
        case NormalMode::smooth:
            return "smooth";
    }
    return "?";
}

namespace {

using nlohmann::json;

constexpr double pi = std::numbers::pi;
// Default view: a 3/4 view from the front right, looking down (DESIGN.md leaves it open).
constexpr double default_azimuth_deg = 45.0;
constexpr double default_elevation_deg = 30.0;
// Default board: squares of 1/8 of the box, a margin of a quarter of it on every side.
constexpr double squares_per_box_side = 8.0;
constexpr double board_margin = 0.25;
const glm::dvec3 default_light_offset{-0.5, 2.0, 0.5};  // in units of the box's longest side
constexpr std::int64_t max_photons = std::numeric_limits<std::int32_t>::max();
constexpr int max_caustic_resolution = 8192;
constexpr double default_kernel_texels = 2.0;

constexpr std::string_view point_expected = "a point [x, y, z] of numbers";
constexpr std::string_view albedo_expected =
    "an albedo [r, g, b] with each channel in [0, 1] (a lit surface)";
constexpr std::string_view radiance_expected = "a color [r, g, b] with each channel >= 0";

double radians(double degrees) {
    return degrees * pi / 180.0;
}

const json* member(const json* object, std::string_view key) {
    return object ? JsonFields::find(*object, key) : nullptr;
}

class RenderReader : private JsonFields {
  public:
    explicit RenderReader(const Scene& scene)
        : JsonFields(scene.file.empty() ? scene.name : scene.file.string()), scene_(scene) {}

    RenderSettings read() const;

  private:
    /// The object at /render/<key> with its keys checked, or null when absent.
    const json* section(const json& render, std::string_view key,
                        std::initializer_list<std::string_view> keys,
                        std::string_view expected) const {
        const json* value = find(render, key);
        if (!value) return nullptr;
        const std::string pointer = child("/render", key);
        require_object(*value, pointer, expected);
        check_keys(*value, pointer, keys);
        return value;
    }

    glm::dvec3 color(const json& value, const std::string& pointer, bool albedo) const {
        if (albedo) {
            return vec3(value, pointer, albedo_expected, "a channel in [0, 1] (an albedo)",
                        [](double c) { return c >= 0.0 && c <= 1.0; });
        }
        return vec3(value, pointer, radiance_expected, "a channel >= 0",
                    [](double c) { return c >= 0.0; });
    }

    void read_volume_and_board(const json& render, RenderSettings& settings) const;
    void read_camera(const json& render, RenderSettings& settings) const;
    void read_light(const json& render, RenderSettings& settings) const;
    void read_boxes(const json& render, RenderSettings& settings) const;
    void read_sky(const json& render, RenderSettings& settings) const;
    void read_liquid_and_tracer(const json& render, RenderSettings& settings) const;
    void read_caustics(const json& render, RenderSettings& settings) const;
    void add_simulation_boxes(const glm::dvec3& color, RenderSettings& settings) const;

    const Scene& scene_;
};

RenderSettings RenderReader::read() const {
    const json& render = scene_.render;
    require_object(render, "/render", "an object (render settings)");
    check_keys(render, "/render",
               {"camera", "volume", "chessboard", "boxes", "light", "sky", "liquid", "tracer",
                "caustics"});
    RenderSettings settings;
    // Order matters: the board and the volume place each other, the camera and light aim at
    // the volume, box colours follow the board's shading, caustics need the light.
    read_volume_and_board(render, settings);
    read_camera(render, settings);
    read_light(render, settings);
    read_boxes(render, settings);
    read_sky(render, settings);
    read_liquid_and_tracer(render, settings);
    read_caustics(render, settings);
    return settings;
}

void RenderReader::read_volume_and_board(const json& render, RenderSettings& settings) const {
    const json* volume = section(render, "volume", {"origin", "cell_size"},
                                 R"(an object {"origin": [x, y, z], "cell_size": s})");
    VolumePlacement& placement = settings.volume;
    placement.cells = scene_.cells;
    if (const json* size = member(volume, "cell_size")) {
        placement.cell_size =
            number(*size, "/render/volume/cell_size", "a number > 0 (world units per cell)",
                   [](double s) { return s > 0.0; });
    }
    const json* volume_origin = member(volume, "origin");
    if (volume_origin) {
        placement.origin = vec3(*volume_origin, "/render/volume/origin", point_expected);
    }

    const json* board =
        section(render, "chessboard",
                {"origin", "extent", "square_size", "colors", "outside_color", "shading"},
                "an object (chessboard settings)");
    Chessboard& chessboard = settings.chessboard;
    if (const json* shading = member(board, "shading")) {
        chessboard.shading = choice<SurfaceShading>(
            *shading, "/render/chessboard/shading",
            {{"lit", SurfaceShading::lit}, {"unlit", SurfaceShading::unlit}});
    }
    const bool lit = chessboard.shading == SurfaceShading::lit;
    const glm::dvec2 footprint =
        placement.cell_size * glm::dvec2(placement.cells.x, placement.cells.z);
    // The box's longest side, height included: a column of liquid still stands on a board.
    const double longest_side =
        placement.cell_size * std::max({placement.cells.x, placement.cells.y, placement.cells.z});

    chessboard.square_size = longest_side / squares_per_box_side;
    if (const json* square = member(board, "square_size")) {
        chessboard.square_size =
            number(*square, "/render/chessboard/square_size", "a number > 0 (world units)",
                   [](double s) { return s > 0.0; });
    }
    if (const json* extent = member(board, "extent")) {
        chessboard.extent =
            vec2(*extent, "/render/chessboard/extent", "a size [along x, along z] of numbers > 0",
                 "a number > 0", [](double e) { return e > 0.0; });
    } else {
        // Whole squares; the small slack keeps an exact count from rounding up one more.
        for (int a = 0; a < 2; ++a) {
            const double wanted = footprint[a] + 2.0 * board_margin * longest_side;
            chessboard.extent[a] =
                std::ceil(wanted / chessboard.square_size - 1e-9) * chessboard.square_size;
        }
    }
    if (const json* colors = member(board, "colors")) {
        const std::string pointer = "/render/chessboard/colors";
        const std::string_view expected = "two colors [[r, g, b], [r, g, b]]";
        if (!colors->is_array()) wrong_type(*colors, pointer, expected);
        if (colors->size() != 2) {
            bad(*colors, pointer, fmt::format("has {} elements", colors->size()), expected);
        }
        for (std::size_t i = 0; i < 2; ++i) {
            chessboard.colors[i] = color((*colors)[i], child(pointer, i), lit);
        }
    }
    if (const json* outside = member(board, "outside_color")) {
        chessboard.outside_color = color(*outside, "/render/chessboard/outside_color", lit);
    }

    // The volume rests on the board's centre; with neither given, world = lattice coordinates.
    const json* board_origin = member(board, "origin");
    if (board_origin) {
        chessboard.origin = vec3(*board_origin, "/render/chessboard/origin", point_expected);
    }
    if (!volume_origin && board_origin) {
        const glm::dvec2 centre = glm::dvec2(chessboard.origin.x, chessboard.origin.z) +
                                  0.5 * (chessboard.extent - footprint);
        placement.origin = {centre.x, chessboard.origin.y, centre.y};
    }
    if (!board_origin) {
        const glm::dvec2 corner = glm::dvec2(placement.origin.x, placement.origin.z) +
                                  0.5 * (footprint - chessboard.extent);
        chessboard.origin = {corner.x, 0.0, corner.y};
    }
}

void RenderReader::read_camera(const json& render, RenderSettings& settings) const {
    const json* camera_json = section(
        render, "camera",
        {"position", "look_at", "up", "fov_deg", "width", "height", "samples_per_pixel", "seed"},
        "an object (camera settings)");
    CameraSettings& camera = settings.camera;
    if (const json* fov = member(camera_json, "fov_deg")) {
        camera.fov_deg = number(*fov, "/render/camera/fov_deg", "a number in (0, 180)",
                                [](double f) { return f > 0.0 && f < 180.0; });
    }
    const std::string size_expected = fmt::format("an integer in [1, {}]", max_image_size);
    if (const json* width = member(camera_json, "width")) {
        camera.width = int(integer(*width, "/render/camera/width", 1, max_image_size,
                                   size_expected + " (pixels)"));
    }
    if (const json* height = member(camera_json, "height")) {
        camera.height = int(integer(*height, "/render/camera/height", 1, max_image_size,
                                    size_expected + " (pixels)"));
    }
    if (const json* spp = member(camera_json, "samples_per_pixel")) {
        camera.samples_per_pixel =
            int(integer(*spp, "/render/camera/samples_per_pixel", 1, max_samples_per_pixel,
                        fmt::format("an integer in [1, {}]", max_samples_per_pixel)));
    }
    if (const json* seed = member(camera_json, "seed")) {
        camera.seed = std::uint32_t(integer(*seed, "/render/camera/seed", 0,
                                            std::numeric_limits<std::uint32_t>::max(),
                                            "an integer in [0, 4294967295]"));
    }
    const json* up = member(camera_json, "up");
    if (up) {
        camera.up = vec3(*up, "/render/camera/up", "an up vector [x, y, z] of numbers");
        if (camera.up == glm::dvec3(0.0)) {
            bad(*up, "/render/camera/up", "is zero", "an up vector [x, y, z], not zero");
        }
    }

    // Default: the box's bounding sphere fits the narrower field of view.
    const glm::dvec3 box_min = settings.volume.box_min();
    const glm::dvec3 box_max = settings.volume.box_max();
    const glm::dvec3 centre = 0.5 * (box_min + box_max);
    const json* look_at = member(camera_json, "look_at");
    const json* position = member(camera_json, "position");
    camera.look_at = look_at ? vec3(*look_at, "/render/camera/look_at", point_expected) : centre;
    if (position) {
        camera.position = vec3(*position, "/render/camera/position", point_expected);
    } else {
        const double half_v = 0.5 * radians(camera.fov_deg);
        const double aspect = double(camera.width) / camera.height;
        const double half = std::min(half_v, std::atan(std::tan(half_v) * aspect));
        const double radius = 0.5 * glm::length(box_max - box_min);
        const double azimuth = radians(default_azimuth_deg);
        const double elevation = radians(default_elevation_deg);
        const glm::dvec3 towards_eye{std::cos(elevation) * std::sin(azimuth), std::sin(elevation),
                                     std::cos(elevation) * std::cos(azimuth)};
        camera.position = camera.look_at + towards_eye * (radius / std::sin(half));
    }
    if (camera.position == camera.look_at) {
        if (look_at) {
            bad(*look_at, "/render/camera/look_at", "is the camera position",
                "a point away from /render/camera/position");
        }
        bad(*position, "/render/camera/position",
            fmt::format("is the look_at point (the box centre {})", vec3_text(centre)),
            "a camera position away from /render/camera/look_at");
    }
    const glm::dvec3 view = camera.look_at - camera.position;
    const double sine =
        glm::length(glm::cross(view, camera.up)) / (glm::length(view) * glm::length(camera.up));
    if (sine < 1e-9) {
        const json shown_up = up ? *up : json::array({0, 1, 0});
        bad(shown_up, "/render/camera/up",
            fmt::format("{}is parallel to the view direction {}", up ? "" : "(the default) ",
                        vec3_text(glm::normalize(view))),
            "an up vector not parallel to look_at - position");
    }
}

void RenderReader::read_light(const json& render, RenderSettings& settings) const {
    const json* light_json =
        section(render, "light", {"type", "position", "direction", "color", "intensity"},
                "an object (light settings)");
    Light& light = settings.light;
    if (const json* type = member(light_json, "type")) {
        light.type = choice<LightType>(*type, "/render/light/type",
                                       {{"none", LightType::none},
                                        {"point", LightType::point},
                                        {"directional", LightType::directional}});
    }
    // A key that the light's type does not use is a mistake worth naming.
    for (const char* key : {"position", "direction", "color", "intensity"}) {
        const json* given = member(light_json, key);
        if (!given) continue;
        const std::string_view name = key;
        std::string_view expected;
        if (light.type == LightType::none) {
            expected = R"(no key but "type" for a light of type "none")";
        } else if (name == "position" && light.type != LightType::point) {
            expected = "a position only for a point light";
        } else if (name == "direction" && light.type != LightType::directional) {
            expected = "a direction only for a directional light";
        } else {
            continue;
        }
        bad(*given, child("/render/light", name),
            fmt::format("is given for a light of type \"{}\"", light_type_name(light.type)),
            expected);
    }
    if (light.type == LightType::none) return;

    const glm::dvec3 box_min = settings.volume.box_min();
    const glm::dvec3 box_max = settings.volume.box_max();
    const glm::dvec3 centre = 0.5 * (box_min + box_max);
    const glm::dvec3 bottom_centre{centre.x, box_min.y, centre.z};
    const glm::dvec3 size = box_max - box_min;
    const double longest = std::max({size.x, size.y, size.z});
    const glm::dvec3 default_position = bottom_centre + longest * default_light_offset;

    light.position = default_position;
    if (const json* position = member(light_json, "position")) {
        light.position = vec3(*position, "/render/light/position", point_expected);
    }
    light.direction = glm::normalize(centre - default_position);
    if (const json* direction = member(light_json, "direction")) {
        const glm::dvec3 d = vec3(*direction, "/render/light/direction",
                                  "a direction [x, y, z] of numbers, not zero");
        if (d == glm::dvec3(0.0)) {
            bad(*direction, "/render/light/direction", "is zero",
                "a direction [x, y, z] of numbers, not zero");
        }
        light.direction = glm::normalize(d);
    }
    if (const json* color = member(light_json, "color")) {
        light.color = this->color(*color, "/render/light/color", false);
    }
    // pi: a white diffuse surface facing the light then has radiance 1 (E rho / pi).
    if (light.type == LightType::point) {
        const glm::dvec3 to_box = light.position - bottom_centre;
        light.intensity = pi * glm::dot(to_box, to_box);
        if (light.intensity == 0.0) light.intensity = pi;
    } else {
        light.intensity = pi;
    }
    if (const json* intensity = member(light_json, "intensity")) {
        light.intensity = number(*intensity, "/render/light/intensity",
                                 light.type == LightType::point
                                     ? "a radiant intensity > 0 (irradiance I cos / r^2)"
                                     : "an irradiance > 0 (at normal incidence)",
                                 [](double i) { return i > 0.0; });
    }
}

void RenderReader::add_simulation_boxes(const glm::dvec3& color, RenderSettings& settings) const {
    const glm::dvec3 domain(scene_.cells);
    for (const Shape& obstacle : scene_.obstacles) {
        if (obstacle.kind != Shape::Kind::box) continue;
        // The simulation clips obstacles to the domain; so does the picture.
        const glm::dvec3 low = glm::clamp(obstacle.min, glm::dvec3(0.0), domain);
        const glm::dvec3 high = glm::clamp(obstacle.max, glm::dvec3(0.0), domain);
        if (!glm::all(glm::lessThan(low, high))) continue;
        settings.boxes.push_back(
            {settings.volume.to_world(low), settings.volume.to_world(high), color});
    }
}

void RenderReader::read_boxes(const json& render, RenderSettings& settings) const {
    const bool lit = settings.chessboard.shading == SurfaceShading::lit;
    const Box defaults;
    const json* boxes = find(render, "boxes");
    if (!boxes) {
        add_simulation_boxes(defaults.color, settings);
        return;
    }
    constexpr std::string_view list_expected =
        R"(an array of boxes {"min": [x, y, z], "max": [x, y, z], "color": [r, g, b]} or )"
        R"({"from_simulation": true})";
    if (!boxes->is_array()) wrong_type(*boxes, "/render/boxes", list_expected);
    for (std::size_t i = 0; i < boxes->size(); ++i) {
        const json& entry = (*boxes)[i];
        const std::string pointer = child("/render/boxes", i);
        require_object(entry, pointer,
                       R"(a box {"min": [x, y, z], "max": [x, y, z], "color": [r, g, b]} or )"
                       R"({"from_simulation": true})");
        check_keys(entry, pointer, {"min", "max", "color", "from_simulation"});
        Box box;
        if (const json* color = find(entry, "color")) {
            box.color = this->color(*color, child(pointer, "color"), lit);
        }
        bool from_simulation = false;
        if (const json* flag = find(entry, "from_simulation")) {
            from_simulation = boolean(*flag, child(pointer, "from_simulation"), "true or false");
        }
        if (from_simulation) {
            for (const char* key : {"min", "max"}) {
                if (const json* given = find(entry, key)) {
                    bad(*given, child(pointer, key), "is given with from_simulation",
                        "either min and max, or from_simulation: true");
                }
            }
            add_simulation_boxes(box.color, settings);
            continue;
        }
        constexpr std::string_view corner = "a corner [x, y, z] in world units";
        box.min = vec3(required(entry, pointer, "min", corner), child(pointer, "min"), corner);
        box.max = vec3(required(entry, pointer, "max", corner), child(pointer, "max"), corner);
        if (!glm::all(glm::lessThan(box.min, box.max))) {
            bad(entry["max"], child(pointer, "max"),
                fmt::format("is not above min {} in every component", vec3_text(box.min)),
                "max > min componentwise");
        }
        settings.boxes.push_back(box);
    }
}

void RenderReader::read_sky(const json& render, RenderSettings& settings) const {
    const json* sky = section(render, "sky", {"color", "environment_map"},
                              R"(an object {"color": [r, g, b]} or {"environment_map": "file"})");
    const json* color = member(sky, "color");
    const json* map = member(sky, "environment_map");
    if (color && map) {
        bad(*map, "/render/sky/environment_map", "is given together with /render/sky/color",
            "one of color or environment_map");
    }
    if (color) settings.sky.color = this->color(*color, "/render/sky/color", false);
    if (!map) return;
    constexpr std::string_view expected =
        "an image file (latitude-longitude), relative to the scene file";
    const std::string name = string(*map, "/render/sky/environment_map", expected);
    if (name.empty()) bad(*map, "/render/sky/environment_map", "is empty", expected);
    const std::filesystem::path path = scene_.file.parent_path() / name;
    std::error_code error;
    if (std::filesystem::is_directory(path, error)) {
        bad(*map, "/render/sky/environment_map", fmt::format("is a directory ({})", path.string()),
            expected);
    }
    if (!std::filesystem::is_regular_file(path, error)) {
        bad(*map, "/render/sky/environment_map", fmt::format("names no file ({})", path.string()),
            expected);
    }
    settings.sky.environment_map = path;
}

void RenderReader::read_liquid_and_tracer(const json& render, RenderSettings& settings) const {
    const json* liquid = section(render, "liquid", {"ior", "absorption"},
                                 R"(an object {"ior": n, "absorption": [r, g, b]})");
    if (const json* ior = member(liquid, "ior")) {
        settings.liquid.ior = number(*ior, "/render/liquid/ior", "a number >= 1 (1.333: water)",
                                     [](double n) { return n >= 1.0; });
    }
    if (const json* absorption = member(liquid, "absorption")) {
        settings.liquid.absorption =
            vec3(*absorption, "/render/liquid/absorption",
                 "an absorption coefficient [r, g, b] per world unit, each >= 0",
                 "a coefficient >= 0", [](double a) { return a >= 0.0; });
    }

    const json* tracer = section(
        render, "tracer",
        {"max_depth", "normals", "iso", "method", "cast_step", "cast_bisection", "mesh_refine"},
        "an object (tracer settings)");
    if (const json* depth = member(tracer, "max_depth")) {
        settings.tracer.max_depth = int(integer(
            *depth, "/render/tracer/max_depth", 1, max_tracer_depth,
            fmt::format("an integer in [1, {}] (the camera ray is level 1)", max_tracer_depth)));
    }
    if (const json* normals = member(tracer, "normals")) {
        settings.tracer.normals = choice<NormalMode>(
            *normals, "/render/tracer/normals",
            {{"gradient", NormalMode::gradient}, {"smooth", NormalMode::smooth}});
    }
    if (const json* iso = member(tracer, "iso")) {
        settings.tracer.iso = number(*iso, "/render/tracer/iso", "a fill level in (0, 1)",
                                     [](double v) { return v > 0.0 && v < 1.0; });
    }
    if (const json* method = member(tracer, "method")) {
        settings.tracer.method = choice<SurfaceMethod>(*method, "/render/tracer/method",
                                                       {{"trace", SurfaceMethod::trace},
                                                        {"cast", SurfaceMethod::cast},
                                                        {"mesh", SurfaceMethod::mesh}});
    }
    if (const json* step = member(tracer, "cast_step")) {
        settings.tracer.cast_step =
            number(*step, "/render/tracer/cast_step", "a step in cells in (0, 4]",
                   [](double v) { return v > 0.0 && v <= 4.0; });
    }
    if (const json* bisection = member(tracer, "cast_bisection")) {
        settings.tracer.cast_bisection =
            int(integer(*bisection, "/render/tracer/cast_bisection", 0, 32,
                        "an integer in [0, 32] (bisection steps after the sign change)"));
    }
    if (const json* refine = member(tracer, "mesh_refine")) {
        const auto value = integer(*refine, "/render/tracer/mesh_refine", 1, 4, "1, 2 or 4");
        if (value == 3) bad(*refine, "/render/tracer/mesh_refine", "is not 1, 2 or 4", "1, 2 or 4");
        settings.tracer.mesh_refine = int(value);
    }
}

void RenderReader::read_caustics(const json& render, RenderSettings& settings) const {
    CausticSettings& caustics = settings.caustics;
    const glm::dvec2 extent = settings.chessboard.extent;
    const auto size_map = [&] {
        const double texel = std::max(extent.x, extent.y) / caustics.resolution;
        caustics.texels = {int(std::max(1L, std::lround(extent.x / texel))),
                           int(std::max(1L, std::lround(extent.y / texel)))};
        return texel;
    };
    const json* value = find(render, "caustics");
    constexpr std::string_view expected =
        R"("off" or an object {"photons": n, "resolution": r, "kernel_radius": r})";
    if (!value || (value->is_string() && value->get<std::string>() == "off")) {
        caustics.kernel_radius = default_kernel_texels * size_map();
        return;
    }
    if (value->is_string()) bad(*value, "/render/caustics", "is not a known setting", expected);
    require_object(*value, "/render/caustics", expected);
    check_keys(*value, "/render/caustics", {"photons", "resolution", "kernel_radius"});
    caustics.enabled = true;
    if (const json* photons = find(*value, "photons")) {
        caustics.photons = integer(*photons, "/render/caustics/photons", 1, max_photons,
                                   "an integer in [1, 2^31 - 1]");
    }
    if (const json* resolution = find(*value, "resolution")) {
        caustics.resolution =
            int(integer(*resolution, "/render/caustics/resolution", 1, max_caustic_resolution,
                        fmt::format("an integer in [1, {}] (texels along the board's longest_side "
                                    "side)",
                                    max_caustic_resolution)));
    }
    caustics.kernel_radius = default_kernel_texels * size_map();
    if (const json* radius = find(*value, "kernel_radius")) {
        caustics.kernel_radius =
            number(*radius, "/render/caustics/kernel_radius", "a number > 0 (world units)",
                   [](double r) { return r > 0.0; });
    }
    if (settings.light.type == LightType::none) {
        bad(*value, "/render/caustics", "needs a light, but /render/light/type is \"none\"",
            R"("off", or a "point" or "directional" light)");
    }
    if (settings.chessboard.shading == SurfaceShading::unlit) {
        bad(*value, "/render/caustics",
            "needs a lit board, but /render/chessboard/shading is \"unlit\"",
            R"("off", or a "lit" chessboard)");
    }
}

json vec3_json(const glm::dvec3& v) {
    return json::array({v.x, v.y, v.z});
}

}  // namespace

RenderSettings parse_render_settings(const Scene& scene) {
    RenderSettings settings = RenderReader(scene).read();
    settings.liquid_shapes = scene.liquid;
    settings.gas_shapes = scene.gas;
    settings.obstacle_shapes = scene.obstacles;
    return settings;
}

nlohmann::json render_settings_to_json(const RenderSettings& s) {
    const CameraSettings& c = s.camera;
    const Chessboard& b = s.chessboard;
    json boxes = json::array();
    for (const Box& box : s.boxes) {
        boxes.push_back({{"min", vec3_json(box.min)},
                         {"max", vec3_json(box.max)},
                         {"color", vec3_json(box.color)}});
    }
    json light = {{"type", light_type_name(s.light.type)}};
    if (s.light.type == LightType::point) light["position"] = vec3_json(s.light.position);
    if (s.light.type == LightType::directional) light["direction"] = vec3_json(s.light.direction);
    if (s.light.type != LightType::none) {
        light["color"] = vec3_json(s.light.color);
        light["intensity"] = s.light.intensity;
    }
    json sky =
        s.sky.with_environment_map()
            ? json{{"environment_map",
                    std::filesystem::absolute(s.sky.environment_map).lexically_normal().string()}}
            : json{{"color", vec3_json(s.sky.color)}};
    json caustics = "off";
    if (s.caustics.enabled) {
        caustics = {{"photons", s.caustics.photons},
                    {"resolution", s.caustics.resolution},
                    {"kernel_radius", s.caustics.kernel_radius}};
    }
    return {
        {"camera",
         {{"position", vec3_json(c.position)},
          {"look_at", vec3_json(c.look_at)},
          {"up", vec3_json(c.up)},
          {"fov_deg", c.fov_deg},
          {"width", c.width},
          {"height", c.height},
          {"samples_per_pixel", c.samples_per_pixel},
          {"seed", c.seed}}},
        {"volume", {{"origin", vec3_json(s.volume.origin)}, {"cell_size", s.volume.cell_size}}},
        {"chessboard",
         {{"origin", vec3_json(b.origin)},
          {"extent", {b.extent.x, b.extent.y}},
          {"square_size", b.square_size},
          {"colors", {vec3_json(b.colors[0]), vec3_json(b.colors[1])}},
          {"outside_color", vec3_json(b.outside_color)},
          {"shading", shading_name(b.shading)}}},
        {"boxes", boxes},
        {"light", light},
        {"sky", sky},
        {"liquid", {{"ior", s.liquid.ior}, {"absorption", vec3_json(s.liquid.absorption)}}},
        {"tracer",
         {{"max_depth", s.tracer.max_depth},
          {"normals", normal_mode_name(s.tracer.normals)},
          {"iso", s.tracer.iso},
          {"method", surface_method_name(s.tracer.method)},
          {"cast_step", s.tracer.cast_step},
          {"cast_bisection", s.tracer.cast_bisection},
          {"mesh_refine", s.tracer.mesh_refine}}},
        {"caustics", caustics},
    };
}

}  // namespace lbmtrace
