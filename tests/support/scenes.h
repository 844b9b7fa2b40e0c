#pragma once
// Scenes built in code for tests: boxes of liquid with chosen faces, render settings from a
// render section, no file needed.
#include <string>

#include <nlohmann/json.hpp>

#include "common/render_settings.h"
#include "common/scene.h"

namespace lbmtrace::test {

/// A domain of nx x ny x nz cells, every face `face_type`, filled with liquid below height
/// `liquid_height` along y (the whole domain when it is >= ny).
inline Scene box_scene(int nx, int ny, int nz, BoundaryType face_type, double liquid_height = 1e9) {
    Scene s;
    s.name = "test_box";
    s.cells = {nx, ny, nz};
    for (auto& f : s.faces) f.type = face_type;
    Shape liquid;
    liquid.kind = Shape::Kind::box;
    liquid.min = glm::dvec3(-1.0);
    liquid.max = glm::dvec3(nx + 1.0, std::min<double>(liquid_height, ny + 1.0), nz + 1.0);
    s.liquid.push_back(liquid);
    s.physics.collision = CollisionModel::bgk;
    s.physics.tau = 1.0;
    return s;
}

inline void set_axis(Scene& s, int axis, BoundaryType type) {
    s.faces[2 * axis].type = type;
    s.faces[2 * axis + 1].type = type;
}

/// The settings that `render` gives as the render section of a scene of `cells` cells (named
/// `name`, file `name`.json in errors).
inline RenderSettings render_settings_for(const glm::ivec3& cells, const nlohmann::json& render,
                                          const std::string& name = "render_test") {
    Scene s;
    s.name = name;
    s.file = name + ".json";
    s.cells = cells;
    s.render = render;
    return parse_render_settings(s);
}

/// A 16 x 16 view of the floor beyond the board only, over a 32^3 domain (the board covers its
/// footprint, x in [0, 32]; these rays meet the plane at x from 56 to 110), with the board's
/// shading ("unlit" or "lit") and an outside_color of (0.25, 0.5, 0.75).
inline RenderSettings beyond_the_board_settings(const std::string& shading) {
    Scene scene;
    scene.name = "beyond";
    scene.file = "beyond.json";
    scene.cells = glm::ivec3(32);
    scene.render = {{"camera",
                     {{"width", 16},
                      {"height", 16},
                      {"fov_deg", 20},
                      {"position", {16, 30, 16}},
                      {"look_at", {90, 0, 16}}}},
                    {"chessboard", {{"outside_color", {0.25, 0.5, 0.75}}, {"shading", shading}}}};
    return parse_render_settings(scene);
}

}  // namespace lbmtrace::test
