// Force-driven Poiseuille flow between two halfway bounce-back walls: the steady profile against
// u(y) = g / (2 nu) y (H - y), and the order of convergence of the error over three channel
// widths.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "reference/lbm/simulation.h"
#include "tests/support/scenes.h"
#include "tests/validation/validation_support.h"

namespace lbmtrace {
namespace {

constexpr double u_max_target = 0.02;  ///< centre-line velocity, lattice units
constexpr int check_interval = 500;
constexpr double steady_tolerance = 1e-10;
/// For the default-magic comparison: tight enough that what is left is rounding.
constexpr double tight_tolerance = 1e-14;

struct PoiseuilleRun {
    double error = 0.0;  ///< relative L2 error of u_x against the analytic profile
    double u_max = 0.0;  ///< largest simulated u_x
    test::SteadyState steady;
};

/// A channel of `h` cells across y (walls on the y faces, x and z periodic), driven along x by a
/// body force scaled so that the analytic centre-line velocity is u_max_target.
PoiseuilleRun run_poiseuille(int h, CollisionModel model, double tau, double magic,
                             double tolerance = steady_tolerance) {
    Scene scene = test::box_scene(1, h, 1, BoundaryType::periodic);
    test::set_axis(scene, 1, BoundaryType::wall);
    scene.physics.collision = model;
    scene.physics.tau = tau;
    scene.physics.trt_magic = magic;
    const double nu = (tau - 0.5) / 3.0;
    const double g = 8.0 * nu * u_max_target / (double(h) * h);
    scene.physics.gravity = {g, 0.0, 0.0};

    lbm::Simulation<double> sim(scene);
    const auto profile = [&] {
        std::vector<double> u(h);
        for (int j = 0; j < h; ++j) u[j] = sim.velocity(0, j, 0).x;
        return u;
    };
    PoiseuilleRun run;
    // The slowest mode decays as exp(-nu pi^2 t / h^2): 1e-10 takes about 2.3 h^2 / nu steps,
    // 1e-14 about 3.3 h^2 / nu.
    const std::int64_t cap = std::int64_t(20.0 * h * h / nu) + 10 * check_interval;
    run.steady = test::run_to_steady_state(sim, profile, check_interval, tolerance, cap);

    std::vector<double> exact(h);
    for (int j = 0; j < h; ++j) {
        const double y = j + 0.5;
        exact[j] = g / (2.0 * nu) * y * (h - y);
    }
    const std::vector<double> u = profile();
    run.error = test::relative_l2(u, exact);
    for (double v : u) run.u_max = std::max(run.u_max, v);
    return run;
}

TEST(Poiseuille, TrtProfileMatchesTheParabolaAt32Cells) {
    const test::Stopwatch clock;
    const double tau = 0.8;
    // Measured 2026-12-16 (Release, this machine kind): 1.461e-10, the steady-state tolerance
    // (1e-10) left in the profile; the bound is 10x that (it was 1e-2).
    constexpr double bound = 1.4e-9;
    const PoiseuilleRun run = run_poiseuille(32, CollisionModel::trt, tau, 3.0 / 16.0);
    std::printf(
        "Poiseuille TRT (magic 3/16) H=32 tau=%.2f: u_max %.4f, steady after %lld steps "
        "(change %.1e), relative L2 error %.3e (bound %.1e); magic 3/16 makes the bounce-back "
        "Poiseuille solution exact, so this is rounding plus the steady-state tolerance\n",
        tau, run.u_max, static_cast<long long>(run.steady.steps), run.steady.change, run.error,
        bound);
    EXPECT_TRUE(run.steady.converged);
    EXPECT_LE(run.error, bound);
    std::printf("  (%.2f s)\n", clock.seconds());
}

TEST(Poiseuille, ErrorConvergesAtSecondOrder) {
    // With TRT at magic 3/16 the halfway bounce-back wall sits exactly half way for Poiseuille
    // flow (Ginzburg & d'Humieres 2003), so the error is at rounding level for every H and an
    // order measured from it is noise. At magic 1/4 the wall slips by a fixed fraction of a cell,
    // a velocity offset that is a constant in lattice units: relative to u_max (held fixed) it
    // falls as 1/H^2, the second-order error this test measures.
    const test::Stopwatch clock;
    const double tau = 0.8, magic = 0.25;
    const int widths[3] = {8, 16, 32};
    double errors[3];
    for (int k = 0; k < 3; ++k) {
        const PoiseuilleRun run = run_poiseuille(widths[k], CollisionModel::trt, tau, magic);
        errors[k] = run.error;
        std::printf(
            "Poiseuille TRT (magic 1/4) H=%2d tau=%.2f: u_max %.4f, %lld steps, "
            "relative L2 error %.3e\n",
            widths[k], tau, run.u_max, static_cast<long long>(run.steady.steps), run.error);
        EXPECT_TRUE(run.steady.converged) << "H = " << widths[k];
    }
    std::vector<double> log_h, log_e;
    for (int k = 0; k < 3; ++k) {
        log_h.push_back(std::log(double(widths[k])));
        log_e.push_back(std::log(errors[k]));
    }
    const double order = -test::fit_line(log_h, log_e).second;
    const double order_coarse = std::log2(errors[0] / errors[1]);
    const double order_fine = std::log2(errors[1] / errors[2]);
    // Measured 2026-12-16: order 1.999923 (|order - 2| 7.65e-5); the bound on
    // |order - 2| is 10x that (it was order >= 1.8).
    constexpr double order_bound = 7.6e-4;
    std::printf(
        "Poiseuille observed order (TRT magic 1/4, H = 8, 16, 32): %.6f (pairwise %.6f, %.6f), "
        "|order - 2| %.2e (bound %.1e); measured at magic 1/4 because magic 3/16 is exact for "
        "Poiseuille\n",
        order, order_coarse, order_fine, std::abs(order - 2.0), order_bound);
    EXPECT_LE(std::abs(order - 2.0), order_bound);

    // The default magic for comparison, run to a steady state within 1e-14: no resolution
    // dependence, rounding level. Measured 2026-12-16: 9.4e-15, 6.7e-14, 2.5e-13 at H = 8, 16,
    // 32 (double rounding over 3000 to 32000 steps); bounds 10x those.
    const double rounding_bounds[3] = {9.3e-14, 6.6e-13, 2.4e-12};
    for (int k = 0; k < 3; ++k) {
        const int h = widths[k];
        const PoiseuilleRun run =
            run_poiseuille(h, CollisionModel::trt, tau, 3.0 / 16.0, tight_tolerance);
        std::printf(
            "Poiseuille TRT (magic 3/16) H=%2d: %lld steps (change %.1e), relative L2 "
            "error %.3e (bound %.1e, rounding level)\n",
            h, static_cast<long long>(run.steady.steps), run.steady.change, run.error,
            rounding_bounds[k]);
        EXPECT_TRUE(run.steady.converged) << "H = " << h;
        EXPECT_LE(run.error, rounding_bounds[k]) << "H = " << h;
    }
    std::printf("  (%.2f s)\n", clock.seconds());
}

}  // namespace
}  // namespace lbmtrace
