// The render section of a scene: defaults for the domain, every field, errors with their JSON
// pointers, and what the settings tell the planner.
#include "common/render_settings.h"

#include <unistd.h>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "common/camera.h"
#include "common/errors.h"

namespace lbmtrace {
namespace {

using nlohmann::json;

constexpr double pi = std::numbers::pi;

Scene scene_with(const json& render, glm::ivec3 cells = {64, 32, 48}) {
    Scene scene;
    scene.name = "tiny";
    scene.file = "test.json";
    scene.cells = cells;
    scene.render = render;
    return scene;
}

std::string parse_error(const Scene& scene) {
    try {
        parse_render_settings(scene);
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

/// Expects `render` to fail with a message that starts with "test.json: <pointer>: " and
/// contains every one of `parts`.
void expect_error(const json& render, const std::string& pointer,
                  std::initializer_list<std::string> parts) {
    const std::string message = parse_error(scene_with(render));
    std::printf("  error: %s\n", message.c_str());
    ASSERT_FALSE(message.empty()) << "parsed without error: " << render.dump();
    EXPECT_EQ(message.rfind("test.json: " + pointer + ": ", 0), 0u) << message;
    for (const std::string& part : parts) {
        EXPECT_NE(message.find(part), std::string::npos) << "'" << part << "' not in: " << message;
    }
}

/// Every corner of the volume's box projects inside the image.
void expect_box_in_view(const RenderSettings& settings) {
    const Camera camera(settings.camera);
    const glm::dvec3 low = settings.volume.box_min(), high = settings.volume.box_max();
    for (int corner = 0; corner < 8; ++corner) {
        const glm::dvec3 p{corner & 1 ? high.x : low.x, corner & 2 ? high.y : low.y,
                           corner & 4 ? high.z : low.z};
        const auto pixel = camera.project(p);
        ASSERT_TRUE(pixel.has_value());
        EXPECT_GE(pixel->x, 0.0);
        EXPECT_LE(pixel->x, camera.width());
        EXPECT_GE(pixel->y, 0.0);
        EXPECT_LE(pixel->y, camera.height());
    }
}

// ---------------------------------------------------------------------------------------------
// Defaults and fields

TEST(RenderSettings, EmptyObjectTakesEveryDefault) {
    const RenderSettings s = parse_render_settings(scene_with(json::object()));
    // Camera: a 3/4 elevated view of the box centre.
    EXPECT_EQ(s.camera.width, 256);
    EXPECT_EQ(s.camera.height, 256);
    EXPECT_EQ(s.camera.samples_per_pixel, 1);
    EXPECT_EQ(s.camera.seed, 0u);
    EXPECT_EQ(s.camera.fov_deg, 40.0);
    EXPECT_EQ(s.camera.up, glm::dvec3(0, 1, 0));
    EXPECT_EQ(s.camera.look_at, glm::dvec3(32, 16, 24));
    const glm::dvec3 eye = glm::normalize(s.camera.position - s.camera.look_at);
    EXPECT_NEAR(std::asin(eye.y) * 180 / pi, 30.0, 1e-9);
    EXPECT_NEAR(std::atan2(eye.x, eye.z) * 180 / pi, 45.0, 1e-9);
    const double radius = 0.5 * glm::length(glm::dvec3(64, 32, 48));
    EXPECT_NEAR(glm::distance(s.camera.position, s.camera.look_at),
                radius / std::sin(20.0 * pi / 180), 1e-9);
    expect_box_in_view(s);
    // Volume: world = lattice coordinates.
    EXPECT_EQ(s.volume.cells, glm::ivec3(64, 32, 48));
    EXPECT_EQ(s.volume.origin, glm::dvec3(0.0));
    EXPECT_EQ(s.volume.cell_size, 1.0);
    // Board: squares of 64 / 8 = 8, a margin of 16 on every side, centred under the volume.
    EXPECT_EQ(s.chessboard.square_size, 8.0);
    EXPECT_EQ(s.chessboard.extent, glm::dvec2(96, 80));
    EXPECT_EQ(s.chessboard.origin, glm::dvec3(-16, 0, -16));
    EXPECT_EQ(s.chessboard.colors[0], glm::dvec3(0.8));
    EXPECT_EQ(s.chessboard.colors[1], glm::dvec3(0.1));
    EXPECT_EQ(s.chessboard.outside_color, glm::dvec3(0.4));
    EXPECT_EQ(s.chessboard.shading, SurfaceShading::lit);
    EXPECT_TRUE(s.boxes.empty());
    // Light: above the box, bright enough that a white board's radiance is about 1.
    EXPECT_EQ(s.light.type, LightType::point);
    EXPECT_EQ(s.light.position, glm::dvec3(0, 128, 56));
    EXPECT_NEAR(s.light.intensity, pi * (32 * 32 + 128 * 128 + 32 * 32), 1e-9);
    EXPECT_EQ(s.light.color, glm::dvec3(1.0));
    EXPECT_EQ(s.sky.color, glm::dvec3(0.6, 0.7, 0.85));
    EXPECT_FALSE(s.sky.with_environment_map());
    EXPECT_EQ(s.liquid.ior, 1.333);
    EXPECT_EQ(s.liquid.absorption, glm::dvec3(0.0));
    EXPECT_EQ(s.tracer.max_depth, 8);
    EXPECT_EQ(s.tracer.normals, NormalMode::gradient);
    EXPECT_EQ(s.tracer.iso, 0.5);
    EXPECT_FALSE(s.caustics.enabled);
    EXPECT_TRUE(s.needs_liquid_tracing());
    EXPECT_FALSE(s.with_caustics());
    EXPECT_TRUE(s.with_shadow_rays());
}

TEST(RenderSettings, DefaultCameraSeesTheWholeBoxForAnyDomain) {
    for (const glm::ivec3 cells : {glm::ivec3(64), glm::ivec3(120, 60, 1), glm::ivec3(1, 1, 200),
                                   glm::ivec3(256, 8, 8), glm::ivec3(1)}) {
        for (const auto& [width, height] : {std::pair{256, 256}, {640, 120}, {90, 400}}) {
            const json render = {{"camera", {{"width", width}, {"height", height}}},
                                 {"volume", {{"cell_size", 0.25}, {"origin", {5, 1, -3}}}}};
            const RenderSettings s = parse_render_settings(scene_with(render, cells));
            expect_box_in_view(s);
            // The view is tight: the bounding sphere touches the narrower field of view.
            const double half =
                std::min(20.0 * pi / 180, std::atan(std::tan(20.0 * pi / 180) * width / height));
            EXPECT_NEAR(glm::distance(s.camera.position, s.camera.look_at),
                        0.125 * glm::length(glm::dvec3(cells)) / std::sin(half), 1e-9);
        }
    }
}

TEST(RenderSettings, GoldenScenesTakeTheirDefaults) {
    const std::filesystem::path golden = std::filesystem::path(LBMTRACE_SOURCE_DIR) / "golden";
    int count = 0;
    for (const auto& entry : std::filesystem::directory_iterator(golden)) {
        const std::filesystem::path file = entry.path() / "scene.json";
        if (!std::filesystem::exists(file)) continue;
        const Scene scene = load_scene(file);
        const RenderSettings s = parse_render_settings(scene);
        std::printf("  %-14s eye [%.4g, %.4g, %.4g]  board %g x %g (squares of %g)  boxes %zu\n",
                    entry.path().filename().c_str(), s.camera.position.x, s.camera.position.y,
                    s.camera.position.z, s.chessboard.extent.x, s.chessboard.extent.y,
                    s.chessboard.square_size, s.boxes.size());
        // The default camera frames the whole box; a golden scene may choose a closer view.
        if (!scene.render.contains("camera")) expect_box_in_view(s);
        ++count;
    }
    EXPECT_GE(count, 7);
}

TEST(RenderSettings, EveryFieldIsParsed) {
    const json render = R"({
        "camera": {"position": [1, 2, 3], "look_at": [4, 5, 7], "up": [0, 0, 1],
                   "fov_deg": 65.5, "width": 320, "height": 200, "samples_per_pixel": 16,
                   "seed": 4294967295},
        "volume": {"origin": [10, 20, 30], "cell_size": 0.5},
        "chessboard": {"origin": [-5, -1, -6], "extent": [40, 30], "square_size": 2.5,
                       "colors": [[1, 0.5, 0], [0, 0, 0.25]], "outside_color": [0.3, 0.2, 0.1],
                       "shading": "lit"},
        "boxes": [{"min": [0, 0, 0], "max": [1, 2, 3], "color": [0.2, 0.4, 0.6]},
                  {"min": [-1, -2, -3], "max": [0, 0, 0]}],
        "light": {"type": "directional", "direction": [0, -2, 0], "color": [1, 0.9, 0.8],
                  "intensity": 2.5},
        "sky": {"color": [0.1, 0.2, 3.0]},
        "liquid": {"ior": 1.5, "absorption": [0.1, 0.02, 0]},
        "tracer": {"max_depth": 32, "normals": "smooth", "iso": 0.25},
        "caustics": {"photons": 1000, "resolution": 64, "kernel_radius": 0.75}
    })"_json;
    const RenderSettings s = parse_render_settings(scene_with(render));
    EXPECT_EQ(s.camera.position, glm::dvec3(1, 2, 3));
    EXPECT_EQ(s.camera.look_at, glm::dvec3(4, 5, 7));
    EXPECT_EQ(s.camera.up, glm::dvec3(0, 0, 1));
    EXPECT_EQ(s.camera.fov_deg, 65.5);
    EXPECT_EQ(s.camera.width, 320);
    EXPECT_EQ(s.camera.height, 200);
    EXPECT_EQ(s.camera.samples_per_pixel, 16);
    EXPECT_EQ(s.camera.seed, 4294967295u);
    EXPECT_EQ(s.volume.origin, glm::dvec3(10, 20, 30));
    EXPECT_EQ(s.volume.cell_size, 0.5);
    EXPECT_EQ(s.volume.box_max(), glm::dvec3(42, 36, 54));
    EXPECT_EQ(s.chessboard.origin, glm::dvec3(-5, -1, -6));
    EXPECT_EQ(s.chessboard.extent, glm::dvec2(40, 30));
    EXPECT_EQ(s.chessboard.square_size, 2.5);
    EXPECT_EQ(s.chessboard.colors[0], glm::dvec3(1, 0.5, 0));
    EXPECT_EQ(s.chessboard.colors[1], glm::dvec3(0, 0, 0.25));
    EXPECT_EQ(s.chessboard.outside_color, glm::dvec3(0.3, 0.2, 0.1));
    ASSERT_EQ(s.boxes.size(), 2u);
    EXPECT_EQ(s.boxes[0].max, glm::dvec3(1, 2, 3));
    EXPECT_EQ(s.boxes[0].color, glm::dvec3(0.2, 0.4, 0.6));
    EXPECT_EQ(s.boxes[1].min, glm::dvec3(-1, -2, -3));
    EXPECT_EQ(s.boxes[1].color, glm::dvec3(0.5));
    EXPECT_EQ(s.light.type, LightType::directional);
    EXPECT_EQ(s.light.direction, glm::dvec3(0, -1, 0));
    EXPECT_EQ(s.light.color, glm::dvec3(1, 0.9, 0.8));
    EXPECT_EQ(s.light.intensity, 2.5);
    EXPECT_EQ(s.sky.color, glm::dvec3(0.1, 0.2, 3.0));
    EXPECT_EQ(s.liquid.ior, 1.5);
    EXPECT_EQ(s.liquid.absorption, glm::dvec3(0.1, 0.02, 0));
    EXPECT_EQ(s.tracer.max_depth, 32);
    EXPECT_EQ(s.tracer.normals, NormalMode::smooth);
    EXPECT_EQ(s.tracer.iso, 0.25);
    EXPECT_TRUE(s.caustics.enabled);
    EXPECT_EQ(s.caustics.photons, 1000);
    EXPECT_EQ(s.caustics.resolution, 64);
    EXPECT_EQ(s.caustics.texels, glm::ivec2(64, 48));
    EXPECT_EQ(s.caustics.kernel_radius, 0.75);
    EXPECT_TRUE(s.with_caustics());

    // The other forms: point and no light, unlit board (radiance may exceed 1), caustics "off".
    const json other = R"({
        "chessboard": {"shading": "unlit", "colors": [[2, 2, 2], [0, 0, 0]]},
        "light": {"type": "point", "position": [0, 50, 0], "intensity": 7},
        "caustics": "off"
    })"_json;
    const RenderSettings t = parse_render_settings(scene_with(other));
    EXPECT_EQ(t.chessboard.shading, SurfaceShading::unlit);
    EXPECT_EQ(t.chessboard.colors[0], glm::dvec3(2.0));
    EXPECT_EQ(t.light.position, glm::dvec3(0, 50, 0));
    EXPECT_EQ(t.light.intensity, 7.0);
    EXPECT_FALSE(t.caustics.enabled);
    EXPECT_FALSE(t.with_shadow_rays());
    const RenderSettings u = parse_render_settings(scene_with({{"light", {{"type", "none"}}}}));
    EXPECT_EQ(u.light.type, LightType::none);
    EXPECT_FALSE(u.with_shadow_rays());
    // Caustics with every default: 2^20 photons, 512 texels, a 2-texel kernel.
    const RenderSettings v = parse_render_settings(scene_with({{"caustics", json::object()}}));
    EXPECT_EQ(v.caustics.photons, 1 << 20);
    EXPECT_EQ(v.caustics.texels, glm::ivec2(512, 427));  // board 96 x 80
    EXPECT_NEAR(v.caustics.kernel_radius, 2.0 * 96 / 512, 1e-12);
}

