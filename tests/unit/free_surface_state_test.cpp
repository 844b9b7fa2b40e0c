// What the reference's free-surface state holds between two steps: the next flags equal the
// flags (no row of them is open, lbm::NextFlags, and no conversion mark they carry within a
// step is left in the flags), and the sparse density is
// held by exactly the interior interface cells (lbm::RowValues: the sweep and the conversion
// keep it so; a checkpoint restores it from the flags). A mark left behind would be read as a
// neighbour's by a later step's conversion, in a row that was not marked again.
#include <cstdint>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "common/scene.h"
#include "reference/lbm/simulation.h"

namespace lbmtrace {
namespace {

TEST(FreeSurfaceState, NextFlagsEqualFlagsBetweenSteps) {
    const Scene scene =
        rescale(load_scene(LBMTRACE_SOURCE_DIR "/golden/drop_splash/scene.json"), 24);
    lbm::Simulation<float> sim(scene);
    ASSERT_TRUE(sim.free_surface());
    std::int64_t worst = 0, interface = 0, held = 0, density_off = 0;
    int worst_step = -1;
    for (int step = 1; step <= 200; ++step) {
        sim.step();
        const lbm::LatticeState<float>& s = sim.state();
        // No row's next flags open (every cell's next flags are then its flags), and no
        // conversion mark (bits 5-6, free_surface.cpp) carried into the flags.
        std::int64_t differing = s.next_flags.is_open() ? std::int64_t(s.flags.size()) : 0;
        for (const std::uint8_t f : s.flags) differing += (f & 0x60) != 0;
        if (differing > worst) {
            worst = differing;
            worst_step = step;
        }
        const lbm::SimulationStats stats = sim.stats();
        interface += stats.interface;  // the run must have a surface
        held += std::int64_t(s.excess.entries());
        // Density entries: one per interior interface cell, in x order, nothing else.
        const GridShape& g = s.shape;
        for (int z = 0; z < g.nz; ++z)
            for (int y = 0; y < g.ny; ++y) {
                std::vector<bool> entry(std::size_t(g.nx), false);
                int last = -1;
                for (const auto& h : s.rho.row(y, z)) {
                    const bool in_order = h.x > last && h.x < g.nx;
                    density_off += !in_order || !(h.value > 0.0f);  // order, and a density
                    if (!in_order) continue;
                    last = h.x;
                    entry[std::size_t(h.x)] = true;
                }
                for (int x = 0; x < g.nx; ++x)
                    density_off +=
                        entry[std::size_t(x)] !=
                        ((s.flags[g.index(x, y, z)] & lbm::cell_type_mask) == lbm::cell_interface);
            }
    }
    std::printf(
        "  200 steps of drop_splash 24^3: cells whose next flags differ from their flags "
        "(rows left open, marks left in the flags) between steps: worst %lld (step %d; bound 0); "
        "interface cells summed %lld, excess "
        "entries summed %lld; density entries out of place or missing, summed %lld (bound 0)\n",
        static_cast<long long>(worst), worst_step, static_cast<long long>(interface),
        static_cast<long long>(held), static_cast<long long>(density_off));
    EXPECT_EQ(worst, 0);
    EXPECT_EQ(density_off, 0);
    EXPECT_GT(interface, 0);
}

}  // namespace
}  // namespace lbmtrace
