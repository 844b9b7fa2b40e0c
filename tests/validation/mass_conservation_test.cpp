// Mass conservation of the free-surface sweeps: drop_splash at 48^3 for 2000 steps (the drop
// falls, splashes, forms a crown and droplets), total mass (fluid rho + interface mass + excess
// held) against its value at step 0: relative drift within 10x the measured, 3.2e-14 in double
// and 2.4e-6 in float (measured 2026-12-16, Release: the largest |drift| at a sampled step
// 3.2e-15 in double, 2.43e-7 in float; the bounds were 1e-10 and 1e-5). Other tests take these
// as the noise floor of a free-surface run's mass
// (tests/validation/free_surface_features_test.cpp).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "common/scene.h"
#include "reference/lbm/simulation.h"

namespace lbmtrace {
namespace {

constexpr int cells = 48;
constexpr int steps = 2000;

Scene drop_splash() {
    return rescale(load_scene(LBMTRACE_SOURCE_DIR "/golden/drop_splash/scene.json"), cells);
}

template <class T>
void check_mass(double bound) {
    const Scene scene = drop_splash();
    const auto start = std::chrono::steady_clock::now();
    lbm::Simulation<T> sim(scene);
    ASSERT_TRUE(sim.free_surface());
    const double mass0 = sim.stats().mass;
    double worst = 0;  // largest |drift| seen at the sampled steps
    lbm::SimulationStats st;
    std::int64_t max_interface = 0;
    for (int done = 0; done < steps; done += 100) {
        sim.advance(100);
        st = sim.stats();
        worst = std::max(worst, std::abs(st.mass_drift));
        max_interface = std::max(max_interface, st.interface);
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double mlups =
        double(scene.cells.x) * scene.cells.y * scene.cells.z * steps / seconds / 1e6;
    std::printf(
        "mass drop_splash %d^3 %-6s %d steps: mass %.12g -> %.12g, relative drift %.3e (bound "
        "%.1e), worst |drift| at a sampled step %.3e; fluid %lld, interface %lld (max %lld), gas "
        "%lld, max|u| %.3f; %.1f s, %.1f MLUPs\n",
        cells, sizeof(T) == 4 ? "float" : "double", steps, mass0, st.mass, st.mass_drift, bound,
        worst, static_cast<long long>(st.fluid), static_cast<long long>(st.interface),
        static_cast<long long>(max_interface), static_cast<long long>(st.gas), st.max_velocity,
        seconds, mlups);
    EXPECT_LE(std::abs(st.mass_drift), bound);
    EXPECT_LE(worst, bound);
}

TEST(MassConservation, DropSplashDouble) {
    check_mass<double>(3.2e-14);
}

TEST(MassConservation, DropSplashFloat) {
    check_mass<float>(2.4e-6);
}

}  // namespace
}  // namespace lbmtrace
