// An enclosed bubble under gravity: with the bubble pressure model it rises through the liquid,
// growing a little as the pressure around it falls, and does not collapse.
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
    std::printf(
        "gas_bubble, %d steps: centroid %.2f -> %.2f (rise %.2f cells, bound "
        ">= 5), gas cells %.0f -> %.0f (%+.1f%%, bound -25%%..+50%%), mass drift %.2e\n",
        steps, start.centroid_y, later.centroid_y, rise, start.cells, later.cells, 100 * growth,
        sim.stats().mass_drift);
    EXPECT_GE(rise, 8.0);
    EXPECT_GT(growth, -0.25);
    EXPECT_LT(growth, 0.5);
    EXPECT_LT(std::abs(sim.stats().mass_drift), 1e-5);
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
    std::printf("gas_bubble, constant gas pressure: gas cells %.0f -> %.0f\n", start.cells,
                later.cells);
    EXPECT_LT(later.cells, 0.75 * start.cells);
}

}  // namespace
}  // namespace lbmtrace
