// drop_splash is the paper's feature-rich case: the run must form a crown, detached droplets of
// one to three cells and trapped gas, the features a renderer has to get right.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "common/scene.h"
#include "common/cell_flags.h"
#include "reference/lbm/simulation.h"

namespace lbmtrace {
namespace {

/// Connected bodies (6-neighbourhood) of liquid (fill >= 0.5) or of gas in one snapshot.
struct Features {
    int droplets = 0;       ///< liquid bodies of one to three cells
    int cavities = 0;       ///< gas bodies that do not reach the top layer
    double rim_height = 0;  ///< highest liquid outside the drop's radius around the impact axis
};

Features find_features(const Snapshot& s, double axis_x, double axis_z, double radius) {
    const std::int64_t n = s.cells();
    std::vector<int> body(n, -1);
    Features out;
    std::vector<std::int64_t> stack;
    const int offsets[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    int next_body = 0;
    for (std::int64_t start = 0; start < n; ++start) {
        if (body[start] >= 0 || s.flags[start] == lbm::cell_wall) continue;
        const bool liquid = s.fill[start] >= 0.5f;
        int size = 0;
        bool reaches_top = false;
        stack.assign(1, start);
        body[start] = next_body;
        while (!stack.empty()) {
            const std::int64_t c = stack.back();
            stack.pop_back();
            ++size;
            const int x = int(c % s.nx), y = int(c / s.nx % s.ny),
                      z = int(c / (std::int64_t(s.nx) * s.ny));
            reaches_top |= y == s.ny - 1;
            for (const auto& d : offsets) {
                const int nx = x + d[0], ny = y + d[1], nz = z + d[2];
                if (nx < 0 || ny < 0 || nz < 0 || nx >= s.nx || ny >= s.ny || nz >= s.nz) continue;
                const std::int64_t m = s.index(nx, ny, nz);
                if (body[m] >= 0 || s.flags[m] == lbm::cell_wall) continue;
                if ((s.fill[m] >= 0.5f) != liquid) continue;
                body[m] = next_body;
                stack.push_back(m);
            }
        }
        ++next_body;
        if (liquid && size <= 3) ++out.droplets;
        if (!liquid && !reaches_top) ++out.cavities;
    }
    for (int z = 0; z < s.nz; ++z)
        for (int y = 0; y < s.ny; ++y)
            for (int x = 0; x < s.nx; ++x) {
                if (s.fill[s.index(x, y, z)] < 0.5f) continue;
                if (std::hypot(x + 0.5 - axis_x, z + 0.5 - axis_z) < radius) continue;
                out.rim_height = std::max(out.rim_height, y + 1.0);
            }
    return out;
}

TEST(DropSplash, FormsACrownDropletsAndTrappedGas) {
    const Scene scene = load_scene(LBMTRACE_SOURCE_DIR "/golden/drop_splash/scene.json");
    const Shape& pool = scene.liquid.at(0);
    const Shape& drop = scene.liquid.at(1);
    const double pool_height = pool.max.y;
    lbm::Simulation<float> sim(scene);
    int most_droplets = 0, most_cavities = 0;
    double highest_rim = 0;
    int droplet_step = -1, cavity_step = -1, rim_step = -1;
    // Liquid thrown up: the fill above the pool by more than 6 cells, after the drop is in.
    const int impact_step = 450;  // the drop's bottom reaches the pool at about step 416
    double most_airborne = 0, airborne = 0;
    int airborne_step = -1;
    for (int step = 50; step <= scene.steps; step += 50) {
        sim.advance(50);
        const Snapshot snapshot = sim.snapshot();
        const Features f = find_features(snapshot, drop.center.x, drop.center.z, drop.radius);
        airborne = 0;
        for (std::int64_t c = 0; c < snapshot.cells(); ++c)
            if (c / snapshot.nx % snapshot.ny >= pool_height + 6) airborne += snapshot.fill[c];
        if (step >= impact_step && airborne > most_airborne)
            most_airborne = airborne, airborne_step = step;
        if (f.droplets > most_droplets) most_droplets = f.droplets, droplet_step = step;
        if (f.cavities > most_cavities) most_cavities = f.cavities, cavity_step = step;
        // The rim only after the impact: before it, the falling drop's own silhouette (up to
        // 8.3 cells from the axis on the lattice) would count.
        if (step >= impact_step && f.rim_height > highest_rim)
            highest_rim = f.rim_height, rim_step = step;
    }
    const double crown = highest_rim - pool_height;
    // Measured 2026-12-16 (Release): 15 droplets at step 850, 27 trapped gas bodies at step
    // 900, a crown 12 cells high at step 1200, and 0.270 of the airborne liquid left at step
    // 1400. The counts are bounded at two thirds of the measured (they were >= 1, >= 1, >= 3),
    // the share at 0.35, 1.3x the measured (it was 0.5; a splash whose droplets hang in the
    // air keeps all of it, 1).
    constexpr int droplet_bound = 10, cavity_bound = 18;
    constexpr double crown_bound = 8.0, share_bound = 0.35;
    std::printf(
        "drop_splash 64^3, %d steps: most droplets (1-3 cells) %d at step %d (bound >= %d); "
        "most trapped gas bodies %d at step %d (bound >= %d); crown rim %.0f cells above "
        "the pool outside the drop's radius at step %d (bound >= %.0f)\n",
        scene.steps, most_droplets, droplet_step, droplet_bound, most_cavities, cavity_step,
        cavity_bound, crown, rim_step, crown_bound);
    // What the splash throws up comes down again: once every liquid cell feels gravity, the
    // crown's droplets fall back instead of hanging in the air.
    const double share = most_airborne > 0 ? airborne / most_airborne : 0.0;
    std::printf(
        "drop_splash: liquid more than 6 cells above the pool: most %.1f cells at step %d "
        "(after the impact at about %d), %.1f at step %d: share %.3f (bound %.2f)\n",
        most_airborne, airborne_step, impact_step, airborne, scene.steps, share, share_bound);
    EXPECT_LE(share, share_bound);
    EXPECT_GE(most_droplets, droplet_bound);
    EXPECT_GE(most_cavities, cavity_bound);
    EXPECT_GE(crown, crown_bound);
}

}  // namespace
}  // namespace lbmtrace
