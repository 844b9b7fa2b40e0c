#include "common/scene.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <set>
#include <string_view>
#include <utility>

#include <fmt/format.h>
#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "common/errors.h"
#include "common/json_fields.h"

namespace lbmtrace {

// ---------------------------------------------------------------------------------------------
// Shapes

double Shape::signed_distance(const glm::dvec3& p) const {
    switch (kind) {
        case Kind::box: {
            const glm::dvec3 d = glm::abs(p - 0.5 * (min + max)) - 0.5 * (max - min);
            const double outside = glm::length(glm::max(d, glm::dvec3(0.0)));
            const double inside = std::min(std::max({d.x, d.y, d.z}), 0.0);
            return outside + inside;
        }
        case Kind::sphere:
            return glm::length(p - center) - radius;
        case Kind::half_sphere: {
            // In the plane through the axis: h is the height above the cut, q the distance
            // from the axis. The solid is h >= 0 inside the ball; every case is exact.
            glm::dvec3 relative = p - center;
            const double h = axis_sign * relative[axis];
            relative[axis] = 0.0;
            const double q = glm::length(relative);
            if (h >= 0.0) {
                const double r = std::hypot(q, h);
                if (r > radius) return r - radius;
                return -std::min(radius - r, h);
            }
            if (q <= radius) return -h;
            return std::hypot(q - radius, h);
        }
    }
    return 0.0;
}

glm::dvec3 Shape::bounds_min() const {
    switch (kind) {
        case Kind::box:
            return min;
        case Kind::sphere:
            return center - radius;
        case Kind::half_sphere: {
            glm::dvec3 lower = center - radius;
            if (axis_sign > 0) lower[axis] = center[axis];
            return lower;
        }
    }
    return glm::dvec3(0.0);
}

glm::dvec3 Shape::bounds_max() const {
    switch (kind) {
        case Kind::box:
            return max;
        case Kind::sphere:
            return center + radius;
        case Kind::half_sphere: {
            glm::dvec3 upper = center + radius;
            if (axis_sign < 0) upper[axis] = center[axis];
            return upper;
        }
    }
    return glm::dvec3(0.0);
}

// ---------------------------------------------------------------------------------------------
// Names

const char* collision_name(CollisionModel model) {
    switch (model) {
        case CollisionModel::bgk:
            return "bgk";
        case CollisionModel::trt:
            return "trt";
        case CollisionModel::smagorinsky:
            return "smagorinsky";
    }
    return "?";
}

const char* boundary_name(BoundaryType type) {
    switch (type) {
        case BoundaryType::wall:
            return "wall";
        case BoundaryType::moving_wall:
            return "moving_wall";
        case BoundaryType::periodic:
            return "periodic";
    }
    return "?";
}

const char* gas_pressure_name(GasPressureModel model) {
    switch (model) {
        case GasPressureModel::automatic:
            return "auto";
        case GasPressureModel::constant:
            return "constant";
        case GasPressureModel::bubbles:
            return "bubbles";
    }
    return "?";
}

const char* excess_mass_name(ExcessMassModel model) {
    switch (model) {
        case ExcessMassModel::even:
            return "even";
        case ExcessMassModel::normal:
            return "normal";
    }
    return "?";
}

namespace {

using nlohmann::json;

constexpr int max_cells_per_axis = 4096;
constexpr std::int64_t max_total_cells = std::int64_t{1} << 31;
// A lid faster than the lattice sound speed cannot be represented.
const double max_wall_speed = 1.0 / std::sqrt(3.0);
// tau this close to 1/2 is a zero viscosity: the run would blow up at once. 1e-6 is 17 times
// float's spacing at 0.5 (6e-8): the float build still holds tau - 0.5 to within 6%.
constexpr double min_tau_margin = 1e-6;
// The float build stores tau (and TRT's tau-), so they must be finite as floats.
constexpr double max_float = double(std::numeric_limits<float>::max());
// Gravity that lifts a resting cell past the lattice sound speed within one step is no flow
// the lattice can represent (the instability check stops at |u| = 1/sqrt(3) too).
const double max_gravity = 1.0 / std::sqrt(3.0);
// C_s is 0.1 to 0.2 in practice: 1 is five times the largest, and beyond it the subgrid
// viscosity swamps the flow.
constexpr double max_smagorinsky_constant = 1.0;
// Shape positions and sizes beyond 2^24 cells: float no longer resolves whole cells there, and
// the domain has at most 4096 per axis.
constexpr double max_coordinate = 16777216.0;
// Scene files are a few kB; generated shape lists stay far below this. Anything larger is the
// wrong file (a volume given as the scene), and is refused before it is read into memory.
constexpr std::int64_t max_scene_file_bytes = std::int64_t{16} << 20;
// Containers open at once: the deepest scenes nest 5 (/liquid/0/box/min in the root object);
// 64 leaves room and keeps the recursive parts of nlohmann::json (copies, dump) far from the
// stack's end.
constexpr int max_json_depth = 64;
constexpr double default_lattice_velocity = 0.05;
const char* const axis_names = "xyz";

std::string axis_direction_name(int axis, int sign) {
    return fmt::format("{}{}", sign > 0 ? '+' : '-', axis_names[axis]);
}

std::int64_t total_cells(const glm::ivec3& cells) {
    return std::int64_t(cells.x) * cells.y * cells.z;
}

std::string domain_text(const glm::ivec3& cells) {
    return fmt::format("[0,{}]x[0,{}]x[0,{}]", cells.x, cells.y, cells.z);
}

json vec3_json(const glm::dvec3& v) {
    return json::array({v.x, v.y, v.z});
}

/// Lattice quantities that physical units give at `cells_x` cells along x.
struct LatticeFromUnits {
    double tau = 0.0;
    double viscosity = 0.0;
    glm::dvec3 gravity{0.0};
};

/// Fills the derived fields (dx, dt) of `units` and returns what they make of the physics.
LatticeFromUnits convert_units(UnitConversion& units, int cells_x) {
    const double dx = units.domain_length_m / cells_x;
    const double dt = units.lattice_velocity * dx / units.velocity_m_s;
    units.cell_size_m = dx;
    units.time_step_s = dt;
    LatticeFromUnits lattice;
    lattice.viscosity = units.viscosity_m2_s * dt / (dx * dx);
    lattice.tau = 3.0 * lattice.viscosity + 0.5;
    lattice.gravity = units.gravity_m_s2 * (dt * dt / dx);
    return lattice;
}

// ---------------------------------------------------------------------------------------------
// Reading a document. Every check names the JSON pointer of what it looked at.

class SceneReader : private JsonFields {
  public:
    explicit SceneReader(std::string source) : JsonFields(std::move(source)) {}