TEST(RenderSettings, BoardAndVolumePlaceEachOther) {
    // Only the board given: the volume rests on its centre.
    const RenderSettings on_board = parse_render_settings(
        scene_with({{"chessboard", {{"origin", {100, 5, 200}}, {"extent", {80, 60}}}},
                    {"volume", {{"cell_size", 0.5}}}}));
    EXPECT_EQ(on_board.volume.origin, glm::dvec3(100 + 40 - 16, 5, 200 + 30 - 12));
    // Only the volume given: the board lies centred under it on y = 0, its size from the
    // footprint (32 x 24 world units: squares of 4, 12 x 10 of them).
    const RenderSettings under = parse_render_settings(
        scene_with({{"volume", {{"origin", {10, 3, 20}}, {"cell_size", 0.5}}}}));
    EXPECT_EQ(under.chessboard.square_size, 4.0);
    EXPECT_EQ(under.chessboard.extent, glm::dvec2(48, 40));
    EXPECT_EQ(under.chessboard.origin, glm::dvec3(10 + 16 - 24, 0, 20 + 12 - 20));
    // A given square size keeps whole squares in the default extent.
    const RenderSettings squares =
        parse_render_settings(scene_with({{"chessboard", {{"square_size", 7}}}}));
    EXPECT_EQ(squares.chessboard.extent, glm::dvec2(98, 84));  // 96 -> 14 squares, 80 -> 12
}

