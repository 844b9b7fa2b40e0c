// A pool at rest under gravity, started from the hydrostatic density profile: the liquid must
// stay at rest (max |u| over steps 1801-2000 within 10x what each case measured) and its
// surface flat (the per-column liquid height sum_y fill the same in every column to one ulp of
// the height, and no cell changes type). 32 x 32 x 4 cells, x and z periodic, walls at the
// bottom and top.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include <fmt/format.h>

#include <gtest/gtest.h>

#include "common/cell_flags.h"
#include "reference/lbm/simulation.h"
#include "tests/support/scenes.h"

namespace lbmtrace {
namespace {

constexpr int nx = 32, ny = 32, nz = 4;
constexpr int steps = 2000;
constexpr int window = 200;

/// 32 x 32 x 4 cells, x and z periodic, walls at y = 0 and y = 32, liquid below `surface`.
Scene pool_scene(double surface, double gravity, CollisionModel collision, double tau) {
    Scene s = test::box_scene(nx, ny, nz, BoundaryType::periodic, surface);
    s.name = "pool_at_rest";
    test::set_axis(s, 1, BoundaryType::wall);
    s.physics.gravity = {0.0, -gravity, 0.0};
    s.physics.collision = collision;
    s.physics.tau = tau;
    return s;
}

/// Liquid height sum_y fill of every (x, z) column.
template <class T>
std::vector<double> column_heights(const lbm::Simulation<T>& sim) {
    std::vector<double> h;
    for (int z = 0; z < nz; ++z)
        for (int x = 0; x < nx; ++x) {
            double sum = 0;
            for (int y = 0; y < ny; ++y) sum += sim.fill(x, y, z);
            h.push_back(sum);
        }
    return h;
}

template <class T>
std::vector<std::uint8_t> cell_types(const lbm::Simulation<T>& sim) {
    std::vector<std::uint8_t> types;
    for (int z = 0; z < nz; ++z)
        for (int y = 0; y < ny; ++y)
            for (int x = 0; x < nx; ++x) types.push_back(sim.cell_type(x, y, z));
    return types;
}

struct PoolCase {
    const char* name;
    double surface;  ///< y of the liquid surface
    double gravity;  ///< |g|
    CollisionModel collision;
    double tau;
    /// On max |u| over the last `window` steps: 10x what this case measured (Release,
    /// 2026-12-16; the residual sound of the initial state, not rounding: it is the same size in
    /// double and float). The bound was 1e-4 for every case.
    double max_speed_bound;
};

template <class T>
void run_pool(const PoolCase& c) {
    const auto start = std::chrono::steady_clock::now();
    lbm::Simulation<T> sim(pool_scene(c.surface, c.gravity, c.collision, c.tau));
    ASSERT_TRUE(sim.free_surface());
    ASSERT_TRUE(sim.with_force());
    const std::vector<std::uint8_t> types0 = cell_types(sim);
    const std::vector<double> heights0 = column_heights(sim);
    // max |u| is taken as the largest value over the last `window` steps: a single sample can
    // fall on a node of a standing (acoustic) wave and miss it; the window covers more than one
    // period of the slowest vertical mode (4 * 16.5 / c_s = 114 steps).
    double peak_speed = 0, late_speed = 0;
    std::string history;  // max |u| every 250 steps: the settling of the initial state
    for (int done = 1; done <= steps; ++done) {
        sim.step();
        if (done % 10 != 0 && done <= steps - window) continue;
        const double speed = sim.stats().max_velocity;
        peak_speed = std::max(peak_speed, speed);
        if (done > steps - window) late_speed = std::max(late_speed, speed);
        if (done % 250 == 0) history += fmt::format(" {:.1e}", speed);
    }
    const lbm::SimulationStats st = sim.stats();
    const std::vector<double> heights = column_heights(sim);
    const auto [lo, hi] = std::minmax_element(heights.begin(), heights.end());
    const double spread = *hi - *lo;
    double mean = 0, mean0 = 0;
    for (double h : heights) mean += h / double(heights.size());
    for (double h : heights0) mean0 += h / double(heights0.size());
    const std::vector<std::uint8_t> types = cell_types(sim);
    std::int64_t changed = 0;
    for (std::size_t i = 0; i < types.size(); ++i) changed += types[i] != types0[i];
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    // Every column holds the same liquid, so the heights are equal to rounding: the bound is
    // one ulp of the height (16 cells) in T, 16 epsilon; measured 0 in every case.
    const double height_spread_bound = 16.0 * std::numeric_limits<T>::epsilon();
    const double max_speed_bound = c.max_speed_bound;

    std::printf(
        "pool %-28s %-6s |g| %.1e tau %.3f: max|u| over steps %d-%d = %.3e (bound %.1e; "
        "at step %d %.3e, peak over the run %.3e), column height spread = %.3e cells (bound "
        "%.1e), mean height %.6f -> %.6f, cells changed type = %lld (bound 0), mass drift %.2e, "
        "%.2f s\n  max|u| every 250 steps:%s\n",
        c.name, sizeof(T) == 4 ? "float" : "double", c.gravity, c.tau, steps - window + 1, steps,
        late_speed, max_speed_bound, steps, st.max_velocity, peak_speed, spread,
        height_spread_bound, mean0, mean, static_cast<long long>(changed), st.mass_drift, seconds,
        history.c_str());
    EXPECT_LE(late_speed, max_speed_bound) << c.name;
    EXPECT_LE(spread, height_spread_bound) << c.name;
    EXPECT_EQ(changed, 0) << c.name;
}

// Surface on a cell face (y = 16): cells y <= 15 are full, the top row y = 15 becomes interface
// cells of fill 1 (they touch gas), row 16 is gas. This is the pool of the issue.
TEST(PoolAtRest, SurfaceOnACellFaceStaysFlatAndAtRest) {
    run_pool<double>(
        {"surface on a face (y = 16)", 16.0, 3e-4, CollisionModel::trt, 0.6, 4.1e-7});  // 4.18e-8
}

TEST(PoolAtRest, SurfaceOnACellFaceStrongGravityBgkFloat) {
    run_pool<float>(
        {"surface on a face (y = 16)", 16.0, 5e-4, CollisionModel::bgk, 1.0, 3.0e-7});  // 3.03e-8
}

TEST(PoolAtRest, SurfaceOnACellFaceWeakGravitySmagorinskyFloat) {
    run_pool<float>({"surface on a face (y = 16)", 16.0, 1e-4, CollisionModel::smagorinsky, 0.55,
                     8.0e-8});  // 8.01e-9
}

// Surface through the cell centres of row y = 16 (y = 16.5): that row is interface with fill 0.5.
// The solver's resting state has rho = exp(3 |g| (y_top - y)) with y_top the top face of the
// interface row (y = 17), whatever the row's fill: the gas pressure acts half a link above the
// interface cell. A profile measured from the fill height (y = 16 + fill) is 3 |g| (1 - fill)
// short in rho in every liquid cell, which starts a vertical standing sound wave of amplitude
// about c_s 3 |g| (1 - fill) that only bulk viscosity damps. (Measured: with the liquid set to
// the solver's profile, max |u| stays below 1e-7 for fills 0.25, 0.5 and 0.9.)
TEST(PoolAtRest, SurfaceThroughCellCentresStaysFlatAndAtRest) {
    run_pool<double>({"surface at centres (y = 16.5)", 16.5, 3e-4, CollisionModel::trt, 0.6,
                      4.4e-7});  // 4.47e-8
}

}  // namespace
}  // namespace lbmtrace