    Scene read(const json& document) const;

  private:
    glm::ivec3 parse_domain(const json& document) const;
    std::array<FaceBoundary, 6> parse_boundaries(const json& value) const;
    FaceBoundary parse_face(const json& value, const std::string& pointer, int face) const;
    /// `with_ramp`: liquid and gas shapes, which may give a fill ramp (obstacles may not).
    std::vector<Shape> parse_shapes(const json& value, const std::string& pointer,
                                    const glm::ivec3& cells, bool with_ramp) const;
    Shape parse_shape(const json& entry, const std::string& pointer, const glm::ivec3& cells,
                      bool with_ramp) const;
    /// A point [x, y, z] in cells, each component finite and within +-2^24.
    glm::dvec3 position(const json& value, const std::string& pointer,
                        std::string_view expected) const;
    double parse_ramp(const json& body, const std::string& body_pointer, const glm::ivec3& cells,
                      bool with_ramp) const;
    Physics parse_physics(const json* value, bool with_units) const;
    /// What tau, gravity and the collision model make of each other: checked once they are
    /// all known, naming the field that gave the value.
    void check_derived_physics(const Physics& physics, const json& document) const;
    UnitConversion parse_units(const json& value) const;
};

Scene SceneReader::read(const json& document) const {
    require_object(document, "", "a scene object");
    check_keys(document, "",
               {"name", "domain", "boundaries", "liquid", "gas", "obstacles", "physics", "units",
                "steps", "output_every", "render"});
    Scene scene;

    constexpr std::string_view name_expected = "a name of letters, digits, '_' and '-'";
    scene.name = string(required(document, "", "name", name_expected), "/name", name_expected);
    const bool name_ok =
        !scene.name.empty() && std::all_of(scene.name.begin(), scene.name.end(), [](char c) {
            return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                   c == '_' || c == '-';
        });
    if (!name_ok) bad(document["name"], "/name", "is not a valid name", name_expected);

    scene.cells = parse_domain(document);
    if (const json* boundaries = find(document, "boundaries")) {
        scene.faces = parse_boundaries(*boundaries);
    }
    if (const json* liquid = find(document, "liquid")) {
        scene.liquid = parse_shapes(*liquid, "/liquid", scene.cells, true);
    }
    if (const json* gas = find(document, "gas")) {
        scene.gas = parse_shapes(*gas, "/gas", scene.cells, true);
    }
    if (const json* obstacles = find(document, "obstacles")) {
        scene.obstacles = parse_shapes(*obstacles, "/obstacles", scene.cells, false);
    }

    const json* units = find(document, "units");
    scene.physics = parse_physics(find(document, "physics"), units != nullptr);
    if (units) {
        scene.units = parse_units(*units);
        const LatticeFromUnits lattice = convert_units(scene.units, scene.cells.x);
        if (!(lattice.tau - 0.5 >= min_tau_margin)) {
            bad((*units)["viscosity_m2_s"], "/units/viscosity_m2_s",
                fmt::format("gives tau = {} (lattice viscosity {:.3g}, dx = {:.3g} m, dt = "
                            "{:.3g} s), too close to 0.5",
                            lattice.tau, lattice.viscosity, scene.units.cell_size_m,
                            scene.units.time_step_s),
                "a viscosity that gives tau - 0.5 >= 1e-6 (raise viscosity_m2_s or "
                "lattice_velocity, or use fewer cells)");
        }
        scene.physics.tau = lattice.tau;
        scene.physics.gravity = lattice.gravity;
    }
    check_derived_physics(scene.physics, document);

    const int max_int = std::numeric_limits<int>::max();
    if (const json* steps = find(document, "steps")) {
        scene.steps = int(integer(*steps, "/steps", 0, max_int, "an integer >= 0"));
    }
    if (const json* every = find(document, "output_every")) {
        scene.output_every = int(integer(*every, "/output_every", 1, max_int, "an integer >= 1"));
    }
    if (const json* render = find(document, "render")) {
        require_object(*render, "/render", "an object (render settings)");
        scene.render = *render;
    }
    return scene;
}

glm::ivec3 SceneReader::parse_domain(const json& document) const {
    const json& domain = required(document, "", "domain", R"(an object {"cells": [nx, ny, nz]})");
    require_object(domain, "/domain", R"(an object {"cells": [nx, ny, nz]})");
    check_keys(domain, "/domain", {"cells"});
    const std::string expected =
        fmt::format("an array of 3 integers in [1, {}] [nx, ny, nz]", max_cells_per_axis);
    const json& cells = required(domain, "/domain", "cells", expected);
    if (!cells.is_array()) wrong_type(cells, "/domain/cells", expected);
    if (cells.size() != 3) {
        bad(cells, "/domain/cells", fmt::format("has {} elements", cells.size()), expected);
    }
    glm::ivec3 n;
    for (int a = 0; a < 3; ++a) {
        n[a] = int(integer(cells[a], child("/domain/cells", std::size_t(a)), 1, max_cells_per_axis,
                           fmt::format("an integer in [1, {}]", max_cells_per_axis)));
    }
    if (total_cells(n) > max_total_cells) {
        bad(cells, "/domain/cells", fmt::format("is {} cells", total_cells(n)),
            "at most 2^31 = 2147483648 cells in all");
    }
    return n;
}

std::array<FaceBoundary, 6> SceneReader::parse_boundaries(const json& value) const {
    require_object(value, "/boundaries", R"(an object with keys "x-", "x+", ... "z+")");
    check_keys(value, "/boundaries", {"x-", "x+", "y-", "y+", "z-", "z+"});
    std::array<FaceBoundary, 6> faces{};
    for (int face = 0; face < 6; ++face) {
        if (const json* face_value = find(value, face_names[face])) {
            faces[face] = parse_face(*face_value, child("/boundaries", face_names[face]), face);
        }
    }
    // A periodic axis wraps around: one face alone has nothing to wrap to.
    for (int axis = 0; axis < 3; ++axis) {
        const bool low = faces[2 * axis].type == BoundaryType::periodic;
        const bool high = faces[2 * axis + 1].type == BoundaryType::periodic;
        if (low == high) continue;
        const int given = low ? 2 * axis : 2 * axis + 1;
        const int other = low ? 2 * axis + 1 : 2 * axis;
        bad(value[face_names[given]], child("/boundaries", face_names[given]),
            fmt::format("is not paired: /boundaries/{} is {}", face_names[other],
                        boundary_name(faces[other].type)),
            fmt::format(R"("periodic" on both {} faces)", axis_names[axis]));
    }
    return faces;
}

FaceBoundary SceneReader::parse_face(const json& value, const std::string& pointer,
                                     int face) const {
    constexpr std::string_view expected =
        R"("wall", "periodic" or {"type": "moving_wall", "velocity": [ux, uy, uz]})";
    FaceBoundary boundary;
    if (value.is_string()) {
        const std::string name = value.get<std::string>();
        if (name == "wall") return boundary;
        if (name == "periodic") {
            boundary.type = BoundaryType::periodic;
            return boundary;
        }
        if (name == "moving_wall") bad(value, pointer, "needs a velocity", expected);
        bad(value, pointer, "is not a known boundary", expected);
    }
    if (!value.is_object()) wrong_type(value, pointer, expected);
    check_keys(value, pointer, {"type", "velocity"});
    boundary.type =
        choice<BoundaryType>(required(value, pointer, "type", expected), child(pointer, "type"),
                             {{"wall", BoundaryType::wall},
                              {"periodic", BoundaryType::periodic},
                              {"moving_wall", BoundaryType::moving_wall}});
    const json* velocity = find(value, "velocity");
    const std::string velocity_pointer = child(pointer, "velocity");
    if (boundary.type != BoundaryType::moving_wall) {
        if (velocity) {
            bad(*velocity, velocity_pointer,
                fmt::format("is given for a {} face", boundary_name(boundary.type)),
                "a velocity only on a moving_wall");
        }
        return boundary;
    }
    const int axis = face / 2;
    const std::string velocity_expected = fmt::format(
        "a wall velocity [ux, uy, uz] with |u| < 1/sqrt(3) = {:.4f} (the lattice sound speed) "
        "and u{} = 0 (along the face)",
        max_wall_speed, axis_names[axis]);
    if (!velocity) missing(velocity_pointer, velocity_expected);
    boundary.velocity = vec3(*velocity, velocity_pointer, velocity_expected);
    const double speed = glm::length(boundary.velocity);
    if (!(speed < max_wall_speed)) {
        bad(*velocity, velocity_pointer, fmt::format("is too fast (|u| = {:.4g})", speed),
            velocity_expected);
    }
    if (boundary.velocity[axis] != 0.0) {
        bad(*velocity, velocity_pointer,
            fmt::format("has a component normal to the {} face (u{} = {})", face_names[face],
                        axis_names[axis], boundary.velocity[axis]),
            velocity_expected);
    }
    return boundary;
}

std::vector<Shape> SceneReader::parse_shapes(const json& value, const std::string& pointer,
                                             const glm::ivec3& cells, bool with_ramp) const {
    if (!value.is_array()) wrong_type(value, pointer, "an array of shapes");
    std::vector<Shape> shapes;
    for (std::size_t i = 0; i < value.size(); ++i) {
        shapes.push_back(parse_shape(value[i], child(pointer, i), cells, with_ramp));
    }
    return shapes;
}

double SceneReader::parse_ramp(const json& body, const std::string& body_pointer,
                               const glm::ivec3& cells, bool with_ramp) const {
    const json* ramp = find(body, "ramp");
    if (!ramp) return 1.0;
    const std::string pointer = child(body_pointer, "ramp");
    if (!with_ramp) {
        bad(*ramp, pointer, "is given for an obstacle",
            "a fill ramp only on liquid and gas shapes (an obstacle has no fill level)");
    }
    // A ramp wider than the domain leaves no cell wholly liquid or gas: the whole domain
    // would start as a half-full interface.
    const int longest = std::max({cells.x, cells.y, cells.z});
    return number(*ramp, pointer,
                  fmt::format("a fill ramp width >= 1 and <= {} cells (the domain's longest axis; "
                              "1 by default)",
                              longest),
                  [longest](double r) { return r >= 1.0 && r <= longest; });
}

Shape SceneReader::parse_shape(const json& entry, const std::string& pointer,
                               const glm::ivec3& cells, bool with_ramp) const {
    constexpr std::string_view expected =
        R"(a shape: {"box": {...}}, {"sphere": {...}} or {"half_sphere": {...}})";
    require_object(entry, pointer, expected);
    check_keys(entry, pointer, {"box", "sphere", "half_sphere"});
    if (entry.size() != 1) {
        bad(entry, pointer, fmt::format("has {} keys", entry.size()),
            "exactly one of box, sphere, half_sphere");
    }
    const std::string kind = entry.begin().key();
    const json& body = entry.begin().value();
    const std::string body_pointer = child(pointer, kind);
    Shape shape;
    if (kind == "box") {
        constexpr std::string_view box_expected = R"(a box {"min": [x, y, z], "max": [x, y, z]})";
        require_object(body, body_pointer, box_expected);
        check_keys(body, body_pointer, {"min", "max", "ramp"});
        constexpr std::string_view corner = "a corner [x, y, z] in cells";
        shape.kind = Shape::Kind::box;
        shape.min = position(required(body, body_pointer, "min", corner),
                             child(body_pointer, "min"), corner);
        shape.max = position(required(body, body_pointer, "max", corner),
                             child(body_pointer, "max"), corner);
        if (!glm::all(glm::lessThan(shape.min, shape.max))) {
            bad(body["max"], child(body_pointer, "max"),
                fmt::format("is not above min {} in every component", vec3_text(shape.min)),
                "max > min componentwise");
        }
    } else {
        const bool half = kind == "half_sphere";
        const std::string_view body_expected =
            half ? R"(a half-sphere {"center": [x, y, z], "radius": r, "axis": "+y"})"
                 : R"(a sphere {"center": [x, y, z], "radius": r})";
        require_object(body, body_pointer, body_expected);
        if (half) {
            check_keys(body, body_pointer, {"center", "radius", "axis", "ramp"});
        } else {
            check_keys(body, body_pointer, {"center", "radius", "ramp"});
        }
        constexpr std::string_view center_expected = "a centre [x, y, z] in cells";
        constexpr std::string_view radius_expected = "a radius > 0 in cells, at most 2^24";
        shape.kind = half ? Shape::Kind::half_sphere : Shape::Kind::sphere;
        shape.center = position(required(body, body_pointer, "center", center_expected),
                                child(body_pointer, "center"), center_expected);
        shape.radius = number(required(body, body_pointer, "radius", radius_expected),
                              child(body_pointer, "radius"), radius_expected,
                              [](double r) { return r > 0.0 && r <= max_coordinate; });
        if (half) {
            if (const json* axis = find(body, "axis")) {
                constexpr std::string_view axis_expected =
                    R"(one of "+x", "-x", "+y", "-y", "+z", "-z")";
                const std::string name = string(*axis, child(body_pointer, "axis"), axis_expected);
                const char* letter = name.size() == 2 ? std::strchr(axis_names, name[1]) : nullptr;
                if (!letter || name[1] == '\0' || (name[0] != '+' && name[0] != '-')) {
                    bad(*axis, child(body_pointer, "axis"), "is not an axis direction",
                        axis_expected);
                }
                shape.axis = int(letter - axis_names);
                shape.axis_sign = name[0] == '+' ? 1 : -1;
            }
        }
    }
    shape.ramp = parse_ramp(body, body_pointer, cells, with_ramp);
    // Partial overlap is clipped; a shape that misses the domain is a typo somewhere.
    const glm::dvec3 low = shape.bounds_min();
    const glm::dvec3 high = shape.bounds_max();
    const glm::dvec3 domain(cells);
    if (!glm::all(glm::lessThan(low, domain)) ||
        !glm::all(glm::greaterThan(high, glm::dvec3(0.0)))) {
        bad(entry, pointer,
            fmt::format("lies outside the domain {} (its bounds are {} to {})", domain_text(cells),
                        vec3_text(low), vec3_text(high)),
            "a shape that overlaps the domain");
    }
    return shape;
}

glm::dvec3 SceneReader::position(const json& value, const std::string& pointer,
                                 std::string_view expected) const {
    return vec3(value, pointer, expected, "a number of cells within +-2^24 = 16777216",
                [](double x) { return std::abs(x) <= max_coordinate; });
}

void SceneReader::check_derived_physics(const Physics& physics, const json& document) const {
    const json* units = find(document, "units");
    const json* given = find(document, "physics");
    // The field that gave a value: the units when given, else the physics key, else the
    // default (which is always valid).
    auto source = [&](std::initializer_list<const char*> physics_keys,
                      const char* units_key) -> std::pair<const json*, std::string> {
        if (units) {
            if (const json* value = find(*units, units_key)) {
                return {value, child("/units", units_key)};
            }
        }
        if (given) {
            for (const char* key : physics_keys) {
                if (const json* value = find(*given, key)) return {value, child("/physics", key)};
            }
        }
        return {nullptr, ""};
    };

    const double tau = physics.tau;
    if (!(tau - 0.5 >= min_tau_margin && tau <= max_float)) {
        const auto [value, pointer] = source({"viscosity", "tau"}, "viscosity_m2_s");
        if (value) {
            bad(*value, pointer, fmt::format("gives tau = {}", tau),
                "a viscosity that gives tau - 0.5 >= 1e-6 and tau <= 3.4e38 (finite as a "
                "float); tau = 3 viscosity + 0.5 in lattice units");
        }
    }
    const json* magic = given ? find(*given, "trt_magic") : nullptr;
    if (physics.collision == CollisionModel::trt && magic) {
        // The odd moments relax with tau- = 1/2 + Lambda / (tau - 1/2).
        const double tau_minus = 0.5 + physics.trt_magic / (tau - 0.5);
        if (!(tau_minus <= max_float)) {
            bad(*magic, "/physics/trt_magic",
                fmt::format("gives tau- = 1/2 + Lambda / (tau - 1/2) = {} (tau = {})", tau_minus,
                            tau),
                "a magic parameter that keeps tau- finite as a float (3/16 is usual)");
        }
    }
    // hypot: |g| of components near 1e308 must not overflow on the way.
    const glm::dvec3& g = physics.gravity;
    const double gravity = std::hypot(g.x, g.y, g.z);
    if (!(gravity < max_gravity)) {
        const auto [value, pointer] = source({"gravity"}, "gravity_m_s2");
        if (value) {
            bad(*value, pointer,
                units ? fmt::format("gives a lattice gravity of {}, |g| = {:.6g} per step",
                                    vec3_text(g), gravity)
                      : fmt::format("has |g| = {:.6g} per step", gravity),
                fmt::format("|g| < 1/sqrt(3) = {:.4f} per step in lattice units (one step from "
                            "rest would pass the lattice sound speed)",
                            max_gravity));
        }
    }
}

Physics SceneReader::parse_physics(const json* value, bool with_units) const {
    Physics physics;
    if (!value) return physics;
    require_object(*value, "/physics", "an object (physics settings)");
    check_keys(*value, "/physics",
               {"collision", "tau", "viscosity", "trt_magic", "smagorinsky_constant", "gravity",
                "kappa", "excess_mass", "gas_pressure", "atmosphere"});
    if (with_units) {
        for (const char* key : {"tau", "viscosity", "gravity"}) {
            if (const json* given = find(*value, key)) {
                bad(*given, child("/physics", key), "cannot be given together with /units",
                    "no tau, viscosity or gravity in /physics when /units sets them (or no "
                    "/units)");
            }
        }
    }
    if (const json* collision = find(*value, "collision")) {
        physics.collision = choice<CollisionModel>(*collision, "/physics/collision",
                                                   {{"bgk", CollisionModel::bgk},
                                                    {"trt", CollisionModel::trt},
                                                    {"smagorinsky", CollisionModel::smagorinsky}});
    }
    const json* tau = find(*value, "tau");
    const json* viscosity = find(*value, "viscosity");
    if (tau && viscosity) {
        bad(*viscosity, "/physics/viscosity", "is given together with /physics/tau",
            "one of tau or viscosity (tau = 3 viscosity + 0.5)");
    }
    if (tau) {
        physics.tau = number(*tau, "/physics/tau",
                             "a number > 0.5 (by at least 1e-6) and <= 3.4e38 (finite as a float)",
                             [](double t) { return t - 0.5 >= min_tau_margin && t <= max_float; });
    }
    if (viscosity) {
        const double nu = number(*viscosity, "/physics/viscosity",
                                 "a lattice viscosity > 0 (tau = 3 viscosity + 0.5)",
                                 [](double v) { return v > 0.0; });
        physics.tau = 3.0 * nu + 0.5;
    }
    if (const json* magic = find(*value, "trt_magic")) {
        physics.trt_magic = number(*magic, "/physics/trt_magic", "a number > 0 (3/16 is usual)",
                                   [](double m) { return m > 0.0; });
    }
    if (const json* constant = find(*value, "smagorinsky_constant")) {
        physics.smagorinsky_constant = number(
            *constant, "/physics/smagorinsky_constant", "a number in [0, 1] (0.1 to 0.2 is usual)",
            [](double c) { return c >= 0.0 && c <= max_smagorinsky_constant; });
    }
    if (const json* gravity = find(*value, "gravity")) {
        physics.gravity =
            vec3(*gravity, "/physics/gravity", "a lattice acceleration [gx, gy, gz] of numbers");
    }
    if (const json* kappa = find(*value, "kappa")) {
        physics.kappa = number(*kappa, "/physics/kappa", "a number in [0, 0.1] (1e-3 is usual)",
                               [](double k) { return k >= 0.0 && k <= 0.1; });
    }
    if (const json* excess = find(*value, "excess_mass")) {
        physics.excess_mass = choice<ExcessMassModel>(
            *excess, "/physics/excess_mass",
            {{"even", ExcessMassModel::even}, {"normal", ExcessMassModel::normal}});
    }
    if (const json* gas = find(*value, "gas_pressure")) {
        physics.gas_pressure = choice<GasPressureModel>(*gas, "/physics/gas_pressure",
                                                        {{"auto", GasPressureModel::automatic},
                                                         {"constant", GasPressureModel::constant},
                                                         {"bubbles", GasPressureModel::bubbles}});
    }
    if (const json* atmosphere = find(*value, "atmosphere")) {
        physics.atmosphere = choice<int>(*atmosphere, "/physics/atmosphere",
                                         {{"auto", atmosphere_auto},
                                          {"none", atmosphere_none},
                                          {"x-", 0},
                                          {"x+", 1},
                                          {"y-", 2},
                                          {"y+", 3},
                                          {"z-", 4},
                                          {"z+", 5}});
    }
    return physics;
}

UnitConversion SceneReader::parse_units(const json& value) const {
    require_object(value, "/units", "an object (physical units)");
    check_keys(
        value, "/units",
        {"domain_length_m", "viscosity_m2_s", "gravity_m_s2", "velocity_m_s", "lattice_velocity"});
    UnitConversion units;
    units.given = true;
    constexpr std::string_view length_expected = "a length > 0 in metres (the domain along x)";
    units.domain_length_m =
        number(required(value, "/units", "domain_length_m", length_expected),
               "/units/domain_length_m", length_expected, [](double l) { return l > 0.0; });
    constexpr std::string_view viscosity_expected = "a kinematic viscosity > 0 in m^2/s";
    units.viscosity_m2_s =
        number(required(value, "/units", "viscosity_m2_s", viscosity_expected),
               "/units/viscosity_m2_s", viscosity_expected, [](double v) { return v > 0.0; });
    if (const json* gravity = find(value, "gravity_m_s2")) {
        units.gravity_m_s2 =
            vec3(*gravity, "/units/gravity_m_s2", "an acceleration [gx, gy, gz] in m/s^2");
    }
    constexpr std::string_view velocity_expected = "a velocity > 0 in m/s";
    if (const json* velocity = find(value, "velocity_m_s")) {
        units.velocity_m_s = number(*velocity, "/units/velocity_m_s", velocity_expected,
                                    [](double u) { return u > 0.0; });
    } else {
        const double g = glm::length(units.gravity_m_s2);
        if (g == 0.0) {
            missing("/units/velocity_m_s",
                    "a velocity > 0 in m/s (it defaults to sqrt(|g| L), but there is no gravity)");
        }
        units.velocity_m_s = std::sqrt(g * units.domain_length_m);
    }
    units.lattice_velocity = default_lattice_velocity;
    if (const json* lattice = find(value, "lattice_velocity")) {
        units.lattice_velocity =
            number(*lattice, "/units/lattice_velocity", "a number in (0, 0.3] (0.05 is usual)",
                   [](double u) { return u > 0.0 && u <= 0.3; });
    }
    return units;
}

// ---------------------------------------------------------------------------------------------
// Checks made while parsing. Duplicate keys are valid JSON, but nlohmann keeps the last one
// silently; in a scene file a second "tau" is a mistake worth naming. Nesting is bounded: the
// parser itself is iterative, but copying and printing a json value recurse, and a document
// nested a few hundred thousand levels deep overflows the stack there.

class StructureCheck {
  public:
    explicit StructureCheck(std::string source) : source_(std::move(source)) {}

