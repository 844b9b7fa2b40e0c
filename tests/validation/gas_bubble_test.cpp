// An enclosed bubble under gravity: with the bubble pressure model it rises through the liquid,
// growing a little as the pressure around it falls, and does not collapse.
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "common/scene.h"
#include "common/cell_flags.h"
#include "reference/lbm/simulation.h"

namespace lbmtrace {
namespace {

struct BubbleState {
    double cells = 0;       ///< gas cells below the pool's surface layer
    double centroid_y = 0;  ///< their mean height
};

BubbleState measure(const lbm::Simulation<float>& sim, double below_y) {
    BubbleState b;
    const GridShape& s = sim.shape();
    for (int z = 0; z < s.nz; ++z)
        for (int y = 0; y + 0.5 < below_y; ++y)
            for (int x = 0; x < s.nx; ++x)
                if (sim.fill(x, y, z) < 0.5) {
                    b.cells += 1;
                    b.centroid_y += y + 0.5;
                }
    if (b.cells > 0) b.centroid_y /= b.cells;
    return b;
}

TEST(GasBubble, RisesWithoutCollapsing) {
    const Scene scene = load_scene(LBMTRACE_SOURCE_DIR "/golden/gas_bubble/scene.json");
    const double surface = scene.liquid.at(0).max.y;
    lbm::Simulation<float> sim(scene);
    ASSERT_TRUE(sim.plan().bubbles);
    const BubbleState start = measure(sim, surface - 4);
    const int steps = 600;
    sim.advance(steps);
    const BubbleState later = measure(sim, surface - 4);
    const double rise = later.centroid_y - start.centroid_y;
    const double growth = later.cells / start.cells - 1.0;
    const double drift = sim.stats().mass_drift;
    // Measured 2026-12-16 (Release): rise 14.10 cells, gas cells 2176 -> 2216 (+1.8%), mass
    // drift 2.69e-7. Bounds: the rise at least 90% of the measured (it was >= 8, printed as
    // >= 5), |growth| within 10x the measured (it was -25%..+50%), |drift| within 10x the
    // measured (it was 1e-5).
    constexpr double rise_bound = 12.7, growth_bound = 0.18, drift_bound = 2.6e-6;
    std::printf(
        "gas_bubble, %d steps: centroid %.2f -> %.2f (rise %.2f cells, bound >= %.1f), gas "
        "cells %.0f -> %.0f (%+.1f%%, bound +-%.0f%%), mass drift %.2e (bound %.1e)\n",
        steps, start.centroid_y, later.centroid_y, rise, rise_bound, start.cells, later.cells,
        100 * growth, 100 * growth_bound, drift, drift_bound);
    EXPECT_GE(rise, rise_bound);
    EXPECT_LE(std::abs(growth), growth_bound);
    EXPECT_LE(std::abs(drift), drift_bound);
}

TEST(GasBubble, ConstantGasPressureLetsTheBubbleCollapse) {
    // The contrast that justifies the model: with rho_G = 1 the bubble is far below the
    // pressure of the liquid around it and shrinks.
    Scene scene = rescale(load_scene(LBMTRACE_SOURCE_DIR "/golden/gas_bubble/scene.json"), 48);
    scene.physics.gas_pressure = GasPressureModel::constant;
    const double surface = scene.liquid.at(0).max.y;
    lbm::Simulation<float> sim(scene);
    ASSERT_FALSE(sim.plan().bubbles);
    const BubbleState start = measure(sim, surface - 4);
    sim.advance(scene.steps / 2);
    const BubbleState later = measure(sim, surface - 4);
    // Measured 2026-12-16: 912 -> 0, the bubble is gone by step 750; the bound was < 75% of
    // the start.
    std::printf("gas_bubble, constant gas pressure: gas cells %.0f -> %.0f (bound 0)\n",
                start.cells, later.cells);
    EXPECT_EQ(later.cells, 0.0);
}

}  // namespace
}  // namespace lbmtrace