TEST(RenderSettings, ChessboardColours) {
    Chessboard board;
    board.origin = {-2.0, 0.0, 1.0};
    board.extent = {4.0, 3.0};
    board.square_size = 1.0;
    board.colors = {glm::dvec3(1.0), glm::dvec3(0.0)};
    board.outside_color = glm::dvec3(0.5);
    EXPECT_EQ(board.color_at(-2.0, 1.0), glm::dvec3(1.0));  // the origin's square
    EXPECT_EQ(board.color_at(-0.5, 1.5), glm::dvec3(0.0));
    EXPECT_EQ(board.color_at(-0.5, 2.5), glm::dvec3(1.0));
    EXPECT_EQ(board.color_at(1.99, 3.99), glm::dvec3(0.0));
    EXPECT_EQ(board.color_at(2.0, 2.0), glm::dvec3(0.5));  // half-open extent
    EXPECT_EQ(board.color_at(-2.01, 2.0), glm::dvec3(0.5));
    EXPECT_EQ(board.color_at(0.0, 4.0), glm::dvec3(0.5));
    EXPECT_EQ(board.color_at(std::nan(""), 2.0), glm::dvec3(0.5));
}

TEST(RenderSettings, SimulationObstaclesBecomeBoxes) {
    Scene scene = scene_with(json::object(), {32, 16, 8});
    Shape box;
    box.kind = Shape::Kind::box;
    box.min = {-4, 0, 2};
    box.max = {8, 4, 20};  // clipped to the domain, as the simulation does
    Shape sphere;
    sphere.kind = Shape::Kind::sphere;
    sphere.center = {16, 8, 4};
    sphere.radius = 2;
    scene.obstacles = {box, sphere};
    scene.render = {{"volume", {{"origin", {1, 2, 3}}, {"cell_size", 2}}}};
    const RenderSettings by_default = parse_render_settings(scene);
    ASSERT_EQ(by_default.boxes.size(), 1u);
    EXPECT_EQ(by_default.boxes[0].min, glm::dvec3(1, 2, 7));
    EXPECT_EQ(by_default.boxes[0].max, glm::dvec3(17, 10, 19));
    EXPECT_EQ(by_default.boxes[0].color, glm::dvec3(0.5));

    scene.render["boxes"] = json::array();
    EXPECT_TRUE(parse_render_settings(scene).boxes.empty());
    scene.render["boxes"] = R"([{"from_simulation": true, "color": [0, 1, 0]},
                                {"min": [0, 0, 0], "max": [1, 1, 1]}])"_json;
    const RenderSettings listed = parse_render_settings(scene);
    ASSERT_EQ(listed.boxes.size(), 2u);
    EXPECT_EQ(listed.boxes[0].color, glm::dvec3(0, 1, 0));
    EXPECT_EQ(listed.boxes[1].max, glm::dvec3(1.0));
}