    bool operator()(int /*depth*/, json::parse_event_t event, json& parsed) {
        switch (event) {
            case json::parse_event_t::object_start:
                check_depth();
                frames_.emplace_back().is_array = false;
                break;
            case json::parse_event_t::array_start:
                check_depth();
                frames_.emplace_back().is_array = true;
                break;
            case json::parse_event_t::key: {
                Frame& top = frames_.back();
                top.key = parsed.get<std::string>();
                if (!top.keys.insert(top.key).second) {
                    throw InputError(fmt::format("{}: {}: duplicate key; expected each key once",
                                                 source_, current_pointer()));
                }
                break;
            }
            case json::parse_event_t::object_end:
            case json::parse_event_t::array_end:
                frames_.pop_back();
                element_done();
                break;
            case json::parse_event_t::value:
                element_done();
                break;
        }
        return true;
    }

  private:
    struct Frame {
        bool is_array = false;
        std::size_t index = 0;
        std::string key;
        std::set<std::string> keys;
    };

    /// Called as a container opens, before its frame is pushed.
    void check_depth() const {
        if (int(frames_.size()) < max_json_depth) return;
        throw InputError(fmt::format(
            "{}: {}: nested more than {} levels deep; expected at "
            "most {} (a scene nests 5)",
            source_, JsonFields::shown(current_pointer()), max_json_depth, max_json_depth));
    }

