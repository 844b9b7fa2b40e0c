// Dam break: the surge front of a collapsing liquid column (width a, height 2a: Martin and
// Moyce's n^2 = 2) against their experiment, within 10% for T = t sqrt(2 g / a) up to 3.
//
// Experimental data: Martin and Moyce (1952), tools/lbmtrace/validation_data.h.
//
// The front is measured as the issue defines it: the largest x where the bottom liquid layer
// (y = 0) has fill >= 0.5, with the 0.5 crossing interpolated linearly between cell centres.
// The test also measures the leading edge of the liquid near the floor (the same crossing, the
// furthest over rows y = 0..2) and holds it to the same bound, because the first measure alone
// can be fooled by interface cells that lost every gas neighbour without filling (they stay
// partly filled under the liquid; the count is printed).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>

#include <gtest/gtest.h>

#include "common/cell_flags.h"
#include "common/scene.h"
#include "reference/lbm/simulation.h"
#include "tools/lbmtrace/validation_data.h"

namespace lbmtrace {
namespace {

using Point = validation_data::SurgePoint;
constexpr const auto& martin_moyce = validation_data::martin_moyce;
/// On |Z_lbm / Z_exp - 1|: measured 2026-12-16 (Release) up to 6.0% (bottom row) and 7.1%
/// (leading edge); within 2x of those.
constexpr double bound = 0.10;
/// On |mass drift| at T = 3, in double: 10x the -5.9e-16 measured 2026-12-16 (it was 1e-10).
constexpr double drift_bound = 5.8e-15;
constexpr double T_end = 3.0;

/// The 0.5 crossing of fill along x in row (y, z), from the last cell with fill >= 0.5; 0 when
/// the row holds no such cell.
double crossing(const lbm::Simulation<double>& sim, int y, int z) {
    const int nx = sim.shape().nx;
    int last = -1;
    for (int x = 0; x < nx; ++x)
        if (sim.fill(x, y, z) >= 0.5) last = x;
    if (last < 0) return 0.0;
    double front = last + 0.5;
    if (last + 1 < nx) {
        const double f0 = sim.fill(last, y, z), f1 = sim.fill(last + 1, y, z);
        front += (f0 - 0.5) / (f0 - f1);
    }
    return front;
}

/// Height of the liquid in column x: the 0.5 crossing of fill upwards from the highest cell
/// with fill >= 0.5; and in `top`, the highest cell holding any liquid at all (fill > 0.01).
double column_height(const lbm::Simulation<double>& sim, int x, double& top) {
    const int ny = sim.shape().ny;
    int last = -1;
    top = 0.0;
    for (int y = 0; y < ny; ++y) {
        if (sim.fill(x, y, 0) >= 0.5) last = y;
        if (sim.fill(x, y, 0) > 0.01) top = y + 0.5;
    }
    if (last < 0) return 0.0;
    double height = last + 0.5;
    if (last + 1 < ny) {
        const double f0 = sim.fill(x, last, 0), f1 = sim.fill(x, last + 1, 0);
        height += (f0 - 0.5) / (f0 - f1);
    }
    return height;
}

/// Interface cells none of whose neighbours in the x-y plane is gas.
std::int64_t interface_without_gas(const lbm::Simulation<double>& sim) {
    const int nx = sim.shape().nx, ny = sim.shape().ny;
    std::int64_t count = 0;
    for (int y = 0; y < ny; ++y)
        for (int x = 0; x < nx; ++x) {
            if (sim.cell_type(x, y, 0) != lbm::cell_interface) continue;
            bool gas = false;
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    const int u = x + dx, v = y + dy;
                    if (u < 0 || v < 0 || u >= nx || v >= ny) continue;
                    gas |= sim.cell_type(u, v, 0) == lbm::cell_gas;
                }
            count += !gas;
        }
    return count;
}

TEST(DamBreak, SurgeFrontFollowsMartinMoyce) {
    const Scene scene = load_scene(LBMTRACE_SOURCE_DIR "/golden/dam_break/scene.json");
    // The column: one box from the x- wall, twice as high as wide, quasi-2D along z.
    ASSERT_EQ(scene.liquid.size(), 1u);
    const Shape& column = scene.liquid[0];
    ASSERT_EQ(column.kind, Shape::Kind::box);
    ASSERT_EQ(column.min.x, 0.0);
    ASSERT_EQ(column.min.y, 0.0);
    const double a = column.max.x;
    ASSERT_DOUBLE_EQ(column.max.y, 2.0 * a) << "n^2 = 2 needs height 2a";
    ASSERT_EQ(scene.cells.z, 1);
    ASSERT_TRUE(scene.periodic(2));
    ASSERT_EQ(scene.physics.gravity.x, 0.0);
    ASSERT_EQ(scene.physics.gravity.z, 0.0);
    const double g = -scene.physics.gravity.y;
    ASSERT_GT(g, 0.0);
    const double T_per_step = std::sqrt(2.0 * g / a);
    const int steps = int(std::ceil(T_end / T_per_step));
    ASSERT_GE(scene.cells.x, int(std::ceil(a * (martin_moyce[3].Z * 1.2))))
        << "the domain must be long enough for the front";

    const auto start = std::chrono::steady_clock::now();
    lbm::Simulation<double> sim(scene);
    struct Sample {
        double Z = 0, edge = 0;
        int step = 0;
    };
    Sample at[std::size(martin_moyce)];
    double prev_T = 0, prev_Z = 1, prev_edge = 1;
    std::size_t next = 0;
    std::int64_t worst_stuck = 0;
    for (int step = 1; step <= steps; ++step) {
        sim.step();
        const double T = step * T_per_step;
        const double Z = crossing(sim, 0, 0) / a;
        double edge = 0;
        for (int y = 0; y < 3; ++y) edge = std::max(edge, crossing(sim, y, 0) / a);
        while (next < std::size(martin_moyce) && T >= martin_moyce[next].T) {
            const double w = (martin_moyce[next].T - prev_T) / (T - prev_T);
            at[next] = {prev_Z + w * (Z - prev_Z), prev_edge + w * (edge - prev_edge), step};
            ++next;
        }
        if (step % 50 == 0) worst_stuck = std::max(worst_stuck, interface_without_gas(sim));
        prev_T = T, prev_Z = Z, prev_edge = edge;
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ASSERT_EQ(next, std::size(martin_moyce));

    const lbm::SimulationStats st = sim.stats();
    std::printf(
        "dam break %s: %d x %d x %d cells, a = %g cells, |g| = %g, tau = %g, %s (C_s %g); %d "
        "steps to T = %.2f, %.2f s, mass drift %.2e (bound %.1e), max|u| %.3f, interface cells "
        "without a gas neighbour: up to %lld\n",
        scene.name.c_str(), scene.cells.x, scene.cells.y, scene.cells.z, a, g, scene.physics.tau,
        collision_name(scene.physics.collision), scene.physics.smagorinsky_constant, steps,
        steps * T_per_step, seconds, st.mass_drift, drift_bound, st.max_velocity,
        static_cast<long long>(worst_stuck));
    std::printf("  %6s %6s %8s %8s %9s %10s %9s (bound %.0f%%)\n", "T", "step", "Z_exp", "Z_lbm",
                "rel.err", "Z_edge", "rel.err", 100 * bound);
    for (std::size_t k = 0; k < std::size(martin_moyce); ++k) {
        const Point& p = martin_moyce[k];
        const double err = at[k].Z / p.Z - 1.0, err_edge = at[k].edge / p.Z - 1.0;
        std::printf("  %6.3f %6d %8.3f %8.3f %+8.1f%% %10.3f %+8.1f%%\n", p.T, at[k].step, p.Z,
                    at[k].Z, 100 * err, at[k].edge, 100 * err_edge);
        EXPECT_LE(std::abs(err), bound) << "T = " << p.T;
        EXPECT_LE(std::abs(err_edge), bound) << "leading edge, T = " << p.T;
    }
    EXPECT_LE(std::abs(st.mass_drift), drift_bound);

    // The film on the wall comes down. Before every liquid cell felt gravity, half-filled
    // interface cells stayed at the column's first height (2a). What stays now is the no-slip
    // wall's boundary layer, one cell thick (sqrt(nu t) = 1.8 cells at this Reynolds number of
    // 360), sinking at its viscous speed: bounds 2a - 4 on its 0.5 level and 2a - 2 on its
    // highest liquid at T = 3. The height a/2 from the wall is printed beside it.
    double wall_top = 0, inner_top = 0;
    const double wall = column_height(sim, 0, wall_top);
    const double inner = column_height(sim, int(a / 2), inner_top);
    std::printf(
        "  at T = %.2f: the wall's liquid 0.5 level %.2f (bound %.0f), highest liquid "
        "%.2f (bound %.0f); at x = a/2 the height is %.2f; the column started at %.0f\n",
        steps * T_per_step, wall, 2 * a - 4, wall_top, 2 * a - 2, inner, 2 * a);
    EXPECT_LE(wall, 2 * a - 4);
    EXPECT_LE(wall_top, 2 * a - 2);
}

}  // namespace
}  // namespace lbmtrace
