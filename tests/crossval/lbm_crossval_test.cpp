// The OpenCL simulation against the CPU reference, both in float: the same cell flags step by
// step on drop_splash, the same fields after a few steps, the reference's mass bound, and the
// same Poiseuille fields on the plain path, and a shear wave set distribution by distribution;
// the port's in-place streaming against its own two buffers.
// Each test prints what it measured beside its bound.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <fmt/format.h>

#include <gtest/gtest.h>

#include "common/cell_flags.h"
#include "common/lattice.h"
#include "common/scene.h"
#include "gpu/cl/lbm_simulation.h"
#include "reference/lbm/collision.h"
#include "reference/lbm/simulation.h"
#include "tests/support/scenes.h"
#include "tests/support/streaming_cases.h"

namespace lbmtrace {
namespace {

constexpr int splash_cells = 48;
/// The free-surface scenes' fields after 10 steps, port against reference, both float (PoCL,
/// pthread device, 2026-12-16): drop_splash 48^3 |drho| 1.27e-8, |du| 4.2e-9, |dfill| 6.0e-8
/// (half an ulp of 1); gas_bubble 24x32x24 2.3e-8, 5.4e-9, 1.2e-7; drop_splash 32^3 (normal
/// excess) 8.7e-9, 5.5e-9, 6.0e-8. The bounds are 10x the smallest of the three (rounded
/// down), so within 10x of each scene's figure; the largest figure is 2.6x to 3.4x under them.
struct FieldBounds {
    double rho, u, fill;
};
constexpr FieldBounds free_surface_bounds = {8.6e-8, 4.1e-8, 5.9e-7};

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
template <class Reference, class Port>
FieldDifference compare_fields(const Reference& reference, const Port& port) {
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

    // Every step run is asserted: the flags are equal for all 400 (measured on PoCL
    // 2026-12-16; the run stops at the first step where they part and says where).
    constexpr int flag_steps = 400, field_steps = 10;
    int parted_at = -1;
    for (int step = 1; step <= flag_steps && parted_at < 0; ++step) {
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
            const FieldBounds& b = free_surface_bounds;
            std::printf(
                "drop_splash %d^3 after %d steps: max |drho| %.3e (bound %.1e), max |du| %.3e "
                "(bound %.1e), max |dfill| %.3e (bound %.1e), over %lld liquid cells\n",
                splash_cells, field_steps, d.rho, b.rho, d.u, b.u, d.fill, b.fill,
                static_cast<long long>(d.compared));
            EXPECT_LE(d.rho, b.rho);
            EXPECT_LE(d.u, b.u);
            EXPECT_LE(d.fill, b.fill);
        }
    }
    if (parted_at < 0)
        std::printf("drop_splash %d^3: flags identical for all %d steps run (bound: all)\n",
                    splash_cells, flag_steps);
    EXPECT_LT(parted_at, 0) << "cell flags part at step " << parted_at << " of " << flag_steps;
    std::printf("  (%.2f s)\n", seconds_since(start));
}

/// Cells of the port whose fill level is not their type's: a gas cell's must be 0 and a fluid
/// cell's 1 exactly (the surface's cells are compared with the reference elsewhere). Sweeps 4-6
/// leave the rows away from the surface alone, and a stale level there (a spray cell that
/// emptied) would render as liquid.
std::int64_t cells_with_stale_fill(const gpu::ClSimulation& port) {
    const GridShape& s = port.shape();
    const std::vector<std::uint8_t> types = port.cell_types();
    std::int64_t stale = 0, k = 0;
    for (int z = 0; z < s.nz; ++z)
        for (int y = 0; y < s.ny; ++y)
            for (int x = 0; x < s.nx; ++x, ++k) {
                const std::uint8_t t = types[std::size_t(k)];
                if (t == lbm::cell_gas || t == lbm::cell_fluid)
                    stale += port.fill(x, y, z) != (t == lbm::cell_fluid ? 1.0 : 0.0);
            }
    return stale;
}

/// The port's mass against the reference's, both float, at every 10th of 2000 steps of
/// drop_splash 48^3 (the flags part somewhere after step 400, so the two runs are different
/// splashes by the end; the masses must still agree to float rounding), and the port's drift.
/// At the same steps, the port's gas and fluid cells hold fill levels 0 and 1.
TEST(LbmCrossval, DropSplashMassFollowsTheReferenceStepByStep) {
    // Measured on PoCL 2026-12-16: |m_port - m_ref| / m_0 at most 8.6e-9 (at step 1990; it
    // grows as the runs go apart); the port's drift at most 2.51e-7 (the float reference's
    // 2.43e-7 at step 2000, tests/validation/mass_conservation_test.cpp). Bounds 10x those.
    constexpr double step_difference_bound = 8.6e-8;
    constexpr double drift_bound = 2.5e-6;
    const auto start = std::chrono::steady_clock::now();
    const Scene scene = drop_splash();
    lbm::Simulation<float> reference(scene);
    auto port = open_device(scene);
    // Every 10th step: the port's stats() reads the whole lattice back from the device, which
    // at every step made the test three times as long.
    constexpr int steps = 2000, compare_every = 10;
    const double mass0 = reference.stats().mass, port_mass0 = port->stats().mass;
    double worst_difference = 0, worst_drift = 0;
    int worst_step = 0;
    std::int64_t stale_fill = 0;
    lbm::SimulationStats st, ref_st;
    for (int step = compare_every; step <= steps; step += compare_every) {
        reference.advance(compare_every);
        port->advance(compare_every);
        st = port->stats();
        ref_st = reference.stats();
        const double difference = std::abs(st.mass - ref_st.mass) / mass0;
        if (difference > worst_difference) worst_difference = difference, worst_step = step;
        worst_drift = std::max(worst_drift, std::abs(st.mass_drift));
        stale_fill += cells_with_stale_fill(*port);
    }
    std::printf(
        "mass drop_splash %d^3 OpenCL float against the reference float, every %d steps of %d: "
        "largest |m_port - m_ref| / m_0 %.3e at step %d (bound %.1e); port mass %.12g -> %.12g, "
        "largest |drift| %.3e (bound %.1e; the reference's at step %d %.3e); fluid %lld, "
        "interface %lld, gas %lld\n",
        splash_cells, compare_every, steps, worst_difference, worst_step, step_difference_bound,
        port_mass0, st.mass, worst_drift, drift_bound, steps, ref_st.mass_drift,
        static_cast<long long>(st.fluid), static_cast<long long>(st.interface),
        static_cast<long long>(st.gas));
    std::printf(
        "  gas or fluid cells of the port whose fill is not 0 or 1, summed over the %d checks: "
        "%lld (bound 0)\n",
        steps / compare_every, static_cast<long long>(stale_fill));
    EXPECT_LE(worst_difference, step_difference_bound);
    EXPECT_LE(worst_drift, drift_bound);
    EXPECT_EQ(stale_fill, 0);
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
            const FieldBounds& b = free_surface_bounds;
            std::printf(
                "%s after %d steps: max |drho| %.3e (bound %.1e), max |du| %.3e (bound %.1e), "
                "max |dfill| %.3e (bound %.1e)\n",
                what, field_steps, d.rho, b.rho, d.u, b.u, d.fill, b.fill);
            EXPECT_LE(d.rho, b.rho);
            EXPECT_LE(d.u, b.u);
            EXPECT_LE(d.fill, b.fill);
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

/// The plain-path fields of the port against the float reference, bounded by the float noise
/// floor of the same fields: the float reference's own difference from the double reference
/// (run here beside it), times 2, since two float implementations that round differently
/// (another device's fused multiply-adds) each part from the exact sum by about that floor.
/// On PoCL the port is bitwise equal to the float reference here (measured 2026-12-16).
void check_plain_fields(const lbm::Simulation<float>& reference,
                        const lbm::Simulation<double>& exact, const gpu::ClSimulation& port,
                        const std::string& what) {
    const FieldDifference d = compare_fields(reference, port);
    const FieldDifference floor = compare_fields(reference, exact);
    const double rho_bound = 2.0 * floor.rho, u_bound = 2.0 * floor.u;
    std::printf(
        "%s: max |drho| %.3e (bound %.2e), max |du| %.3e (bound %.2e) over %lld cells; bounds "
        "2x the float reference's difference from the double one (|drho| %.2e, |du| %.2e)\n",
        what.c_str(), d.rho, rho_bound, d.u, u_bound, static_cast<long long>(d.compared), floor.rho,
        floor.u);
    EXPECT_GT(floor.u, 0.0) << "the float and double references cannot be equal";
    EXPECT_LE(d.rho, rho_bound);
    EXPECT_LE(d.u, u_bound);
}

void check_poiseuille(CollisionModel model, const char* name, int nx = 8) {
    const auto start = std::chrono::steady_clock::now();
    const Scene scene = poiseuille_channel(model, nx);
    lbm::Simulation<float> reference(scene);
    lbm::Simulation<double> exact(scene);
    auto port = open_device(scene);
    ASSERT_FALSE(port->free_surface());
    constexpr int steps = 3000;
    reference.advance(steps);
    exact.advance(steps);
    port->advance(steps);
    double u_max = 0;
    for (int y = 0; y < scene.cells.y; ++y) u_max = std::max(u_max, reference.velocity(0, y, 0).x);
    check_plain_fields(reference, exact, *port,
                       fmt::format("Poiseuille {} {}x{}x{} after {} steps (u_max {:.4f})", name,
                                   scene.cells.x, scene.cells.y, scene.cells.z, steps, u_max));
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

/// A shear wave set by set_distribution on all three (the report's shear-wave case): the port's
/// copy reaches the device with its periodic ghosts, and what it reads back is what it was given.
TEST(LbmCrossval, ShearWaveSetByDistributionsAgrees) {
    const auto start = std::chrono::steady_clock::now();
    constexpr int length = 32;
    Scene scene = test::box_scene(1, length, 1, BoundaryType::periodic);
    scene.name = "shear_wave";
    scene.physics.tau = 0.8;
    lbm::Simulation<float> reference(scene);
    lbm::Simulation<double> exact(scene);
    auto port = open_device(scene);
    const double k = 2.0 * 3.141592653589793 / length;
    int read_back_differ = 0;
    for (int j = 0; j < length; ++j)
        for (int i = 0; i < d3q19::q; ++i) {
            const double f =
                lbm::equilibrium_deviation<double>(i, 1.0, 1e-3 * std::sin(k * (j + 0.5)), 0, 0);
            reference.set_distribution(i, 0, j, 0, f);
            exact.set_distribution(i, 0, j, 0, f);
            port->set_distribution(i, 0, j, 0, f);
            read_back_differ += port->distribution(i, 0, j, 0) != double(float(f));
        }
    std::printf("shear wave: %d of %d distributions read back other than set, in float (bound 0)\n",
                read_back_differ, length * d3q19::q);
    EXPECT_EQ(read_back_differ, 0);
    constexpr int steps = 300;
    reference.advance(steps);
    exact.advance(steps);
    port->advance(steps);
    check_plain_fields(reference, exact, *port,
                       fmt::format("shear wave 1x{}x1 BGK after {} steps (u_x(0.5) {:.3e})", length,
                                   steps, exact.velocity(0, length / 4, 0).x));
    std::printf("  (%.2f s)\n", seconds_since(start));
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
    lbm::Simulation<double> exact(scene);
    auto port = open_device(scene);
    constexpr int steps = 500;
    reference.advance(steps);
    exact.advance(steps);
    port->advance(steps);
    check_plain_fields(reference, exact, *port,
                       fmt::format("lid cavity 16^3 BGK after {} steps", steps));
    std::printf("  (%.2f s)\n", seconds_since(start));
}

/// The port streams in place without free surface, as the reference does; with two buffers
/// (SimulationOptions::two_buffers) it pulls. The two must give the same values bit for bit on
/// every streaming path (tests/support/streaming_cases.h), odd step counts included.
TEST(LbmCrossval, InPlaceEqualsTwoBuffersBitForBit) {
    lbm::SimulationOptions pull_options;
    pull_options.two_buffers = true;
    for (const test::StreamingCase& c : test::streaming_cases()) {
        gpu::ClSimulation in_place(c.scene, lbm::SimulationOptions{}), pull(c.scene, pull_options);
        ASSERT_TRUE(in_place.in_place()) << c.name;
        ASSERT_FALSE(pull.in_place()) << c.name;
        test::expect_same_run(in_place, pull, "OpenCL " + c.name);
    }
}

/// With a free surface the port streams in place too: an interface pass before each sweep
/// exchanges the mass and rebuilds what streams in from gas, and gas cells take what droplets
/// hand them, while the previous state is still there. The run must be the port's own run with
/// two buffers bit for bit (tests/support/streaming_cases.h; float drift bound 2.4e-6).
TEST(LbmCrossval, FreeSurfaceInPlaceEqualsTwoBuffersBitForBit) {
    lbm::SimulationOptions pull_options;
    pull_options.two_buffers = true;
    for (const test::StreamingCase& c : test::free_surface_cases()) {
        gpu::ClSimulation in_place(c.scene, lbm::SimulationOptions{}), pull(c.scene, pull_options);
        test::expect_same_free_surface_run(in_place, pull, "OpenCL " + c.name, 2.4e-6, [] {});
    }
}

}  // namespace
}  // namespace lbmtrace
