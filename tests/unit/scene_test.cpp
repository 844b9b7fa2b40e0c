// Scene parsing, validation, shapes, unit conversion and rescaling.
#include "common/scene.h"
#include "common/render_settings.h"

#include <unistd.h>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "common/errors.h"

namespace lbmtrace {
namespace {

using nlohmann::json;

json minimal() {
    return {{"name", "tiny"}, {"domain", {{"cells", {8, 4, 2}}}}};
}

/// The InputError message that parsing `document` gives, or "" when it parses.
std::string parse_error(const json& document) {
    try {
        parse_scene(document, "test.json");
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

/// Expects `document` to fail with a message that contains every one of `parts`.
void expect_error(const json& document, std::initializer_list<std::string> parts) {
    const std::string message = parse_error(document);
    std::printf("  error: %s\n", message.c_str());
    ASSERT_FALSE(message.empty()) << "parsed without error: " << document.dump();
    EXPECT_EQ(message.rfind("test.json: ", 0), 0u) << message;
    for (const std::string& part : parts) {
        EXPECT_NE(message.find(part), std::string::npos) << "'" << part << "' not in: " << message;
    }
}

/// A file in a fresh temporary folder, removed with it.
class TempFile {
  public:
    explicit TempFile(const std::string& text) {
        char pattern[] = "/tmp/scene_test_XXXXXX";
        dir_ = mkdtemp(pattern);
        path_ = dir_ / "scene.json";
        std::ofstream(path_) << text;
    }
    ~TempFile() { std::filesystem::remove_all(dir_); }
    const std::filesystem::path& path() const { return path_; }

  private:
    std::filesystem::path dir_, path_;
};

// ---------------------------------------------------------------------------------------------
// Parsing

TEST(Scene, MinimalSceneTakesEveryDefault) {
    const Scene scene = parse_scene(minimal(), "test.json");
    EXPECT_EQ(scene.name, "tiny");
    EXPECT_EQ(scene.cells, glm::ivec3(8, 4, 2));
    for (const FaceBoundary& face : scene.faces) {
        EXPECT_EQ(face.type, BoundaryType::wall);
        EXPECT_EQ(face.velocity, glm::dvec3(0.0));
    }
    EXPECT_TRUE(scene.liquid.empty());
    EXPECT_TRUE(scene.gas.empty());
    EXPECT_TRUE(scene.obstacles.empty());
    const Physics defaults;
    EXPECT_EQ(scene.physics.collision, CollisionModel::trt);
    EXPECT_EQ(scene.physics.tau, defaults.tau);
    EXPECT_EQ(scene.physics.trt_magic, 3.0 / 16.0);
    EXPECT_EQ(scene.physics.smagorinsky_constant, 0.1);
    EXPECT_EQ(scene.physics.gravity, glm::dvec3(0.0));
    EXPECT_EQ(scene.physics.kappa, 1e-3);
    EXPECT_EQ(scene.physics.excess_mass, ExcessMassModel::even);
    EXPECT_FALSE(scene.units.given);
    EXPECT_EQ(scene.steps, 1000);
    EXPECT_EQ(scene.output_every, 100);
    EXPECT_EQ(scene.render, json::object());
    EXPECT_FALSE(scene.has_gravity());
    EXPECT_FALSE(scene.periodic(0));
    EXPECT_TRUE(scene.file.empty());
}

TEST(Scene, EveryKeyIsParsed) {
    const json document = json::parse(R"({
        "name": "All-keys_1",
        "domain": {"cells": [32, 16, 8.0]},
        "boundaries": {
            "x-": "periodic", "x+": {"type": "periodic"},
            "y-": {"type": "wall"},
            "y+": {"type": "moving_wall", "velocity": [0.1, 0, -0.05]}
        },
        "liquid": [{"box": {"min": [0, 0, 0], "max": [32, 4, 8]}},
                   {"sphere": {"center": [16, 10, 4], "radius": 3, "ramp": 3}}],
        "gas": [{"sphere": {"center": [16, 2, 4], "radius": 1.5, "ramp": 1.5}}],
        "obstacles": [{"half_sphere": {"center": [8, 0, 4], "radius": 2}},
                      {"half_sphere": {"center": [30, 8, 4], "radius": 2, "axis": "-x"}},
                      {"box": {"min": [-4, -4, -4], "max": [2, 2, 2]}}],
        "physics": {"collision": "smagorinsky", "viscosity": 0.02, "trt_magic": 0.25,
                    "smagorinsky_constant": 0.17, "gravity": [0, -1e-4, 2e-5],
                    "kappa": 0.01, "excess_mass": "normal"},
        "steps": 1e3, "output_every": 7,
        "render": {"camera": {"fov": 40}, "anything": [1, 2]}
    })");
    const Scene scene = parse_scene(document, "test.json");
    EXPECT_EQ(scene.name, "All-keys_1");
    EXPECT_EQ(scene.cells, glm::ivec3(32, 16, 8));
    EXPECT_EQ(scene.faces[0].type, BoundaryType::periodic);
    EXPECT_EQ(scene.faces[1].type, BoundaryType::periodic);
    EXPECT_EQ(scene.faces[2].type, BoundaryType::wall);
    EXPECT_EQ(scene.faces[3].type, BoundaryType::moving_wall);
    EXPECT_EQ(scene.faces[3].velocity, glm::dvec3(0.1, 0.0, -0.05));
    EXPECT_EQ(scene.faces[4].type, BoundaryType::wall);
    EXPECT_TRUE(scene.periodic(0));
    EXPECT_FALSE(scene.periodic(1));

    ASSERT_EQ(scene.liquid.size(), 2u);
    EXPECT_EQ(scene.liquid[0].kind, Shape::Kind::box);
    EXPECT_EQ(scene.liquid[0].max, glm::dvec3(32, 4, 8));
    EXPECT_EQ(scene.liquid[1].kind, Shape::Kind::sphere);
    EXPECT_EQ(scene.liquid[1].center, glm::dvec3(16, 10, 4));
    EXPECT_EQ(scene.liquid[1].radius, 3.0);
    EXPECT_EQ(scene.liquid[0].ramp, 1.0);  // the default
    EXPECT_EQ(scene.liquid[1].ramp, 3.0);
    ASSERT_EQ(scene.gas.size(), 1u);
    EXPECT_EQ(scene.gas[0].radius, 1.5);
    EXPECT_EQ(scene.gas[0].ramp, 1.5);
    ASSERT_EQ(scene.obstacles.size(), 3u);
    EXPECT_EQ(scene.obstacles[0].kind, Shape::Kind::half_sphere);
    EXPECT_EQ(scene.obstacles[0].axis, 1);
    EXPECT_EQ(scene.obstacles[0].axis_sign, 1);
    EXPECT_EQ(scene.obstacles[1].axis, 0);
    EXPECT_EQ(scene.obstacles[1].axis_sign, -1);
    EXPECT_EQ(scene.obstacles[2].min, glm::dvec3(-4.0));

    EXPECT_EQ(scene.physics.collision, CollisionModel::smagorinsky);
    EXPECT_DOUBLE_EQ(scene.physics.tau, 0.56);
    EXPECT_NEAR(scene.physics.viscosity(), 0.02, 1e-15);
    EXPECT_EQ(scene.physics.trt_magic, 0.25);
    EXPECT_EQ(scene.physics.smagorinsky_constant, 0.17);
    EXPECT_EQ(scene.physics.gravity, glm::dvec3(0, -1e-4, 2e-5));
    EXPECT_TRUE(scene.has_gravity());
    EXPECT_EQ(scene.physics.kappa, 0.01);
    EXPECT_EQ(scene.physics.excess_mass, ExcessMassModel::normal);
    EXPECT_EQ(scene.steps, 1000);
    EXPECT_EQ(scene.output_every, 7);
    EXPECT_EQ(scene.render["camera"]["fov"], 40);
    EXPECT_EQ(scene.render["anything"], json::array({1, 2}));
}

TEST(Scene, CollisionAndTauForms) {
    for (const auto& [name, model] :
         {std::pair{"bgk", CollisionModel::bgk}, std::pair{"trt", CollisionModel::trt},
          std::pair{"smagorinsky", CollisionModel::smagorinsky}}) {
        json document = minimal();
        document["physics"] = {{"collision", name}, {"tau", 0.75}};
        const Scene scene = parse_scene(document, "test.json");
        EXPECT_EQ(scene.physics.collision, model);
        EXPECT_EQ(scene.physics.tau, 0.75);
        EXPECT_STREQ(collision_name(model), name);
    }
}

TEST(Scene, WrittenSceneReadsBackTheSame) {
    json document = json::parse(R"({
        "name": "round_trip", "domain": {"cells": [40, 20, 10]},
        "boundaries": {"z-": "periodic", "z+": "periodic",
                       "y+": {"type": "moving_wall", "velocity": [0.05, 0, 0.01]}},
        "liquid": [{"box": {"min": [0, 0, 0], "max": [10.5, 20, 10], "ramp": 2.5}}],
        "gas": [{"sphere": {"center": [5, 5, 5], "radius": 2.25}}],
        "obstacles": [{"half_sphere": {"center": [30, 20, 5], "radius": 4, "axis": "-y"}}],
        "physics": {"collision": "bgk", "tau": 0.5123, "gravity": [0, -3e-4, 0],
                    "excess_mass": "normal"},
        "steps": 77, "output_every": 11, "render": {"spp": 4}
    })");
    const Scene first = parse_scene(document, "first.json");
    const json written = scene_to_json(first);
    const Scene second = parse_scene(written, "second.json");
    EXPECT_EQ(scene_to_json(second), written);
    EXPECT_EQ(second.physics.tau, 0.5123);
    EXPECT_EQ(second.faces[3].velocity, glm::dvec3(0.05, 0, 0.01));
    EXPECT_EQ(second.obstacles[0].axis_sign, -1);
    EXPECT_EQ(second.liquid[0].ramp, 2.5);
    EXPECT_EQ(second.gas[0].ramp, 1.0);
    EXPECT_FALSE(written["obstacles"][0]["half_sphere"].contains("ramp"));

    // With units the physics goes through the units again.
    document.erase("physics");
    document["units"] = {
        {"domain_length_m", 0.4}, {"viscosity_m2_s", 1e-6}, {"gravity_m_s2", {0, -9.81, 0}}};
    const Scene with_units = parse_scene(document, "units.json");
    const json written_units = scene_to_json(with_units);
    EXPECT_FALSE(written_units["physics"].contains("tau"));
    const Scene back = parse_scene(written_units, "units_back.json");
    EXPECT_EQ(back.physics.tau, with_units.physics.tau);
    EXPECT_EQ(back.physics.gravity, with_units.physics.gravity);
}

// ---------------------------------------------------------------------------------------------
// Shapes

TEST(Shape, BoxSignedDistanceIsExact) {
    Shape box;
    box.kind = Shape::Kind::box;
    box.min = {0, 0, 0};
    box.max = {4, 2, 6};
    EXPECT_DOUBLE_EQ(box.signed_distance({2, 1, 3}), -1.0);            // centre: nearest face is y
    EXPECT_DOUBLE_EQ(box.signed_distance({0.5, 1, 3}), -0.5);          // near x-
    EXPECT_DOUBLE_EQ(box.signed_distance({4, 1, 3}), 0.0);             // on a face
    EXPECT_DOUBLE_EQ(box.signed_distance({7, 1, 3}), 3.0);             // out along x
    EXPECT_DOUBLE_EQ(box.signed_distance({5, 3, 7}), std::sqrt(3.0));  // out past a corner
    EXPECT_DOUBLE_EQ(box.signed_distance({-3, -4, 3}), 5.0);           // past an edge
    EXPECT_EQ(box.bounds_min(), glm::dvec3(0, 0, 0));
    EXPECT_EQ(box.bounds_max(), glm::dvec3(4, 2, 6));
}

TEST(Shape, SphereSignedDistanceIsExact) {
    Shape sphere;
    sphere.kind = Shape::Kind::sphere;
    sphere.center = {1, 2, 3};
    sphere.radius = 2;
    EXPECT_DOUBLE_EQ(sphere.signed_distance({1, 2, 3}), -2.0);
    EXPECT_DOUBLE_EQ(sphere.signed_distance({1, 2, 4}), -1.0);
    EXPECT_DOUBLE_EQ(sphere.signed_distance({4, 6, 3}), 3.0);
    EXPECT_EQ(sphere.bounds_min(), glm::dvec3(-1, 0, 1));
    EXPECT_EQ(sphere.bounds_max(), glm::dvec3(3, 4, 5));
}

TEST(Shape, HalfSphereSignedDistanceIsExact) {
    Shape dome;  // the default axis +y: a dome on the plane y = 0
    dome.kind = Shape::Kind::half_sphere;
    dome.center = {0, 0, 0};
    dome.radius = 4;
    EXPECT_DOUBLE_EQ(dome.signed_distance({0, 3, 0}), -1.0);  // under the top: arc nearest
    EXPECT_DOUBLE_EQ(dome.signed_distance({0, 1, 0}), -1.0);  // just above the base
    EXPECT_DOUBLE_EQ(dome.signed_distance({2, 0.5, 0}), -0.5);
    EXPECT_DOUBLE_EQ(dome.signed_distance({0, 0, 0}), 0.0);   // centre lies on the base
    EXPECT_DOUBLE_EQ(dome.signed_distance({0, 7, 0}), 3.0);   // above: arc
    EXPECT_DOUBLE_EQ(dome.signed_distance({6, 8, 0}), 6.0);   // |p| = 10
    EXPECT_DOUBLE_EQ(dome.signed_distance({1, -2, 1}), 2.0);  // below the base disc
    EXPECT_DOUBLE_EQ(dome.signed_distance({7, -4, 0}), 5.0);  // below, past the rim: 3-4-5
    EXPECT_DOUBLE_EQ(dome.signed_distance({4, 0, 0}), 0.0);   // the rim
    EXPECT_EQ(dome.bounds_min(), glm::dvec3(-4, 0, -4));
    EXPECT_EQ(dome.bounds_max(), glm::dvec3(4, 4, 4));

    Shape left = dome;  // -x: the half with x < centre
    left.center = {10, 10, 10};
    left.axis = 0;
    left.axis_sign = -1;
    EXPECT_DOUBLE_EQ(left.signed_distance({8, 10, 10}), -2.0);
    EXPECT_DOUBLE_EQ(left.signed_distance({9.5, 10, 10}), -0.5);
    EXPECT_DOUBLE_EQ(left.signed_distance({12, 10, 10}), 2.0);
    EXPECT_DOUBLE_EQ(left.signed_distance({13, 10, 18}), 5.0);  // past the rim: 3-4-5
    EXPECT_EQ(left.bounds_min(), glm::dvec3(6, 6, 6));
    EXPECT_EQ(left.bounds_max(), glm::dvec3(10, 14, 14));
}

TEST(Shape, HalfSphereDistanceMatchesBruteForce) {
    // Against the distance to a dense sampling of the boundary (base disc and arc).
    Shape dome;
    dome.kind = Shape::Kind::half_sphere;
    dome.center = {0, 0, 0};
    dome.radius = 1;
    dome.axis = 2;
    const double pi = std::acos(-1.0);
    double worst = 0.0;
    for (double q = -2.0; q <= 2.0; q += 0.25) {
        for (double h = -1.5; h <= 2.0; h += 0.25) {
            double nearest = 1e9;
            for (int i = 0; i <= 2000; ++i) {
                const double a = pi * i / 2000;  // arc, in the (q, h) half plane
                nearest = std::min(nearest, std::hypot(q - std::cos(a), h - std::sin(a)));
                const double b = -1.0 + 2.0 * i / 2000;  // base
                nearest = std::min(nearest, std::hypot(q - b, h));
            }
            const double sd = dome.signed_distance({q, 0, h});
            worst = std::max(worst, std::abs(std::abs(sd) - nearest));
            const bool inside = h >= 0 && q * q + h * h <= 1.0;
            if (std::abs(sd) > 1e-12) {
                EXPECT_EQ(sd < 0, inside) << q << " " << h;
            }
        }
    }
    std::printf("  largest |sdf| error against sampled boundary: %.3g (bound 2e-3)\n", worst);
    EXPECT_LT(worst, 2e-3);
}

// ---------------------------------------------------------------------------------------------
// Units

TEST(Scene, UnitConversionNumbers) {
    json document = minimal();
    document["domain"]["cells"] = {100, 50, 50};
    document["units"] = {
        {"domain_length_m", 0.1}, {"viscosity_m2_s", 1e-6}, {"gravity_m_s2", {0, -9.81, 0}}};
    document["physics"] = {{"collision", "bgk"}};
    const Scene scene = parse_scene(document, "test.json");
    const UnitConversion& u = scene.units;
    ASSERT_TRUE(u.given);
    const double velocity = std::sqrt(9.81 * 0.1);
    const double dx = 1e-3;
    const double dt = 0.05 * dx / velocity;
    std::printf("  dx %.6g m, dt %.6g s, U %.6g m/s, tau %.8f, g_lat %.6g\n", u.cell_size_m,
                u.time_step_s, u.velocity_m_s, scene.physics.tau, scene.physics.gravity.y);
    EXPECT_DOUBLE_EQ(u.velocity_m_s, velocity);
    EXPECT_EQ(u.lattice_velocity, 0.05);
    EXPECT_DOUBLE_EQ(u.cell_size_m, dx);
    EXPECT_DOUBLE_EQ(u.time_step_s, dt);
    EXPECT_DOUBLE_EQ(scene.physics.tau, 3.0 * 1e-6 * dt / (dx * dx) + 0.5);
    // With U = sqrt(g L): g_lat = u_lat^2 / cells.x exactly.
    EXPECT_DOUBLE_EQ(scene.physics.gravity.y, -0.05 * 0.05 / 100);
    EXPECT_EQ(scene.physics.gravity.x, 0.0);
    EXPECT_EQ(scene.physics.collision, CollisionModel::bgk);

    const std::string text = u.describe();
    std::printf("%s\n", text.c_str());
    EXPECT_NE(text.find("dx = 0.001 m"), std::string::npos);
    EXPECT_NE(text.find("tau = 0.50015"), std::string::npos);
    EXPECT_NE(text.find("Froude number U / sqrt(|g| L) = 1"), std::string::npos);
    EXPECT_NE(text.find("Reynolds number U L / nu = 9.905e+04"), std::string::npos);
    EXPECT_NE(text.find("-2.5e-05"), std::string::npos);
}

TEST(Scene, UnitConversionWithVelocityAndNoGravity) {
    json document = minimal();
    document["domain"]["cells"] = {64, 64, 1};
    document["units"] = {{"domain_length_m", 1.0},
                         {"viscosity_m2_s", 1e-3},
                         {"velocity_m_s", 0.1},
                         {"lattice_velocity", 0.1}};
    const Scene scene = parse_scene(document, "test.json");
    // Re = U L / nu = 100; lattice: nu_lat = u_lat n / Re.
    std::printf("  tau %.8f\n", scene.physics.tau);
    EXPECT_DOUBLE_EQ(scene.physics.tau, 3.0 * 0.1 * 64 / 100 + 0.5);
    EXPECT_FALSE(scene.has_gravity());
    const std::string text = scene.units.describe();
    EXPECT_NE(text.find("Reynolds number U L / nu = 100"), std::string::npos) << text;
    EXPECT_NE(text.find("Froude number U / sqrt(|g| L) = n/a"), std::string::npos) << text;
    EXPECT_EQ(UnitConversion{}.describe(), "lattice units (no physical units given)");
}

// ---------------------------------------------------------------------------------------------
// Rescaling

TEST(Scene, RescaleKeepsReynoldsAndFroude) {
    json document = minimal();
    document["domain"]["cells"] = {64, 64, 32};
    document["liquid"] = {{{"box", {{"min", {0, 0, 0}}, {"max", {64, 12, 32}}}}},
                          {{"sphere", {{"center", {32, 40, 16}}, {"radius", 8}}}}};
    document["boundaries"] = {{"y+", {{"type", "moving_wall"}, {"velocity", {0.05, 0, 0}}}}};
    document["physics"] = {{"tau", 0.56}, {"gravity", {0, -3e-4, 0}}};
    document["steps"] = 1200;
    document["output_every"] = 100;
    const Scene scene = parse_scene(document, "test.json");
    const Scene half = rescale(scene, 32);
    EXPECT_EQ(half.name, scene.name);
    EXPECT_EQ(half.cells, glm::ivec3(32, 32, 16));
    EXPECT_EQ(half.liquid[0].max, glm::dvec3(32, 6, 16));
    EXPECT_EQ(half.liquid[1].center, glm::dvec3(16, 20, 8));
    EXPECT_EQ(half.liquid[1].radius, 4.0);
    EXPECT_DOUBLE_EQ(half.physics.gravity.y, -6e-4);
    EXPECT_DOUBLE_EQ(half.physics.viscosity(), scene.physics.viscosity() * 0.5);
    EXPECT_EQ(half.faces[3].velocity, scene.faces[3].velocity);
    EXPECT_EQ(half.steps, 600);
    EXPECT_EQ(half.output_every, 50);

    // Re = sqrt(g L) L / nu and Fr = U / sqrt(g L) with a fixed lattice U: both unchanged.
    auto reynolds = [](const Scene& s) {
        return std::sqrt(-s.physics.gravity.y * s.cells.y) * s.cells.y / s.physics.viscosity();
    };
    auto froude = [](const Scene& s) {
        return s.faces[3].velocity.x / std::sqrt(-s.physics.gravity.y * s.cells.y);
    };
    const Scene twice = rescale(scene, 128);
    std::printf("  Re %.6g / %.6g / %.6g, Fr %.6g / %.6g / %.6g\n", reynolds(half), reynolds(scene),
                reynolds(twice), froude(half), froude(scene), froude(twice));
    EXPECT_NEAR(reynolds(half) / reynolds(scene), 1.0, 1e-12);
    EXPECT_NEAR(reynolds(twice) / reynolds(scene), 1.0, 1e-12);
    EXPECT_NEAR(froude(half) / froude(scene), 1.0, 1e-12);
    EXPECT_EQ(twice.cells, glm::ivec3(128, 128, 64));
    EXPECT_EQ(twice.steps, 2400);
}

TEST(Scene, RescaleKeepsQuasi2DAxesAndCoverage) {
    json document = minimal();
    document["domain"]["cells"] = {120, 60, 1};
    document["boundaries"] = {{"z-", "periodic"}, {"z+", "periodic"}};
    document["liquid"] = {{{"box", {{"min", {0, 0, 0}}, {"max", {24, 48, 1}}}}}};
    document["output_every"] = 3;
    const Scene scene = parse_scene(document, "test.json");
    const Scene small = rescale(scene, 50);  // s = 5/12
    EXPECT_EQ(small.cells, glm::ivec3(50, 25, 1));
    EXPECT_DOUBLE_EQ(small.liquid[0].max.x, 10.0);
    EXPECT_DOUBLE_EQ(small.liquid[0].max.y, 20.0);
    EXPECT_EQ(small.liquid[0].max.z, 1.0);  // still covers the single cell
    EXPECT_EQ(small.output_every, 1);
    const Scene big = rescale(scene, 240);
    EXPECT_EQ(big.cells, glm::ivec3(240, 120, 1));
    EXPECT_EQ(big.liquid[0].max, glm::dvec3(48, 96, 1));

    for (int bad : {0, -3, 5000}) {
        try {
            rescale(scene, bad);
            ADD_FAILURE() << "rescale to " << bad << " was accepted";
        } catch (const InputError& e) {
            std::printf("  error: %s\n", e.what());
            EXPECT_NE(std::string(e.what()).find("rescale"), std::string::npos);
        }
    }
}

TEST(Scene, RescaleRecomputesUnits) {
    json document = minimal();
    document["domain"]["cells"] = {100, 50, 50};
    document["units"] = {
        {"domain_length_m", 0.1}, {"viscosity_m2_s", 1e-6}, {"gravity_m_s2", {0, -9.81, 0}}};
    const Scene scene = parse_scene(document, "test.json");
    const Scene fine = rescale(scene, 200);
    std::printf("  tau %.8f -> %.8f, g %.6g -> %.6g\n", scene.physics.tau, fine.physics.tau,
                scene.physics.gravity.y, fine.physics.gravity.y);
    EXPECT_EQ(fine.cells, glm::ivec3(200, 100, 100));
    EXPECT_DOUBLE_EQ(fine.units.cell_size_m, 0.5e-3);
    EXPECT_DOUBLE_EQ(fine.units.time_step_s, scene.units.time_step_s / 2);
    EXPECT_NEAR((fine.physics.tau - 0.5) / (scene.physics.tau - 0.5), 2.0, 1e-12);
    EXPECT_DOUBLE_EQ(fine.physics.gravity.y, scene.physics.gravity.y / 2);
}

// ---------------------------------------------------------------------------------------------
// Errors name the file, the JSON pointer, the value and what was expected

TEST(SceneErrors, MissingAndUnknownKeys) {
    json no_domain = minimal();
    no_domain.erase("domain");
    expect_error(no_domain, {"test.json: /domain: missing; expected"});
    json no_name = minimal();
    no_name.erase("name");
    expect_error(no_name, {"/name: missing"});
    json top = minimal();
    top["stpes"] = 3;
    expect_error(top, {"/stpes: unknown key; expected one of name, domain,"});
    json nested = minimal();
    nested["physics"] = {{"tua", 0.6}};
    expect_error(nested, {"/physics/tua: unknown key; expected one of collision, tau, viscosity"});
    json deep = minimal();
    deep["liquid"] = {{{"sphere", {{"centre", {1, 1, 1}}, {"radius", 1}}}}};
    expect_error(deep, {"/liquid/0/sphere/centre: unknown key", "center, radius"});
    json escaped = minimal();
    escaped["render/x"] = 1;
    expect_error(escaped, {"/render~1x: unknown key"});
}

TEST(SceneErrors, WrongTypesAndRanges) {
    json tau = minimal();
    tau["physics"] = {{"tau", 0.4}};
    expect_error(tau, {"test.json: /physics/tau: 0.4 is out of range; expected a number > 0.5"});
    json tau_string = minimal();
    tau_string["physics"] = {{"tau", "0.6"}};
    expect_error(tau_string, {"/physics/tau: \"0.6\" has the wrong type (string)", "a number"});
    json fractional = minimal();
    fractional["domain"]["cells"] = {8, 2.5, 8};
    expect_error(fractional,
                 {"/domain/cells/1: 2.5 has the wrong type", "an integer in [1, 4096]"});
    json zero = minimal();
    zero["domain"]["cells"] = {0, 8, 8};
    expect_error(zero, {"/domain/cells/0: 0 is out of range"});
    json never = minimal();
    never["output_every"] = 0;
    expect_error(never, {"/output_every: 0 is out of range; expected an integer >= 1"});
    json negative = minimal();
    negative["domain"]["cells"] = {8, 8, -1};
    expect_error(negative, {"/domain/cells/2: -1 is out of range"});
    json two = minimal();
    two["domain"]["cells"] = {8, 8};
    expect_error(two, {"/domain/cells: [8,8] has 2 elements"});
    json huge = minimal();
    huge["domain"]["cells"] = {4096, 4096, 256};
    expect_error(huge, {"/domain/cells: [4096,4096,256] is 4294967296 cells", "2^31"});
    json kappa = minimal();
    kappa["physics"] = {{"kappa", 0.2}};
    expect_error(kappa, {"/physics/kappa: 0.2 is out of range; expected a number in [0, 0.1]"});
    json collision = minimal();
    collision["physics"] = {{"collision", "mrt"}};
    expect_error(collision, {"/physics/collision: \"mrt\"", "\"bgk\", \"trt\", \"smagorinsky\""});
    json steps = minimal();
    steps["steps"] = -1;
    expect_error(steps, {"/steps: -1 is out of range; expected an integer >= 0"});
    json infinite = minimal();
    infinite["physics"] = {{"gravity", {0.0, -INFINITY, 0.0}}};
    expect_error(infinite, {"/physics/gravity/1: -inf is not finite"});
    json name = minimal();
    name["name"] = "a b";
    expect_error(name, {"/name: \"a b\" is not a valid name"});
    expect_error(json::array(), {"(root): [] has the wrong type (array)"});
}

TEST(SceneErrors, BoundariesAndShapes) {
    json unpaired = minimal();
    unpaired["boundaries"] = {{"y+", "periodic"}};
    expect_error(unpaired, {"/boundaries/y+: \"periodic\" is not paired", "both y faces"});
    json fast = minimal();
    fast["boundaries"] = {{"y+", {{"type", "moving_wall"}, {"velocity", {0.6, 0, 0}}}}};
    expect_error(fast, {"/boundaries/y+/velocity: [0.6,0,0] is too fast"});
    json normal = minimal();
    normal["boundaries"] = {{"x-", {{"type", "moving_wall"}, {"velocity", {0.01, 0.1, 0}}}}};
    expect_error(normal, {"/boundaries/x-/velocity: [0.01,0.1,0] has a component normal"});
    json no_velocity = minimal();
    no_velocity["boundaries"] = {{"x-", {{"type", "moving_wall"}}}};
    expect_error(no_velocity, {"/boundaries/x-/velocity: missing"});
    json outside = minimal();
    outside["liquid"] = {{{"sphere", {{"center", {20, 2, 1}}, {"radius", 3}}}}};
    expect_error(outside, {"/liquid/0: ", "lies outside the domain [0,8]x[0,4]x[0,2]"});
    json touching = minimal();  // touches the x+ face only: no volume inside
    touching["gas"] = {{{"box", {{"min", {8, 0, 0}}, {"max", {9, 1, 1}}}}}};
    expect_error(touching, {"/gas/0: ", "lies outside"});
    json inverted = minimal();
    inverted["obstacles"] = {{{"box", {{"min", {0, 3, 0}}, {"max", {8, 1, 2}}}}}};
    expect_error(inverted, {"/obstacles/0/box/max: [8,1,2] is not above min"});
    json radius = minimal();
    radius["liquid"] = {{{"sphere", {{"center", {4, 2, 1}}, {"radius", 0}}}}};
    expect_error(radius, {"/liquid/0/sphere/radius: 0 is out of range"});
    json narrow = minimal();
    narrow["gas"] = {{{"sphere", {{"center", {4, 2, 1}}, {"radius", 1}, {"ramp", 0.5}}}}};
    expect_error(narrow, {"/gas/0/sphere/ramp: 0.5 is out of range", "a fill ramp width >= 1"});
    json text_ramp = minimal();
    text_ramp["liquid"] = {{{"box", {{"min", {0, 0, 0}}, {"max", {1, 1, 1}}, {"ramp", "wide"}}}}};
    expect_error(text_ramp, {"/liquid/0/box/ramp: \"wide\" has the wrong type (string)"});
    json obstacle_ramp = minimal();
    obstacle_ramp["obstacles"] = {
        {{"half_sphere", {{"center", {4, 0, 1}}, {"radius", 1}, {"ramp", 2}}}}};
    expect_error(obstacle_ramp, {"/obstacles/0/half_sphere/ramp: 2 is given for an obstacle"});
    json two_kinds = minimal();
    two_kinds["liquid"] = {{{"sphere", {{"center", {4, 2, 1}}, {"radius", 1}}},
                            {"box", {{"min", {0, 0, 0}}, {"max", {1, 1, 1}}}}}};
    expect_error(two_kinds, {"/liquid/0: ", "has 2 keys"});
    json axis = minimal();
    axis["obstacles"] = {{{"half_sphere", {{"center", {4, 0, 1}}, {"radius", 1}, {"axis", "up"}}}}};
    expect_error(axis, {"/obstacles/0/half_sphere/axis: \"up\" is not an axis direction"});
    // Partial overlap is fine.
    json partial = minimal();
    partial["liquid"] = {{{"sphere", {{"center", {8, 4, 2}}, {"radius", 3}}}}};
    EXPECT_EQ(parse_error(partial), "");
}

TEST(SceneErrors, PhysicsAndUnitsConflicts) {
    json both = minimal();
    both["physics"] = {{"tau", 0.6}, {"viscosity", 0.1}};
    expect_error(both, {"/physics/viscosity: 0.1 is given together with /physics/tau"});
    json units = minimal();
    units["units"] = {{"domain_length_m", 1}, {"viscosity_m2_s", 1e-6}, {"velocity_m_s", 1}};
    EXPECT_EQ(parse_error(units), "");
    for (const char* key : {"tau", "viscosity", "gravity"}) {
        json conflict = units;
        conflict["physics"] = {{"collision", "trt"}};
        conflict["physics"][key] = key == std::string("gravity") ? json({0, -1e-4, 0}) : json(0.1);
        expect_error(conflict, {std::string("/physics/") + key + ": ", "together with /units"});
    }
    json no_velocity = units;
    no_velocity["units"].erase("velocity_m_s");
    expect_error(no_velocity, {"/units/velocity_m_s: missing", "no gravity"});
    json too_thin = units;
    too_thin["units"]["viscosity_m2_s"] = 1e-12;
    expect_error(too_thin, {"/units/viscosity_m2_s: 1e-12 gives tau = 0.5000000", "1e-6"});
    json lattice_velocity = units;
    lattice_velocity["units"]["lattice_velocity"] = 0.5;
    expect_error(lattice_velocity, {"/units/lattice_velocity: 0.5 is out of range"});
}

// Values valid as written that give a run nothing can represent (issue 14, part 5): the check
// is on what they derive, and names the field they came from.
TEST(SceneErrors, DerivedTauOutOfRange) {
    json huge = minimal();
    huge["physics"] = {{"viscosity", 1e308}};
    expect_error(huge, {"/physics/viscosity: 1e+308 gives tau = inf", "tau - 0.5 >= 1e-6"});
    json denormal = minimal();
    denormal["physics"] = {{"viscosity", 1e-320}};
    expect_error(denormal, {"/physics/viscosity: 1e-320 gives tau = 0.5;"});
    json thin = minimal();
    thin["physics"] = {{"viscosity", 1e-7}};  // tau - 0.5 = 3e-7
    expect_error(thin, {"/physics/viscosity: 1e-07 gives tau = 0.5000003"});
    json resolvable = minimal();
    resolvable["physics"] = {{"viscosity", 1e-6}};  // tau - 0.5 = 3e-6, float resolves it
    EXPECT_EQ(parse_error(resolvable), "");
    json near_half = minimal();
    near_half["physics"] = {{"tau", 0.5 + 1e-7}};
    expect_error(near_half, {"/physics/tau: 0.5000001 is out of range", "by at least 1e-6"});
    json float_overflow = minimal();
    float_overflow["physics"] = {{"tau", 1e39}};  // finite as a double, inf as a float
    expect_error(float_overflow, {"/physics/tau: 1e+39 is out of range", "finite as a float"});
    json magic = minimal();
    magic["physics"] = {{"collision", "trt"}, {"tau", 0.6}, {"trt_magic", 1e308}};
    expect_error(magic, {"/physics/trt_magic: 1e+308 gives tau- = ", "= inf (tau = 0.6)"});
    json units = minimal();
    units["units"] = {{"domain_length_m", 1}, {"viscosity_m2_s", 1e300}, {"velocity_m_s", 1}};
    expect_error(units, {"/units/viscosity_m2_s: 1e+300 gives tau = "});
}

TEST(SceneErrors, GravityBeyondTheSoundSpeedPerStep) {
    json huge = minimal();
    huge["physics"] = {{"gravity", {0, -1e308, 0}}};
    expect_error(huge, {"/physics/gravity: [0,-1e+308,0] has |g| = 1e+308 per step",
                        "|g| < 1/sqrt(3) = 0.5774"});
    json diagonal = minimal();
    diagonal["physics"] = {{"gravity", {0.4, -0.4, 0.0}}};  // each below, |g| = 0.566 ...
    EXPECT_EQ(parse_error(diagonal), "");
    diagonal["physics"]["gravity"] = {0.4, -0.4, 0.1};  // ... and now 0.574: still below
    EXPECT_EQ(parse_error(diagonal), "");
    diagonal["physics"]["gravity"] = {0.4, -0.4, 0.2};  // |g| = 0.6
    expect_error(diagonal, {"/physics/gravity: [0.4,-0.4,0.2] has |g| = 0.6 per step"});
    json units = minimal();
    units["units"] = {{"domain_length_m", 1},
                      {"viscosity_m2_s", 1e-3},
                      {"gravity_m_s2", {0, -1e30, 0}},
                      {"velocity_m_s", 1}};
    expect_error(units, {"/units/gravity_m_s2: [0,-1e+30,0] gives a lattice gravity of [0, "});

    json scene = minimal();
    scene["domain"]["cells"] = {64, 64, 64};
    scene["physics"] = {{"gravity", {0, -0.05, 0}}};
    const Scene fine = parse_scene(scene, "test.json");
    try {
        rescale(fine, 4);  // gravity goes as 1/dx: 0.05 * 16 = 0.8
        ADD_FAILURE() << "rescaled gravity 0.8 was accepted";
    } catch (const InputError& e) {
        std::printf("  error: %s\n", e.what());
        EXPECT_NE(std::string(e.what()).find("rescale to 4 cells: gravity becomes [0, -0.8, 0]"),
                  std::string::npos)
            << e.what();
    }
}

TEST(SceneErrors, RampAndPositionsBeyondTheDomain) {
    json ramp = minimal();  // 8 x 4 x 2 cells: the longest axis is 8
    ramp["liquid"] = {{{"sphere", {{"center", {4, 2, 1}}, {"radius", 1}, {"ramp", 8}}}}};
    EXPECT_EQ(parse_error(ramp), "");
    ramp["liquid"][0]["sphere"]["ramp"] = 8.5;
    expect_error(ramp, {"/liquid/0/sphere/ramp: 8.5 is out of range",
                        "a fill ramp width >= 1 and <= 8 cells"});
    ramp["liquid"][0]["sphere"]["ramp"] = 1e308;
    expect_error(ramp, {"/liquid/0/sphere/ramp: 1e+308 is out of range"});
    json corner = minimal();
    corner["liquid"] = {{{"box", {{"min", {-1e308, 0, 0}}, {"max", {4, 4, 2}}}}}};
    expect_error(corner, {"/liquid/0/box/min/0: -1e+308 is out of range", "within +-2^24"});
    json radius = minimal();
    radius["gas"] = {{{"sphere", {{"center", {4, 2, 1}}, {"radius", 1e30}}}}};
    expect_error(radius, {"/gas/0/sphere/radius: 1e+30 is out of range", "at most 2^24"});
    json negative_zero = minimal();
    negative_zero["gas"] = {{{"sphere", {{"center", {4, 2, 1}}, {"radius", -0.0}}}}};
    expect_error(negative_zero, {"/gas/0/sphere/radius: -0.0 is out of range"});
    json smagorinsky = minimal();
    smagorinsky["physics"] = {{"collision", "smagorinsky"}, {"smagorinsky_constant", 1e308}};
    expect_error(smagorinsky,
                 {"/physics/smagorinsky_constant: 1e+308 is out of range", "in [0, 1]"});
}

// ---------------------------------------------------------------------------------------------
// Files

TEST(SceneFiles, LoadNamesTheFile) {
    TempFile file(R"({"name": "from_file", "domain": {"cells": [4, 4, 4]}})");
    const Scene scene = load_scene(file.path());
    EXPECT_EQ(scene.name, "from_file");
    EXPECT_EQ(scene.file, file.path());

    TempFile bad(R"({"name": "x", "domain": {"cells": [4, 4, 4]}, "physics": {"tau": 0.2}})");
    try {
        load_scene(bad.path());
        ADD_FAILURE() << "tau 0.2 was accepted";
    } catch (const InputError& e) {
        std::printf("  error: %s\n", e.what());
        EXPECT_EQ(std::string(e.what()).rfind(bad.path().string() + ": /physics/tau: 0.2", 0), 0u);
    }
}

TEST(SceneFiles, UnreadableInvalidAndDuplicate) {
    auto error_of = [](const std::filesystem::path& path) -> std::string {
        try {
            load_scene(path);
        } catch (const InputError& e) {
            std::printf("  error: %s\n", e.what());
            return e.what();
        }
        return "";
    };
    const std::string absent = error_of("/nonexistent/scene.json");
    EXPECT_NE(absent.find("/nonexistent/scene.json: cannot read"), std::string::npos) << absent;
    const std::string folder = error_of("/tmp");
    EXPECT_NE(folder.find("/tmp: cannot read: it is a directory"), std::string::npos) << folder;

    TempFile invalid("{\n  \"name\": \"x\",\n}\n");
    const std::string syntax = error_of(invalid.path());
    EXPECT_NE(syntax.find(invalid.path().string() + ": invalid JSON: parse error at line 3"),
              std::string::npos)
        << syntax;

    TempFile duplicate(R"({"name": "x", "domain": {"cells": [4, 4, 4]},
        "liquid": [{"box": {"min": [0, 0, 0], "max": [1, 1, 1]}},
                   {"sphere": {"center": [1, 1, 1], "radius": 1, "radius": 2}}]})");
    const std::string twice = error_of(duplicate.path());
    EXPECT_NE(twice.find(": /liquid/1/sphere/radius: duplicate key"), std::string::npos) << twice;