TEST(RenderSettings, WhatTheSceneNeeds) {
    const auto settings = [](const json& render) {
        return parse_render_settings(scene_with(render));
    };
    const json invisible = {{"ior", 1}, {"absorption", {0, 0, 0}}};
    EXPECT_FALSE(settings({{"liquid", invisible}}).needs_liquid_tracing());
    EXPECT_FALSE(settings({{"liquid", {{"ior", 1.0}}}}).needs_liquid_tracing());
    EXPECT_TRUE(
        settings({{"liquid", {{"ior", 1}, {"absorption", {0, 0, 0.1}}}}}).needs_liquid_tracing());
    EXPECT_TRUE(settings({{"liquid", {{"ior", 1.0001}}}}).needs_liquid_tracing());
    EXPECT_TRUE(settings(json::object()).needs_liquid_tracing());
    // Caustics need something that bends light: none from an invisible or merely dark liquid.
    EXPECT_TRUE(settings({{"caustics", json::object()}}).with_caustics());
    EXPECT_FALSE(settings({{"caustics", json::object()}, {"liquid", invisible}}).with_caustics());
    EXPECT_FALSE(settings({{"caustics", json::object()},
                           {"liquid", {{"ior", 1}, {"absorption", {1, 1, 1}}}}})
                     .with_caustics());
    EXPECT_FALSE(settings({{"caustics", "off"}}).with_caustics());
}

