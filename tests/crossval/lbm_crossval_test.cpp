// The OpenCL simulation against the CPU reference, both in float: the same cell flags step by
// step on drop_splash, the same fields after a few steps, the reference's mass bound, and the
// same Poiseuille fields on the plain path. Each test prints what it measured beside its bound.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "common/scene.h"
#include "gpu/cl/lbm_simulation.h"
#include "common/cell_flags.h"
#include "reference/lbm/simulation.h"
#include "tests/support/scenes.h"

namespace lbmtrace {
namespace {

constexpr int splash_cells = 48;
constexpr double field_bound = 1e-5;
constexpr double float_mass_bound = 1e-5;  ///< tests/validation/mass_conservation_test.cpp

double seconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

Scene drop_splash() {
    return rescale(load_scene(LBMTRACE_SOURCE_DIR "/golden/drop_splash/scene.json"), splash_cells);
}

std::unique_ptr<gpu::ClSimulation> open_device(const Scene& scene) {
    const auto start = std::chrono::steady_clock::now();
    auto sim = std::make_unique<gpu::ClSimulation>(scene, lbm::SimulationOptions{});
    std::printf("OpenCL %s on %s / %s: kernels compiled in %.2f s (set-up %.2f s)\n",
                scene.name.c_str(), sim->device().platform.c_str(), sim->device().device.c_str(),
                sim->compile_seconds(), seconds_since(start));
    return sim;
}

struct FieldDifference {
    double rho = 0, u = 0, fill = 0;
    std::int64_t compared = 0;
};

/// Largest differences over the cells that are liquid on both sides.
FieldDifference compare_fields(const lbm::Simulation<float>& reference,
                               const gpu::ClSimulation& port) {
    FieldDifference d;
    const GridShape& s = reference.shape();
    for (int z = 0; z < s.nz; ++z)
        for (int y = 0; y < s.ny; ++y)
            for (int x = 0; x < s.nx; ++x) {
                const auto liquid = [](std::uint8_t t) {
                    return t == lbm::cell_fluid || t == lbm::cell_interface;
                };
                if (!liquid(reference.cell_type(x, y, z)) || !liquid(port.cell_type(x, y, z)))
                    continue;
                d.rho =
                    std::max(d.rho, std::abs(reference.density(x, y, z) - port.density(x, y, z)));
                const glm::dvec3 du = reference.velocity(x, y, z) - port.velocity(x, y, z);
                d.u = std::max(d.u, std::sqrt(du.x * du.x + du.y * du.y + du.z * du.z));
                d.fill = std::max(d.fill, std::abs(reference.fill(x, y, z) - port.fill(x, y, z)));
                ++d.compared;
            }
    return d;
}

/// The first cell whose type differs, or -1.
std::int64_t first_parting_cell(const lbm::Simulation<float>& reference,
                                const std::vector<std::uint8_t>& port_types) {
    const GridShape& s = reference.shape();
    std::int64_t k = 0;
    for (int z = 0; z < s.nz; ++z)
        for (int y = 0; y < s.ny; ++y)
            for (int x = 0; x < s.nx; ++x, ++k)
                if (reference.cell_type(x, y, z) != port_types[std::size_t(k)]) return k;
    return -1;
}

TEST(LbmCrossval, DropSplashFlagsAndFieldsAgree) {
    const auto start = std::chrono::steady_clock::now();
    const Scene scene = drop_splash();
    lbm::Simulation<float> reference(scene);
    auto port = open_device(scene);
    ASSERT_TRUE(port->free_surface());
    const GridShape& s = reference.shape();

    constexpr int flag_steps = 100, field_steps = 10;
    // Beyond the 100 asserted steps the run goes on, unasserted, to say where the flags part.
    constexpr int watch_steps = 400;
    int parted_at = -1;
    for (int step = 1; step <= watch_steps && parted_at < 0; ++step) {
        reference.step();
        const auto step_start = std::chrono::steady_clock::now();
        port->step();
        if (step == 1)
            std::printf(
                "first OpenCL step %.2f s (PoCL builds each kernel's work-group function at its "
                "first launch)\n",
                seconds_since(step_start));
        const std::int64_t k = first_parting_cell(reference, port->cell_types());
        if (k >= 0) {
            parted_at = step;
            const int x = int(k % s.nx), y = int(k / s.nx % s.ny), z = int(k / s.nx / s.ny);
            std::printf(
                "drop_splash %d^3: flags part at step %d, first cell (%d, %d, %d): reference %s, "
                "OpenCL %s\n",
                splash_cells, step, x, y, z, lbm::cell_type_name(reference.cell_type(x, y, z)),
                lbm::cell_type_name(port->cell_type(x, y, z)));
        }
        if (step == field_steps) {
            const FieldDifference d = compare_fields(reference, *port);
            std::printf(
                "drop_splash %d^3 after %d steps: max |drho| %.3e, max |du| %.3e (bound %.0e "
                "each), max |dfill| %.3e, over %lld liquid cells\n",
                splash_cells, field_steps, d.rho, d.u, field_bound, d.fill,
                static_cast<long long>(d.compared));
            EXPECT_LE(d.rho, field_bound);
            EXPECT_LE(d.u, field_bound);
        }
    }
    if (parted_at < 0)
        std::printf("drop_splash %d^3: flags identical for all %d steps run (asserted: %d)\n",
                    splash_cells, watch_steps, flag_steps);
    EXPECT_TRUE(parted_at < 0 || parted_at > flag_steps)
        << "cell flags part at step " << parted_at << ", within the first " << flag_steps;
    std::printf("  (%.2f s)\n", seconds_since(start));
}

TEST(LbmCrossval, DropSplashMassWithinTheReferenceBound) {
    const auto start = std::chrono::steady_clock::now();
    const Scene scene = drop_splash();
    auto port = open_device(scene);
    constexpr int steps = 2000;
    const double mass0 = port->stats().mass;
    double worst = 0;
    lbm::SimulationStats st;
    const auto run_start = std::chrono::steady_clock::now();
    for (int done = 0; done < steps; done += 100) {
        port->advance(100);
        st = port->stats();
        worst = std::max(worst, std::abs(st.mass_drift));
    }
    const double seconds = seconds_since(run_start);
    std::printf(
        "mass drop_splash %d^3 OpenCL float %d steps: mass %.12g -> %.12g, relative drift %.3e "
        "(bound %.0e, the reference's), worst |drift| at a sampled step %.3e; fluid %lld, "
        "interface %lld, gas %lld; %.1f MLUPs with stats every 100 steps\n",
        splash_cells, steps, mass0, st.mass, st.mass_drift, float_mass_bound, worst,
        static_cast<long long>(st.fluid), static_cast<long long>(st.interface),
        static_cast<long long>(st.gas),
        double(port->shape().interior_cells()) * steps / seconds / 1e6);
    EXPECT_LE(std::abs(st.mass_drift), float_mass_bound);
    EXPECT_LE(worst, float_mass_bound);
    std::printf("  (%.2f s)\n", seconds_since(start));
}

/// A channel between bounce-back walls on y, periodic along x and z, driven along x
/// (tests/validation/poiseuille_test.cpp's set-up, with some extent in x and z).
/// Flags compared step by step and fields after `field_steps`, for scenes beyond drop_splash.
void check_free_surface(const Scene& scene, int flag_steps, int field_steps, const char* what) {
    const auto start = std::chrono::steady_clock::now();
    lbm::Simulation<float> reference(scene);
    auto port = open_device(scene);
    ASSERT_TRUE(port->free_surface());
    const GridShape& s = reference.shape();
    int parted_at = -1;
    for (int step = 1; step <= flag_steps && parted_at < 0; ++step) {
        reference.step();
        port->step();
        const std::int64_t k = first_parting_cell(reference, port->cell_types());
        if (k >= 0) {
            parted_at = step;
            std::printf("%s: flags part at step %d, first cell (%d, %d, %d)\n", what, step,
                        int(k % s.nx), int(k / s.nx % s.ny), int(k / s.nx / s.ny));
        }
        if (step == field_steps) {
            const FieldDifference d = compare_fields(reference, *port);
            std::printf(
                "%s after %d steps: max |drho| %.3e, max |du| %.3e (bound %.0e each), max "
                "|dfill| %.3e\n",
                what, field_steps, d.rho, d.u, field_bound, d.fill);
            EXPECT_LE(d.rho, field_bound);
            EXPECT_LE(d.u, field_bound);
        }
    }
    if (parted_at < 0) std::printf("%s: flags identical for %d steps\n", what, flag_steps);
    EXPECT_LT(parted_at, 0) << what << ": flags part at step " << parted_at;
    std::printf("  (%.2f s)\n", seconds_since(start));
}

/// An enclosed bubble: the ideal-gas pressure per region (labelled on the host each step).
TEST(LbmCrossval, GasBubbleWithBubblePressureAgrees) {
    const Scene scene =
        rescale(load_scene(LBMTRACE_SOURCE_DIR "/golden/gas_bubble/scene.json"), 32);
    check_free_surface(scene, 60, 10, "gas_bubble 24x32x24 (bubble pressure)");
}

/// The excess mass handed on along the surface normal.
TEST(LbmCrossval, DropSplashNormalExcessAgrees) {
    Scene scene = rescale(load_scene(LBMTRACE_SOURCE_DIR "/golden/drop_splash/scene.json"), 32);
    scene.physics.excess_mass = ExcessMassModel::normal;
    check_free_surface(scene, 60, 10, "drop_splash 32^3 (normal excess weights)");
}

/// `nx` = 8 runs the vector stream-collide kernel (8 cells per work-item); an odd `nx` the
/// scalar one.
Scene poiseuille_channel(CollisionModel model, int nx = 8) {
    const int h = 16;
    Scene scene = test::box_scene(nx, h, 4, BoundaryType::periodic);
    test::set_axis(scene, 1, BoundaryType::wall);
    scene.name = "poiseuille_channel";
    scene.physics.collision = model;
    scene.physics.tau = 0.8;
    const double nu = (scene.physics.tau - 0.5) / 3.0;
    scene.physics.gravity = {8.0 * nu * 0.02 / (h * h), 0.0, 0.0};
    return scene;
}

void check_poiseuille(CollisionModel model, const char* name, int nx = 8) {
    const auto start = std::chrono::steady_clock::now();
    const Scene scene = poiseuille_channel(model, nx);
    lbm::Simulation<float> reference(scene);
    auto port = open_device(scene);
    ASSERT_FALSE(port->free_surface());
    constexpr int steps = 3000;
    reference.advance(steps);
    port->advance(steps);
    const FieldDifference d = compare_fields(reference, *port);
    double u_max = 0;
    for (int y = 0; y < scene.cells.y; ++y) u_max = std::max(u_max, reference.velocity(0, y, 0).x);
    std::printf(
        "Poiseuille %s %dx%dx%d after %d steps (u_max %.4f): max |drho| %.3e, max |du| %.3e "
        "(bound %.0e each) over %lld cells\n",
        name, scene.cells.x, scene.cells.y, scene.cells.z, steps, u_max, d.rho, d.u, field_bound,
        static_cast<long long>(d.compared));
    EXPECT_LE(d.rho, field_bound);
    EXPECT_LE(d.u, field_bound);
    std::printf("  (%.2f s)\n", seconds_since(start));
}

TEST(LbmCrossval, PoiseuilleTrtFieldsAgree) {
    check_poiseuille(CollisionModel::trt, "TRT");
}

TEST(LbmCrossval, PoiseuilleTrtScalarKernelFieldsAgree) {
    check_poiseuille(CollisionModel::trt, "TRT (scalar kernel)", 5);
}

TEST(LbmCrossval, PoiseuilleSmagorinskyFieldsAgree) {
    check_poiseuille(CollisionModel::smagorinsky, "Smagorinsky");
}

/// A lid-driven cavity: moving-wall bounce-back, BGK.
TEST(LbmCrossval, LidCavityFieldsAgree) {
    const auto start = std::chrono::steady_clock::now();
    Scene scene = test::box_scene(16, 16, 16, BoundaryType::wall);
    scene.name = "lid_cavity";
    scene.faces[3].type = BoundaryType::moving_wall;  // y+
    scene.faces[3].velocity = {0.05, 0.0, 0.0};
    scene.physics.collision = CollisionModel::bgk;
    scene.physics.tau = 0.6;
    lbm::Simulation<float> reference(scene);
    auto port = open_device(scene);
    constexpr int steps = 500;
    reference.advance(steps);
    port->advance(steps);
    const FieldDifference d = compare_fields(reference, *port);
    std::printf(
        "lid cavity 16^3 BGK after %d steps: max |drho| %.3e, max |du| %.3e (bound %.0e each)\n",
        steps, d.rho, d.u, field_bound);
    EXPECT_LE(d.rho, field_bound);
    EXPECT_LE(d.u, field_bound);
    std::printf("  (%.2f s)\n", seconds_since(start));
}

}  // namespace
}  // namespace lbmtrace