    void element_done() {
        if (!frames_.empty() && frames_.back().is_array) ++frames_.back().index;
    }

    std::string current_pointer() const {
        std::string pointer;
        for (const Frame& frame : frames_) {
            pointer = frame.is_array ? JsonFields::child(pointer, frame.index)
                                     : JsonFields::child(pointer, frame.key);
        }
        return pointer;
    }

    std::string source_;
    std::vector<Frame> frames_;
};

// ---------------------------------------------------------------------------------------------
// Writing

json shape_to_json(const Shape& shape, bool with_ramp) {
    json body;
    const char* kind = "box";
    switch (shape.kind) {
        case Shape::Kind::box:
            body = {{"min", vec3_json(shape.min)}, {"max", vec3_json(shape.max)}};
            break;
        case Shape::Kind::sphere:
            kind = "sphere";
            body = {{"center", vec3_json(shape.center)}, {"radius", shape.radius}};
            break;
        case Shape::Kind::half_sphere:
            kind = "half_sphere";
            body = {{"center", vec3_json(shape.center)},
                    {"radius", shape.radius},
                    {"axis", axis_direction_name(shape.axis, shape.axis_sign)}};
            break;
    }
    if (with_ramp) body["ramp"] = shape.ramp;
    return {{kind, body}};
}

/// `with_ramp`: liquid and gas shapes, whose ramp is written (obstacles have none).
json shapes_to_json(const std::vector<Shape>& shapes, bool with_ramp) {
    json list = json::array();
    for (const Shape& shape : shapes) list.push_back(shape_to_json(shape, with_ramp));
    return list;
}

Shape scaled(Shape shape, const glm::dvec3& position_scale, double size_scale) {
    shape.min *= position_scale;
    shape.max *= position_scale;
    shape.center *= position_scale;
    shape.radius *= size_scale;
    return shape;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Public entry points

std::string UnitConversion::describe() const {
    if (!given) return "lattice units (no physical units given)";
    const double dx = cell_size_m;
    const double dt = time_step_s;
    const double lattice_viscosity = viscosity_m2_s * dt / (dx * dx);
    const glm::dvec3 lattice_gravity = gravity_m_s2 * (dt * dt / dx);
    const double g = glm::length(gravity_m_s2);
    const double reynolds = velocity_m_s * domain_length_m / viscosity_m2_s;
    const std::string froude =
        g > 0.0 ? fmt::format("{:.4g}", velocity_m_s / std::sqrt(g * domain_length_m)) : "n/a";
    return fmt::format(
        "cell size dx = {:.6g} m ({:.6g} m over the domain), time step dt = {:.6g} s\n"
        "velocity {:.6g} m/s -> lattice velocity {:.6g}\n"
        "tau = {:.6g} (lattice viscosity {:.6g} from {:.6g} m^2/s)\n"
        "lattice gravity = [{:.6g}, {:.6g}, {:.6g}] (from {} m/s^2)\n"
        "Reynolds number U L / nu = {:.4g}, Froude number U / sqrt(|g| L) = {}",
        dx, domain_length_m, dt, velocity_m_s, lattice_velocity, 3.0 * lattice_viscosity + 0.5,
        lattice_viscosity, viscosity_m2_s, lattice_gravity.x, lattice_gravity.y, lattice_gravity.z,
        vec3_text(gravity_m_s2), reynolds, froude);
}

Scene parse_scene(const nlohmann::json& document, const std::string& source) {
    return SceneReader(source).read(document);
}

Scene load_scene(const std::filesystem::path& file) {
    const std::string source = file.string();
    std::error_code error;
    if (std::filesystem::is_directory(file, error)) {
        throw InputError(
            fmt::format("{}: cannot read: it is a directory; expected a JSON scene file", source));
    }
    std::ifstream stream(file, std::ios::binary);
    if (!stream) {
        throw InputError(fmt::format("{}: cannot read: {}; expected a JSON scene file", source,
                                     std::strerror(errno)));
    }
    const auto too_large = [&](const std::string& size) {
        return InputError(
            fmt::format("{}: cannot read: it is {}; expected a JSON scene file of "
                        "at most {} bytes (16 MiB)",
                        source, size, max_scene_file_bytes));
    };
    // A regular file's size is known before reading; a pipe or device is read up to the limit.
    const auto size = std::filesystem::file_size(file, error);
    if (!error && std::int64_t(size) > max_scene_file_bytes) {
        throw too_large(fmt::format("{} bytes", size));
    }
    const std::size_t capacity =
        error ? std::size_t(max_scene_file_bytes) : std::size_t(size);  // one more shows excess
    std::string text(capacity + 1, '\0');
    stream.read(text.data(), std::streamsize(text.size()));
    text.resize(std::size_t(stream.gcount()));
    if (std::int64_t(text.size()) > max_scene_file_bytes) {
        throw too_large(fmt::format("more than {} bytes", max_scene_file_bytes));
    }
    if (stream.bad()) {
        throw InputError(fmt::format("{}: cannot read: {}; expected a JSON scene file", source,
                                     std::strerror(errno)));
    }
    nlohmann::json document;
    try {
        document = nlohmann::json::parse(text, StructureCheck(source));
    } catch (const nlohmann::json::exception& e) {
        // A syntax error (parse_error) or a number too large for a double (out_of_range).
        // e.what() starts with "[json.exception.parse_error.101] "; the rest says where.
        std::string what = e.what();
        if (const auto end = what.find("] "); what.rfind("[json.", 0) == 0 && end != what.npos) {
            what = what.substr(end + 2);
        }
        throw InputError(fmt::format("{}: invalid JSON: {}", source, what));
    }
    Scene scene = parse_scene(document, source);
    scene.file = file;
    return scene;
}

Scene rescale(const Scene& scene, int cells) {
    const std::string source = scene.file.empty() ? scene.name : scene.file.string();
    if (cells < 1 || cells > max_cells_per_axis) {
        throw InputError(
            fmt::format("{}: rescale: {} cells is out of range; expected an integer "
                        "in [1, {}]",
                        source, cells, max_cells_per_axis));
    }
    const int longest = std::max({scene.cells.x, scene.cells.y, scene.cells.z});
    const double s = double(cells) / longest;
    Scene out = scene;
    glm::dvec3 position_scale;
    for (int a = 0; a < 3; ++a) {
        // One cell stays one: a quasi-2D scene stays quasi-2D.
        const int n = scene.cells[a];
        out.cells[a] = n == 1 ? 1 : std::max(1, int(std::lround(n * s)));
        // Positions follow the axis's own ratio, so a shape that covers an axis still does.
        position_scale[a] = double(out.cells[a]) / n;
    }
    if (total_cells(out.cells) > max_total_cells) {
        throw InputError(
            fmt::format("{}: rescale to {} cells: {} is {} cells; expected at most "
                        "2^31 = 2147483648 cells in all",
                        source, cells, vec3_text(glm::dvec3(out.cells)), total_cells(out.cells)));
    }
    for (auto* shapes : {&out.liquid, &out.gas, &out.obstacles}) {
        for (Shape& shape : *shapes) shape = scaled(shape, position_scale, s);
    }
    if (out.units.given) {
        const LatticeFromUnits lattice = convert_units(out.units, out.cells.x);
        out.physics.tau = lattice.tau;
        out.physics.gravity = lattice.gravity;
    } else {
        // Acoustic scaling: dt follows dx, so g dt^2/dx goes as dx and nu dt/dx^2 as 1/dx.
        out.physics.gravity = scene.physics.gravity / s;
        out.physics.tau = 3.0 * scene.physics.viscosity() * s + 0.5;
    }
    if (!(out.physics.tau - 0.5 >= min_tau_margin)) {
        throw InputError(
            fmt::format("{}: rescale to {} cells: tau becomes {}; expected tau - 0.5 "
                        ">= 1e-6 (use more cells)",
                        source, cells, out.physics.tau));
    }
    if (!(out.physics.tau <= max_float)) {
        throw InputError(
            fmt::format("{}: rescale to {} cells: tau becomes {}; expected tau <= 3.4e38, "
                        "finite as a float (use fewer cells)",
                        source, cells, out.physics.tau));
    }
    const glm::dvec3& gravity = out.physics.gravity;
    if (const double g = std::hypot(gravity.x, gravity.y, gravity.z); !(g < max_gravity)) {
        throw InputError(fmt::format(
            "{}: rescale to {} cells: gravity becomes {} (|g| = {:.4g} per step); expected "
            "|g| < 1/sqrt(3) = {:.4f}, the lattice sound speed per step (use more cells)",
            source, cells, vec3_text(out.physics.gravity), g, max_gravity));
    }
    const double max_int = std::numeric_limits<int>::max();
    out.steps = int(std::min(max_int, std::round(scene.steps * s)));
    out.output_every = int(std::clamp(std::round(scene.output_every * s), 1.0, max_int));
    return out;
}

int atmosphere_face(const Scene& scene) {
    int face = scene.physics.atmosphere;
    if (face == atmosphere_auto) {
        if (!scene.has_gravity()) return atmosphere_none;
        const glm::dvec3 g = scene.physics.gravity;
        int axis = 0;
        for (int a = 1; a < 3; ++a)
            if (std::abs(g[a]) > std::abs(g[axis])) axis = a;
        face = 2 * axis + (g[axis] < 0 ? 1 : 0);  // the face gravity points away from
    }
    if (face >= 0 && scene.faces[face].type == BoundaryType::periodic) return atmosphere_none;
    return face;
}

nlohmann::json scene_to_json(const Scene& scene) {
    json boundaries = json::object();
    for (int face = 0; face < 6; ++face) {
        const FaceBoundary& boundary = scene.faces[face];
        if (boundary.type == BoundaryType::moving_wall) {
            boundaries[face_names[face]] = {{"type", "moving_wall"},
                                            {"velocity", vec3_json(boundary.velocity)}};
        } else {
            boundaries[face_names[face]] = boundary_name(boundary.type);
        }
    }
    const Physics& p = scene.physics;
    json physics = {{"collision", collision_name(p.collision)},
                    {"trt_magic", p.trt_magic},
                    {"smagorinsky_constant", p.smagorinsky_constant},
                    {"kappa", p.kappa},
                    {"excess_mass", excess_mass_name(p.excess_mass)},
                    {"gas_pressure", gas_pressure_name(p.gas_pressure)},
                    {"atmosphere", p.atmosphere == atmosphere_auto   ? "auto"
                                   : p.atmosphere == atmosphere_none ? "none"
                                                                     : face_names[p.atmosphere]}};
    json document = {{"name", scene.name},
                     {"domain", {{"cells", {scene.cells.x, scene.cells.y, scene.cells.z}}}},
                     {"boundaries", boundaries},
                     {"liquid", shapes_to_json(scene.liquid, true)},
                     {"gas", shapes_to_json(scene.gas, true)},
                     {"obstacles", shapes_to_json(scene.obstacles, false)},
                     {"steps", scene.steps},
                     {"output_every", scene.output_every},
                     {"render", scene.render}};
    if (scene.units.given) {
        const UnitConversion& u = scene.units;
        document["units"] = {{"domain_length_m", u.domain_length_m},
                             {"viscosity_m2_s", u.viscosity_m2_s},
                             {"gravity_m_s2", vec3_json(u.gravity_m_s2)},
                             {"velocity_m_s", u.velocity_m_s},
                             {"lattice_velocity", u.lattice_velocity}};
    } else {
        physics["tau"] = p.tau;
        physics["gravity"] = vec3_json(p.gravity);
    }
    document["physics"] = physics;
    return document;
}

double fastest_wall_speed(const Scene& scene) {
    double fastest = 0.0;
    for (const FaceBoundary& face : scene.faces)
        if (face.type == BoundaryType::moving_wall)
            fastest = std::max(fastest, std::sqrt(face.velocity.x * face.velocity.x +
                                                  face.velocity.y * face.velocity.y +
                                                  face.velocity.z * face.velocity.z));
    return fastest;
}

double extent_along_gravity(const Scene& scene) {
    const glm::dvec3 g = scene.physics.gravity;
    const double g_norm = std::sqrt(g.x * g.x + g.y * g.y + g.z * g.z);
    return g_norm > 0 ? (std::abs(g.x) * scene.cells.x + std::abs(g.y) * scene.cells.y +
                         std::abs(g.z) * scene.cells.z) /
                            g_norm
                      : 0.0;
}

}  // namespace lbmtrace