TEST(RenderSettings, WrittenSettingsReadBackTheSame) {
    Scene scene = scene_with(R"({
        "camera": {"fov_deg": 33, "width": 100, "height": 50, "samples_per_pixel": 4},
        "light": {"type": "directional"},
        "liquid": {"absorption": [0.5, 0, 0]},
        "caustics": {"photons": 5000}
    })"_json);
    Shape box;
    box.kind = Shape::Kind::box;
    box.min = {1, 1, 1};
    box.max = {4, 4, 4};
    scene.obstacles = {box};
    const json written = render_settings_to_json(parse_render_settings(scene));
    scene.render = written;
    const json again = render_settings_to_json(parse_render_settings(scene));
    EXPECT_EQ(again, written) << written.dump(2) << "\n" << again.dump(2);
}

// ---------------------------------------------------------------------------------------------
// Errors

TEST(RenderSettingsErrors, KeysTypesAndRanges) {
    expect_error({{"camera", {{"fov_deg", 200}}}}, "/render/camera/fov_deg",
                 {"200 is out of range; expected a number in (0, 180)"});
    expect_error({{"camera", {{"fov_deg", 0}}}}, "/render/camera/fov_deg", {"out of range"});
    expect_error({{"camera", {{"fov", 40}}}}, "/render/camera/fov",
                 {"unknown key; expected one of position, look_at, up, fov_deg"});
    expect_error({{"cameras", json::object()}}, "/render/cameras", {"unknown key"});
    expect_error({{"camera", {{"width", 0}}}}, "/render/camera/width",
                 {"0 is out of range; expected an integer in [1, 16384]"});
    expect_error({{"camera", {{"height", 12.5}}}}, "/render/camera/height", {"not an integer"});
    expect_error({{"camera", {{"samples_per_pixel", 4097}}}}, "/render/camera/samples_per_pixel",
                 {"out of range", "[1, 4096]"});
    expect_error({{"camera", {{"seed", -1}}}}, "/render/camera/seed", {"out of range"});
    expect_error({{"camera", {{"position", {1, 2}}}}}, "/render/camera/position",
                 {"has 2 elements"});
    expect_error({{"camera", {{"up", {0, 0, 0}}}}}, "/render/camera/up", {"is zero"});
    expect_error({{"camera", {{"position", {32, 100, 24}}}}}, "/render/camera/up",
                 {"(the default) is parallel to the view direction [0, -1, 0]"});
    expect_error({{"camera", {{"position", {32, 16, 24}}}}}, "/render/camera/position",
                 {"is the look_at point"});
    expect_error({{"camera", "wide"}}, "/render/camera", {"has the wrong type (string)"});
    expect_error({{"volume", {{"cell_size", 0}}}}, "/render/volume/cell_size",
                 {"0 is out of range; expected a number > 0"});
    expect_error({{"chessboard", {{"extent", {10, -1}}}}}, "/render/chessboard/extent/1",
                 {"-1 is out of range"});
    expect_error(R"({"chessboard": {"colors": [[1, 1, 1]]}})"_json, "/render/chessboard/colors",
                 {"has 1 elements; expected two colors"});
    expect_error(R"({"chessboard": {"colors": [[1, 1, 1], [0, 1.5, 0]]}})"_json,
                 "/render/chessboard/colors/1/1", {"1.5 is out of range", "in [0, 1]"});
    expect_error({{"chessboard", {{"shading", "glossy"}}}}, "/render/chessboard/shading",
                 {R"("glossy" is not a known name; expected one of "lit", "unlit")"});
    expect_error(R"({"boxes": [{"min": [0, 0, 0], "max": [1, 0, 1]}]})"_json, "/render/boxes/0/max",
                 {"is not above min [0, 0, 0]"});
    expect_error(R"({"boxes": [{"min": [0, 0, 0]}]})"_json, "/render/boxes/0/max", {"missing"});
    expect_error(R"({"boxes": [{"from_simulation": true, "min": [0, 0, 0]}]})"_json,
                 "/render/boxes/0/min", {"is given with from_simulation"});
    expect_error(R"({"boxes": [{"from_simulation": 1}]})"_json, "/render/boxes/0/from_simulation",
                 {"has the wrong type (number); expected true or false"});
    expect_error(R"({"boxes": {"min": [0, 0, 0]}})"_json, "/render/boxes",
                 {"has the wrong type (object); expected an array of boxes"});
    expect_error({{"light", {{"type", "spot"}}}}, "/render/light/type",
                 {R"(one of "none", "point", "directional")"});
    expect_error({{"light", {{"type", "directional"}, {"position", {0, 9, 0}}}}},
                 "/render/light/position",
                 {R"(is given for a light of type "directional")", "only for a point light"});
    expect_error({{"light", {{"type", "none"}, {"intensity", 3}}}}, "/render/light/intensity",
                 {R"(is given for a light of type "none")"});
    expect_error({{"light", {{"type", "directional"}, {"direction", {0, 0, 0}}}}},
                 "/render/light/direction", {"is zero"});
    expect_error({{"light", {{"intensity", 0}}}}, "/render/light/intensity",
                 {"out of range", "> 0"});
    expect_error({{"light", {{"color", {1, -1, 1}}}}}, "/render/light/color/1",
                 {"-1 is out of range; expected a channel >= 0"});
    expect_error({{"sky", {{"color", {1, 1, 1}}, {"environment_map", "a.exr"}}}},
                 "/render/sky/environment_map", {"is given together with /render/sky/color"});
    expect_error({{"liquid", {{"ior", 0.9}}}}, "/render/liquid/ior",
                 {"0.9 is out of range; expected a number >= 1"});
    expect_error({{"liquid", {{"absorption", {0, -0.1, 0}}}}}, "/render/liquid/absorption/1",
                 {"out of range", ">= 0"});
    expect_error({{"tracer", {{"max_depth", 0}}}}, "/render/tracer/max_depth",
                 {"0 is out of range; expected an integer in [1, 32] (the camera ray is level 1)"});
    expect_error({{"tracer", {{"max_depth", 33}}}}, "/render/tracer/max_depth", {"[1, 32]"});
    expect_error({{"tracer", {{"normals", "flat"}}}}, "/render/tracer/normals",
                 {R"(one of "gradient", "smooth")"});
    expect_error({{"tracer", {{"iso", 1}}}}, "/render/tracer/iso", {"in (0, 1)"});
    expect_error({{"caustics", "on"}}, "/render/caustics", {R"("on" is not a known setting)"});
    expect_error({{"caustics", true}}, "/render/caustics", {"has the wrong type (boolean)"});
    expect_error({{"caustics", {{"photons", 0}}}}, "/render/caustics/photons", {"out of range"});
    expect_error({{"caustics", {{"resolution", 9000}}}}, "/render/caustics/resolution",
                 {"[1, 8192]"});
    expect_error({{"caustics", {{"kernel_radius", -1}}}}, "/render/caustics/kernel_radius",
                 {"out of range"});
    expect_error({{"caustics", json::object()}, {"light", {{"type", "none"}}}}, "/render/caustics",
                 {"needs a light"});
    expect_error({{"caustics", json::object()}, {"chessboard", {{"shading", "unlit"}}}},
                 "/render/caustics", {"needs a lit board"});
}

