// Lid-driven cavity at Re = 100, quasi-2D (one cell in z, periodic): u_x / U along the vertical
// centre line against Ghia, Ghia & Shin (1982), Table I.
//
// Measured (BGK, U = 0.1, steady within 1e-8): max deviation 0.0091 at N = 32, 0.0061 at N = 64,
// 0.0053 at N = 128; at N = 64 with U = 0.05 0.0055, with TRT 0.0054. What is left at N = 128
// (+0.005 near y = 0.85, -0.003 at y = 0.5, a lone +0.0014 at y = 0.0703) hardly changes with
// the grid (N = 64 -> 128), the Mach number (U = 0.1 -> 0.05) or the collision model, so it is
// most likely the accuracy of Ghia's 129 x 129 solution rather than the LBM's. N = 64 keeps the
// test at a couple of seconds with the bound at three times the gap.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "reference/lbm/simulation.h"
#include "tests/support/scenes.h"
#include "tests/validation/validation_support.h"
#include "tools/lbmtrace/validation_data.h"

namespace lbmtrace {
namespace {

using validation_data::ghia_u;
using validation_data::ghia_y;

constexpr int cells = 64;
constexpr double lid_speed = 0.1;
constexpr double reynolds = 100.0;
constexpr int check_interval = 500;
constexpr double steady_tolerance = 1e-8;  ///< relative change of (u_x, u_y) over 500 steps
constexpr std::int64_t max_steps = 200000;

TEST(LidCavity, CentrelineMatchesGhiaAtRe100) {
    const test::Stopwatch clock;
    const int n = cells;
    Scene scene = test::box_scene(n, n, 1, BoundaryType::wall);
    test::set_axis(scene, 2, BoundaryType::periodic);
    scene.faces[3].type = BoundaryType::moving_wall;  // y+
    scene.faces[3].velocity = {lid_speed, 0.0, 0.0};
    scene.physics.collision = CollisionModel::bgk;
    const double nu = lid_speed * n / reynolds;
    scene.physics.tau = 3.0 * nu + 0.5;

    lbm::Simulation<double> sim(scene);
    const auto field = [&] {
        std::vector<double> u;
        u.reserve(2 * n * n);
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                const glm::dvec3 v = sim.velocity(x, y, 0);
                u.push_back(v.x);
                u.push_back(v.y);
            }
        return u;
    };
    const test::SteadyState steady =
        test::run_to_steady_state(sim, field, check_interval, steady_tolerance, max_steps);

    // u_x / U on x = n/2 (between columns n/2 - 1 and n/2) at the cell centres y = (j + 1/2) / n,
    // with the walls' values at y = 0 (rest) and y = 1 (the lid).
    std::vector<double> centre;
    for (int j = 0; j < n; ++j)
        centre.push_back(0.5 * (sim.velocity(n / 2 - 1, j, 0).x + sim.velocity(n / 2, j, 0).x) /
                         lid_speed);
    const auto interpolate = [&](double y) { return validation_data::centre_line_at(centre, y); };

    std::printf(
        "lid cavity Re=%.0f N=%d BGK tau=%.4f U=%.2f: %lld steps to steady state "
        "(relative change %.1e over %d steps)\n",
        reynolds, n, scene.physics.tau, lid_speed, static_cast<long long>(steady.steps),
        steady.change, check_interval);
    std::printf("      y     u_lbm    u_ghia     diff\n");
    double max_deviation = 0.0;
    for (std::size_t p = 0; p < ghia_y.size(); ++p) {
        const double u = interpolate(ghia_y[p]);
        const double d = u - ghia_u[p];
        max_deviation = std::max(max_deviation, std::abs(d));
        std::printf("  %.4f  %8.5f  %8.5f  %+8.5f\n", ghia_y[p], u, ghia_u[p], d);
    }
    std::printf("lid cavity max |u_lbm - u_ghia| / U = %.4f (bound 0.02)  (%.2f s)\n",
                max_deviation, clock.seconds());
    EXPECT_TRUE(steady.converged);
    EXPECT_LE(max_deviation, 0.02);
}

}  // namespace
}  // namespace lbmtrace