    TempFile overflow(R"({"name": "x", "domain": {"cells": [4, 4, 4]}, "steps": 1e999})");
    const std::string too_big = error_of(overflow.path());
    EXPECT_NE(too_big.find(": invalid JSON: number overflow"), std::string::npos) << too_big;
}

// nlohmann's parser is iterative, but copying or printing a value recurses: a million nested
// arrays overflowed the stack (SIGSEGV) before the depth check.
TEST(SceneFiles, DeepNestingIsRefusedWhileParsing) {
    const std::size_t levels = 1000000;
    for (const char* where : {"render", "physics"}) {
        std::string text = R"({"name": "x", "domain": {"cells": [4, 4, 4]}, ")";
        text += where;
        text += where == std::string("render") ? R"(": {"camera": )" : R"(": {"tau": )";
        text += std::string(levels, '[') + std::string(levels, ']') + "}}";
        TempFile deep(text);
        try {
            load_scene(deep.path());
            ADD_FAILURE() << "a million nested arrays were accepted";
        } catch (const InputError& e) {
            const std::string message = e.what();
            std::printf("  error: %.160s...\n", message.c_str());
            EXPECT_EQ(message.rfind(deep.path().string() + ": /" + where, 0), 0u) << message;
            EXPECT_NE(message.find("nested more than 64 levels deep"), std::string::npos)
                << message;
        }
    }
    std::string ok = R"({"name": "x", "domain": {"cells": [4, 4, 4]}, "render": {"a": )";
    ok += std::string(62, '[') + std::string(62, ']') + "}}";  // 64 containers in all
    TempFile deepest(ok);
    try {
        load_scene(deepest.path());
    } catch (const InputError& e) {
        // Past the parser: the renderer's own check refuses the unknown key, not the depth.
        EXPECT_EQ(std::string(e.what()).find("nested"), std::string::npos) << e.what();
    }
}

// A file of several GB given as the scene is refused from its size, before it is read.
TEST(SceneFiles, HugeFileIsRefusedBeforeItIsRead) {
    TempFile huge("{}");
    std::filesystem::resize_file(huge.path(), std::uintmax_t(5) << 30);  // sparse: no disk used
    const auto start = std::chrono::steady_clock::now();
    try {
        load_scene(huge.path());
        ADD_FAILURE() << "a 5 GiB scene file was accepted";
    } catch (const InputError& e) {
        std::printf("  error: %s\n", e.what());
        EXPECT_NE(std::string(e.what()).find(huge.path().string() +
                                             ": cannot read: it is 5368709120 bytes; expected "
                                             "a JSON scene file of at most 16777216 bytes"),
                  std::string::npos)
            << e.what();
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("  refused in %.3f s (bound 1 s)\n", seconds);
    EXPECT_LT(seconds, 1.0);
}

TEST(SceneFiles, GoldenScenesLoad) {
    const std::filesystem::path golden = std::filesystem::path(LBMTRACE_SOURCE_DIR) / "golden";
    int count = 0;
    for (const auto& entry : std::filesystem::directory_iterator(golden)) {
        const std::filesystem::path file = entry.path() / "scene.json";
        if (!std::filesystem::exists(file)) continue;
        const Scene scene = load_scene(file);
        std::printf("  %-14s cells %4d %4d %4d  tau %.4f  g [%g, %g, %g]  steps %d\n",
                    scene.name.c_str(), scene.cells.x, scene.cells.y, scene.cells.z,
                    scene.physics.tau, scene.physics.gravity.x, scene.physics.gravity.y,
                    scene.physics.gravity.z, scene.steps);
        EXPECT_EQ(scene.name, entry.path().filename().string());
        // Every golden render section is valid for its scene (the renderer checks it).
        EXPECT_NO_THROW(parse_render_settings(scene)) << scene.name;
        EXPECT_FALSE(scene.liquid.empty()) << scene.name;
        ++count;
    }
    EXPECT_GE(count, 7);

    const Scene lid = load_scene(golden / "lid_cavity" / "scene.json");
    const double reynolds = lid.faces[3].velocity.x * lid.cells.x / lid.physics.viscosity();
    std::printf("  lid_cavity Re = %.6g (100 intended)\n", reynolds);
    EXPECT_NEAR(reynolds, 100.0, 1e-9);
    EXPECT_DOUBLE_EQ(lid.physics.tau, 0.692);
    const Scene dam = load_scene(golden / "dam_break" / "scene.json");
    EXPECT_TRUE(dam.periodic(2));
    EXPECT_FALSE(dam.periodic(0));
    EXPECT_EQ(dam.physics.collision, CollisionModel::smagorinsky);
    const Scene obstacle = load_scene(golden / "obstacle_dam" / "scene.json");
    ASSERT_EQ(obstacle.obstacles.size(), 1u);
    EXPECT_EQ(obstacle.obstacles[0].kind, Shape::Kind::half_sphere);
}

}  // namespace
}  // namespace lbmtrace
