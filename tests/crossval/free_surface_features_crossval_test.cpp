// The small free-surface features on the OpenCL port, against the reference in float: the
// droplets fall with gravity (the validation bound), the film drains, the enclosed bubble keeps
// its gas, and each measured figure agrees with the reference's. The agreement bounds are 10x
// what was measured on PoCL (printed beside them): the two are float implementations of the
// same sweeps, parting only by rounding.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "gpu/cl/lbm_simulation.h"
#include "reference/lbm/simulation.h"
#include "tests/support/free_surface_features.h"

namespace lbmtrace {
namespace {

gpu::ClSimulation open_port(const Scene& scene) {
    return gpu::ClSimulation(scene, lbm::SimulationOptions{});
}

TEST(FreeSurfaceFeaturesCrossval, DropletsFallWithGravity) {
    // On |a_port - a_reference| / g, per droplet: 10x what PoCL measured 2026-12-16 (cube 1
    // 1.44e-7, cube 2 5.76e-8, cube 3 9.95e-9, sphere 4 3.16e-8); it was 1.5e-6 for all.
    const auto agreement_bound_for = [](const std::string& name) {
        if (name == "cube 1") return 1.4e-6;
        if (name == "cube 2") return 5.7e-7;
        if (name == "cube 3") return 9.9e-8;
        return 3.1e-7;  // sphere 4
    };
    for (const test::Droplet& drop : test::droplets()) {
        const double agreement_bound = agreement_bound_for(drop.name);
        const Scene scene = test::pool_scene("droplet", drop.shape);
        lbm::Simulation<float> reference(scene);
        gpu::ClSimulation port = open_port(scene);
        const test::Fall expected = test::measure_fall(reference);
        const test::Fall fall = test::measure_fall(port);
        const double g = test::feature_gravity;
        const double error = std::abs(fall.acceleration / g - 1.0);
        const double agreement = std::abs(fall.acceleration - expected.acceleration) / g;
        std::printf(
            "%-8s OpenCL acceleration %.4f g (reference float %.4f g): |a/g - 1| = %.3f, "
            "bound %.2f; |a - a_ref| / g = %.2e, bound %.1e\n",
            drop.name, fall.acceleration / g, expected.acceleration / g, error, drop.bound,
            agreement, agreement_bound);
        EXPECT_LE(error, drop.bound) << drop.name;
        EXPECT_LE(agreement, agreement_bound) << drop.name;
        // The float mass-drift floor of tests/validation/mass_conservation_test.cpp (2.4e-6).
        EXPECT_LE(fall.airborne_change, std::max(drop.spray_bound, 2.4e-6)) << drop.name;
    }
}

TEST(FreeSurfaceFeaturesCrossval, FilmOnWallDrains) {
    lbm::Simulation<float> reference(test::film_scene());
    gpu::ClSimulation port = open_port(test::film_scene());
    const double expected = test::film_share_left(reference);
    const double share = test::film_share_left(port);
    std::printf(
        "film OpenCL share left after %d steps %.4f (reference float %.4f), bound 0.50; "
        "difference %.2e, bound 6e-08\n",
        test::film_steps, share, expected, std::abs(share - expected));
    EXPECT_LE(share, 0.50);
    EXPECT_LE(std::abs(share - expected), 6e-8);  // 10x the 6.0e-9 measured
}

TEST(FreeSurfaceFeaturesCrossval, EnclosedBubbleKeepsItsGas) {
    lbm::Simulation<float> reference(test::bubble_scene());
    gpu::ClSimulation port = open_port(test::bubble_scene());
    ASSERT_TRUE(port.plan().bubbles);
    const test::Rise expected = test::measure_rise(reference);
    const test::Rise r = test::measure_rise(port);
    const double height_difference = std::abs(r.height - expected.height);
    const double volume_difference = std::abs(r.volume - expected.volume);
    std::printf(
        "bubble OpenCL rose %.2f -> %.2f in %d steps (reference float %.2f in %d), worst "
        "volume change %.4f (reference %.4f), bound 0.05; |height - reference| %.2e, "
        "|volume - reference| %.2e, bounds 8e-7 and 1e-4 (10x measured)\n",
        r.height0, r.height, r.steps, expected.height, expected.steps, r.worst_change,
        expected.worst_change, height_difference, volume_difference);
    EXPECT_GT(r.height, r.height0 + 4.0);
    EXPECT_LE(r.worst_change, 0.05);
    EXPECT_EQ(r.steps, expected.steps);
    EXPECT_LE(height_difference, 8e-7);
    EXPECT_LE(volume_difference, 1e-4);
}

}  // namespace
}  // namespace lbmtrace