TEST(RenderSettingsErrors, RenderMustBeAnObject) {
    const std::string message = parse_error(scene_with(json::array()));
    EXPECT_EQ(message.rfind("test.json: /render: [] has the wrong type (array)", 0), 0u) << message;
    // Built-in scenes (no file) are named by their name.
    Scene scene = scene_with({{"tracer", {{"max_depth", 0}}}});
    scene.file.clear();
    EXPECT_EQ(parse_error(scene).rfind("tiny: /render/tracer/max_depth: ", 0), 0u);
}

/// A scene file in a fresh temporary folder, removed with it.
class TempFolder {
  public:
    TempFolder() {
        char pattern[] = "/tmp/render_settings_test_XXXXXX";
        path_ = mkdtemp(pattern);
    }
    ~TempFolder() { std::filesystem::remove_all(path_); }
    const std::filesystem::path& path() const { return path_; }

  private:
    std::filesystem::path path_;
};

TEST(RenderSettingsErrors, EnvironmentMapMustExist) {
    const TempFolder folder;
    Scene scene = scene_with({{"sky", {{"environment_map", "maps/sky.exr"}}}});
    scene.file = folder.path() / "scene.json";
    const std::string expected_path = (folder.path() / "maps/sky.exr").string();

    std::string message = parse_error(scene);
    std::printf("  error: %s\n", message.c_str());
    EXPECT_EQ(message.rfind(scene.file.string() +
                                ": /render/sky/environment_map: \"maps/sky.exr\""
                                " names no file (" +
                                expected_path + ")",
                            0),
              0u)
        << message;

    std::filesystem::create_directories(folder.path() / "maps/sky.exr");
    message = parse_error(scene);
    EXPECT_NE(message.find("is a directory"), std::string::npos) << message;
    std::filesystem::remove(folder.path() / "maps/sky.exr");

    std::ofstream(folder.path() / "maps/sky.exr") << "not really an image";
    const RenderSettings settings = parse_render_settings(scene);
    EXPECT_TRUE(settings.sky.with_environment_map());
    EXPECT_EQ(settings.sky.environment_map, folder.path() / "maps/sky.exr");

    scene.render = {{"sky", {{"environment_map", ""}}}};
    EXPECT_NE(parse_error(scene).find("/render/sky/environment_map: \"\" is empty"),
              std::string::npos);
}

}  // namespace
}  // namespace lbmtrace
