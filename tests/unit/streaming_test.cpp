// Streaming on tiny grids: a perturbation of one distribution lands where the lattice sends it,
// across periodic faces, and comes back from walls (halfway bounce-back); in-place streaming
// gives pull streaming's state bit for bit.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "common/cell_flags.h"
#include "common/lattice.h"
#include "reference/lbm/simulation.h"
#include "tests/support/free_surface_features.h"
#include "tests/support/scenes.h"
#include "tests/support/streaming_cases.h"

namespace lbmtrace {
namespace {

using lbm::is_liquid;
using lbm::Simulation;
using lbm::SimulationOptions;

constexpr double delta = 1e-3;

/// Density after one step minus the uniform density, for all cells.
double density_excess(const Simulation<double>& sim, int x, int y, int z) {
    return sim.density(x, y, z) - 1.0;
}

TEST(Streaming, PeriodicWrapSendsEveryDirectionAcrossTheFaces) {
    for (int i = 1; i < d3q19::q; ++i) {
        Simulation<double> sim(test::box_scene(4, 4, 4, BoundaryType::periodic));
        // A corner cell: every direction leaves the domain through one, two or three faces.
        const int cx = d3q19::e[i][0] >= 0 ? 3 : 0, cy = d3q19::e[i][1] >= 0 ? 3 : 0,
                  cz = d3q19::e[i][2] >= 0 ? 3 : 0;
        sim.set_distribution(i, cx, cy, cz, sim.distribution(i, cx, cy, cz) + delta);
        sim.step();
        const int tx = (cx + d3q19::e[i][0] + 4) % 4, ty = (cy + d3q19::e[i][1] + 4) % 4,
                  tz = (cz + d3q19::e[i][2] + 4) % 4;
        for (int z = 0; z < 4; ++z)
            for (int y = 0; y < 4; ++y)
                for (int x = 0; x < 4; ++x) {
                    const double expected = (x == tx && y == ty && z == tz) ? delta : 0.0;
                    EXPECT_NEAR(density_excess(sim, x, y, z), expected, 1e-14)
                        << "direction " << i << " cell " << x << "," << y << "," << z;
                }
    }
}

TEST(Streaming, WallsBounceBackIntoTheSameCell) {
    for (int i = 1; i < d3q19::q; ++i) {
        Simulation<double> sim(test::box_scene(3, 3, 3, BoundaryType::wall));
        // The centre cell touches no wall; a corner cell in direction i sends it into a wall.
        const int cx = d3q19::e[i][0] > 0 ? 2 : 0, cy = d3q19::e[i][1] > 0 ? 2 : 0,
                  cz = d3q19::e[i][2] > 0 ? 2 : 0;
        const double before = sim.distribution(i, cx, cy, cz);
        sim.set_distribution(i, cx, cy, cz, before + delta);
        const glm::dvec3 u0 = sim.velocity(cx, cy, cz);
        sim.step();
        EXPECT_NEAR(density_excess(sim, cx, cy, cz), delta, 1e-14) << "direction " << i;
        // The perturbation came back reversed: momentum -delta e_i (relative to before).
        const glm::dvec3 u1 = sim.velocity(cx, cy, cz) * sim.density(cx, cy, cz);
        for (int a = 0; a < 3; ++a)
            EXPECT_NEAR(u1[a], -delta * d3q19::e[i][a], 1e-14) << "direction " << i;
        (void)u0;
    }
}

TEST(Streaming, MovingWallAddsMomentumAlongItsVelocity) {
    Scene scene = test::box_scene(3, 3, 3, BoundaryType::wall);
    scene.faces[3].type = BoundaryType::moving_wall;  // y+
    scene.faces[3].velocity = {0.1, 0.0, 0.0};
    Simulation<double> sim(scene);
    sim.step();
    // Cells under the lid gain x momentum 6 rho_0 u_w (w_(+-1,-1,0) e_x) summed: 6*2/36*0.1.
    const glm::dvec3 j = sim.velocity(1, 2, 1) * sim.density(1, 2, 1);
    std::printf("x momentum under the lid after one step: %.6g (expected %.6g)\n", j.x,
                6.0 * 2.0 / 36.0 * 0.1);
    EXPECT_NEAR(j.x, 6.0 * 2.0 / 36.0 * 0.1, 1e-14);
    EXPECT_NEAR(density_excess(sim, 1, 2, 1), 0.0, 1e-14);
    // Away from the lid nothing moved yet.
    EXPECT_NEAR(sim.velocity(1, 0, 1).x, 0.0, 1e-14);
}

TEST(Streaming, ClosedBoxConservesMassExactly) {
    Scene scene = test::box_scene(5, 6, 7, BoundaryType::wall);
    scene.physics.collision = CollisionModel::trt;
    scene.physics.tau = 0.7;
    Simulation<double> sim(scene);
    sim.set_distribution(7, 2, 3, 3, sim.distribution(7, 2, 3, 3) + 0.01);
    const double m0 = sim.stats().mass;
    sim.advance(200);
    const double drift = std::abs(sim.stats().mass - m0) / m0;
    std::printf("closed box, 200 steps: relative mass drift %.3g (bound 1e-12)\n", drift);
    EXPECT_LT(drift, 1e-12);
    EXPECT_FALSE(sim.free_surface());
}

/// Rows whose only liquid cell is their first or their last one (obstacles fill the rest) still
/// stream and collide: a sweep that skipped such a row would leave those cells' distributions
/// stale, which breaks the closed box's exact mass balance with two buffers.
TEST(Streaming, RowsWithLiquidOnlyAtTheirEndsStillStream) {
    constexpr int nx = 9, ny = 6, nz = 5;
    Scene scene = test::box_scene(nx, ny, nz, BoundaryType::wall);
    scene.physics.collision = CollisionModel::trt;
    scene.physics.tau = 0.7;
    Shape all_but_first, all_but_last;  // by cell centre: x >= 1 in row (y 2, z 3), x <= nx - 2
    all_but_first.min = glm::dvec3(1.0, 2.0, 3.0);
    all_but_first.max = glm::dvec3(nx + 1.0, 3.0, 4.0);
    all_but_last.min = glm::dvec3(-1.0, 4.0, 1.0);
    all_but_last.max = glm::dvec3(nx - 1.0, 5.0, 2.0);
    scene.obstacles = {all_but_first, all_but_last};
    for (const bool two_buffers : {false, true}) {
        SimulationOptions options;
        options.two_buffers = two_buffers;
        Simulation<double> sim(scene, options);
        ASSERT_TRUE(is_liquid(sim.state().flags[sim.state().shape.index(0, 2, 3)]));
        ASSERT_FALSE(is_liquid(sim.state().flags[sim.state().shape.index(1, 2, 3)]));
        ASSERT_TRUE(is_liquid(sim.state().flags[sim.state().shape.index(nx - 1, 4, 1)]));
        ASSERT_FALSE(is_liquid(sim.state().flags[sim.state().shape.index(nx - 2, 4, 1)]));
        // Unbalanced populations in the two lone cells, so a stale copy differs from a new one.
        sim.set_distribution(0, 2, 3, 3, sim.distribution(0, 2, 3, 3) + 0.01);
        sim.set_distribution(nx - 1, 4, 1, 5, sim.distribution(nx - 1, 4, 1, 5) + 0.02);
        const double m0 = sim.stats().mass;
        constexpr int steps = 41;
        sim.advance(steps);
        const double drift = std::abs(sim.stats().mass - m0) / m0;
        // Rounding adds about one ulp of the total a step, as a random walk: the floor is
        // sqrt(steps) eps, and the bound 10 times that. A stale cell moves it by about 1e-4.
        const double bound = 10 * std::sqrt(double(steps)) * std::numeric_limits<double>::epsilon();
        std::printf(
            "rows with liquid only at x = 0 and x = nx - 1 (%s), %d steps: relative mass "
            "drift %.3g (bound %.3g)\n",
            two_buffers ? "two buffers" : "in place", steps, drift, bound);
        EXPECT_LT(drift, bound);
    }
    // In place, a skipped row keeps its values where they are and the balance can hold, so the
    // two layouts are also held to each other there.
    SimulationOptions pull_options;
    pull_options.two_buffers = true;
    Simulation<double> in_place(scene), pull(scene, pull_options);
    test::expect_same_run(in_place, pull, "rows with liquid only at their ends");
}

template <class T>
void expect_in_place_equals_pull(const char* precision) {
    SimulationOptions pull_options;
    pull_options.two_buffers = true;
    for (const test::StreamingCase& c : test::streaming_cases()) {
        Simulation<T> in_place(c.scene), pull(c.scene, pull_options);
        ASSERT_TRUE(in_place.in_place()) << c.name;
        ASSERT_FALSE(pull.in_place()) << c.name;
        EXPECT_TRUE(in_place.state().distributions[1].empty()) << c.name;
        test::expect_same_run(in_place, pull, c.name + ", " + precision);
    }
}

TEST(Streaming, InPlaceEqualsPullBitForBitInDouble) {
    expect_in_place_equals_pull<double>("double");
}

TEST(Streaming, InPlaceEqualsPullBitForBitInFloat) {
    expect_in_place_equals_pull<float>("float");
}

/// In-place streaming with a free surface gives the two buffers' run bit for bit
/// (tests/support/streaming_cases.h); the droplet case must have run the droplet path.
template <class T>
void expect_free_surface_in_place_equals_pull(const char* precision) {
    SimulationOptions pull_options;
    pull_options.two_buffers = true;
    for (const test::StreamingCase& c : test::free_surface_cases()) {
        Simulation<T> in_place(c.scene), pull(c.scene, pull_options);
        EXPECT_TRUE(in_place.state().distributions[1].empty()) << c.name;
        std::int64_t droplet_runs = 0;
        // Bound from tests/validation/mass_conservation_test.cpp (see the helper).
        test::expect_same_free_surface_run(
            in_place, pull, c.name + ", " + precision, sizeof(T) == 8 ? 3.2e-14 : 2.4e-6,
            [&] { droplet_runs += !in_place.state().droplets.empty(); });
        std::printf("%s, %s: runs ending with droplet senders %lld of 7\n", c.name.c_str(),
                    precision, (long long)droplet_runs);
        if (c.name.starts_with("one-cell")) {
            EXPECT_GT(droplet_runs, 0) << c.name;
        }
    }
}

TEST(Streaming, FreeSurfaceInPlaceEqualsTwoBuffersBitForBitInFloat) {
    expect_free_surface_in_place_equals_pull<float>("float");
}

TEST(Streaming, FreeSurfaceInPlaceEqualsTwoBuffersBitForBitInDouble) {
    expect_free_surface_in_place_equals_pull<double>("double");
}

}  // namespace
}  // namespace lbmtrace
