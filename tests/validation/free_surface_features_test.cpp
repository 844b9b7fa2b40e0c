// Small free-surface features that the standard sweeps alone got wrong: droplets of one to a
// few cells released in air must fall with the acceleration of gravity, a film on a wall must
// drain, and a bubble enclosed in a full, closed box must keep its gas while it rises. Each in
// float and double; the scenes and measurements are in tests/support/free_surface_features.h.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "common/scene.h"
#include "reference/lbm/simulation.h"
#include "tests/support/free_surface_features.h"

namespace lbmtrace {
namespace {

template <class T>
const char* precision() {
    return sizeof(T) == 4 ? "float" : "double";
}

/// The noise floor of a free-surface run's mass drift in T: the bounds of
/// tests/validation/mass_conservation_test.cpp, 10x what drop_splash 48^3 measured over 2000
/// steps (they were 1e-5 and 1e-10). Measured here 2026-12-16: |drift| up to 2.4e-15 in double
/// and 4.1e-7 in float (the enclosed bubble; the gas_bubble scene 6.5e-7).
template <class T>
double drift_bound() {
    return sizeof(T) == 4 ? 2.4e-6 : 3.2e-14;
}

template <class T>
void check_droplets() {
    for (const test::Droplet& drop : test::droplets()) {
        lbm::Simulation<T> sim(test::pool_scene("droplet", drop.shape));
        const test::Fall fall = test::measure_fall(sim);
        const double error = std::abs(fall.acceleration / test::feature_gravity - 1.0);
        // Airborne liquid: all of it until the pool, but what a one-cell droplet loses as spray;
        // otherwise the float noise floor (the mass drift bound).
        const double airborne_bound = std::max(drop.spray_bound, drift_bound<T>());
        std::printf(
            "%-8s %-6s fell %.2f cells in 200 steps (free fall %.2f); acceleration %.3f g, "
            "|a/g - 1| = %.3f, bound %.2f; airborne liquid lost %.1e, bound %.2g\n",
            drop.name, precision<T>(), fall.fall, 0.5 * test::feature_gravity * 200 * 200,
            fall.acceleration / test::feature_gravity, error, drop.bound, fall.airborne_change,
            airborne_bound);
        EXPECT_LE(error, drop.bound) << drop.name;
        EXPECT_LE(fall.airborne_change, airborne_bound) << drop.name;
        const double drift = sim.stats().mass_drift;
        std::printf("%-8s %-6s mass drift %.2e, bound %.1e\n", drop.name, precision<T>(), drift,
                    drift_bound<T>());
        EXPECT_LE(std::abs(drift), drift_bound<T>()) << drop.name;
    }
}

TEST(FreeSurfaceFeatures, DropletsFallWithGravityDouble) {
    check_droplets<double>();
}

TEST(FreeSurfaceFeatures, DropletsFallWithGravityFloat) {
    check_droplets<float>();
}

/// A film one cell thick on a no-slip wall drains at its viscous speed, not in free fall:
/// Jeffreys' drainage h = sqrt(nu s / (g t)) (s from the film's top) leaves 0.66 of it above
/// y = 8 after 1500 steps for nu = 1/30; the lattice film drains faster (measured 0.34). Bound
/// 0.5; a film that feels no gravity stays at 1.
template <class T>
void check_film() {
    lbm::Simulation<T> sim(test::film_scene());
    const double share = test::film_share_left(sim);
    std::printf(
        "film %-6s share of the liquid above y = 8 left after %d steps: %.4f, bound "
        "0.50\n",
        precision<T>(), test::film_steps, share);
    EXPECT_LE(share, 0.50);
}

TEST(FreeSurfaceFeatures, FilmOnWallDrainsDouble) {
    check_film<double>();
}

TEST(FreeSurfaceFeatures, FilmOnWallDrainsFloat) {
    check_film<float>();
}

/// The bubble must rise at least 4 cells, keeping its volume within 5%, with the plan running
/// the bubble model; then it goes on into the lid for 400 steps and must stay stable (step()
/// throws otherwise).
template <class T>
void check_bubble(const std::string& extra) {
    lbm::Simulation<T> sim(test::bubble_scene(extra));
    EXPECT_TRUE(sim.plan().bubbles);
    const test::Rise r = test::measure_rise(sim);
    std::printf(
        "bubble %-6s%s rose from %.2f to %.2f in %d steps; volume %.2f -> %.2f, worst "
        "change %.4f, bound 0.05\n",
        precision<T>(), extra.empty() ? "" : " (gas_pressure bubbles)", r.height0, r.height,
        r.steps, r.volume0, r.volume, r.worst_change);
    EXPECT_GT(r.height, r.height0 + 4.0);
    EXPECT_LE(r.worst_change, 0.05);
    sim.advance(400);
    const double drift = sim.stats().mass_drift;
    std::printf("bubble %-6s mass drift after %d steps %.2e, bound %.1e\n", precision<T>(),
                r.steps + 400, drift, drift_bound<T>());
    EXPECT_LE(std::abs(drift), drift_bound<T>());
}

TEST(FreeSurfaceFeatures, EnclosedBubbleKeepsItsGasDouble) {
    check_bubble<double>("");
}

TEST(FreeSurfaceFeatures, EnclosedBubbleKeepsItsGasFloat) {
    check_bubble<float>("");
}

TEST(FreeSurfaceFeatures, ForcedBubbleModelRunsStably) {
    check_bubble<double>(R"(, "gas_pressure": "bubbles")");
}

}  // namespace
}  // namespace lbmtrace

namespace lbmtrace {
namespace {

/// The golden gas_bubble scene to its end (1500 steps, float): its bubble rises, breaks up at
/// the surface into regions of a few cells, and must stay stable (before small regions kept
/// their density it went unstable at step 1201). Steps that left the plausible range are
/// printed: the one left is a surface cell's density spike as the bubble breaks up.
TEST(FreeSurfaceFeatures, GasBubbleSceneRunsToItsEnd) {
    const Scene scene = load_scene(LBMTRACE_SOURCE_DIR "/golden/gas_bubble/scene.json");
    lbm::Simulation<float> sim(scene);
    sim.advance(scene.steps);
    const lbm::SimulationStats stats = sim.stats();
    std::printf(
        "gas_bubble %d steps: stable; max |u| %.4f, mass drift %.2e (bound %.1e), %lld "
        "steps outside the plausible range\n",
        scene.steps, stats.max_velocity, stats.mass_drift, drift_bound<float>(),
        static_cast<long long>(sim.implausible_steps()));
    EXPECT_LE(std::abs(stats.mass_drift), drift_bound<float>());
}

}  // namespace
}  // namespace lbmtrace
