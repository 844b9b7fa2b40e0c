// The OpenCL port's gas regions (gpu/cl/cl_gas_regions.h, its own implementation) against the
// reference's bubble model, both in float, on gas_bubble: per region, the gas density and volume
// step by step for as long as the two runs' cell flags stay equal. With equal flags the labels
// must be equal; the densities and volumes differ only through the fill levels' rounding.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "common/checkpoint_file.h"
#include "common/scene.h"
#include "gpu/cl/lbm_simulation.h"
#include "reference/lbm/simulation.h"

namespace lbmtrace {
namespace {

constexpr int max_steps = 300;       ///< the flags part at step 121 on PoCL
constexpr int min_equal_steps = 60;  ///< LbmCrossval.GasBubbleWithBubblePressureAgrees asserts 60
/// The float noise floor with a margin of 8: rho_G near 1 rounds to 2^-23 = 1.19e-7, and one
/// such step was measured on PoCL (1.19e-7).
constexpr double rho_bound = 8.0 / (1 << 23);
/// 10x the 5.1e-8 measured on PoCL: |V_port - V_ref| / V_ref, through the fill levels' rounding.
constexpr double volume_bound = 5e-7;

TEST(GasRegionsCrossval, GasBubbleDensityAndVolumePerRegion) {
    const Scene scene =
        rescale(load_scene(LBMTRACE_SOURCE_DIR "/golden/gas_bubble/scene.json"), 32);
    lbm::Simulation<float> reference(scene);
    gpu::ClSimulation port(scene, lbm::SimulationOptions{});
    ASSERT_TRUE(port.plan().bubbles);
    const GridShape& s = reference.shape();
    std::printf("gas_bubble %dx%dx%d on %s / %s\n", s.nx, s.ny, s.nz,
                port.device().platform.c_str(), port.device().device.c_str());

    double worst_rho = 0, worst_volume = 0;
    int worst_rho_step = 0, worst_volume_step = 0, equal_steps = 0, parted_at = -1;
    for (int step = 0; step <= max_steps; ++step) {
        if (step > 0) {
            reference.step();
            port.step();
        }
        const std::vector<std::uint8_t> types = port.cell_types();
        std::int64_t k = 0;
        bool same_flags = true;
        for (int z = 0; z < s.nz && same_flags; ++z)
            for (int y = 0; y < s.ny && same_flags; ++y)
                for (int x = 0; x < s.nx && same_flags; ++x, ++k)
                    same_flags = reference.cell_type(x, y, z) == types[std::size_t(k)];
        if (!same_flags) {
            parted_at = step;
            break;
        }
        equal_steps = step;
        const lbm::LatticeState<float>& ref = reference.state();
        const gpu::ClGasRegions& gas = port.gas_regions();
        // Equal flags, equal labels: the labelling depends on the flags alone.
        ASSERT_EQ(gas.label, ref.bubble) << "labels differ at step " << step;
        ASSERT_EQ(gas.rho.size(), ref.bubble_rho.size()) << "at step " << step;
        for (std::size_t r = 0; r < gas.rho.size(); ++r) {
            const double drho = std::abs(double(gas.rho[r]) - double(ref.bubble_rho[r]));
            const double dvolume =
                std::abs(gas.volume[r] - ref.bubble_volume[r]) / ref.bubble_volume[r];
            if (drho > worst_rho) worst_rho = drho, worst_rho_step = step;
            if (dvolume > worst_volume) worst_volume = dvolume, worst_volume_step = step;
        }
        if (step % 50 == 0)
            for (std::size_t r = 0; r < gas.rho.size(); ++r)
                std::printf(
                    "  step %3d region %zu: rho_G %.7f (reference %.7f), volume %.4f (reference "
                    "%.4f)\n",
                    step, r, double(gas.rho[r]), double(ref.bubble_rho[r]), gas.volume[r],
                    ref.bubble_volume[r]);
    }
    std::printf(
        "gas regions over %d steps with equal flags (%s): max |rho_G - reference| %.3e at step "
        "%d, bound %.2e (8 float ulps at 1); max |V - V_ref| / V_ref %.3e at step %d, bound %.0e "
        "(10x measured)\n",
        equal_steps, parted_at < 0 ? "never parted" : "then parted", worst_rho, worst_rho_step,
        rho_bound, worst_volume, worst_volume_step, volume_bound);
    if (parted_at >= 0) std::printf("  flags part at step %d\n", parted_at);
    EXPECT_GE(equal_steps, min_equal_steps);
    EXPECT_LE(worst_rho, rho_bound);
    EXPECT_LE(worst_volume, volume_bound);
}

/// The port's gas regions travel in its checkpoint (host.bubble*): a run restored half-way goes
/// on with the same regions and gas as the uninterrupted one, bit for bit.
TEST(GasRegionsCrossval, CheckpointCarriesTheGasRegions) {
    const Scene scene =
        rescale(load_scene(LBMTRACE_SOURCE_DIR "/golden/gas_bubble/scene.json"), 32);
    gpu::ClSimulation whole(scene, lbm::SimulationOptions{});
    whole.advance(40);
    CheckpointSections sections;
    whole.save_state(sections);
    gpu::ClSimulation resumed(scene, lbm::SimulationOptions{});
    resumed.restore_state(sections);
    const auto same = [](const gpu::ClGasRegions& a, const gpu::ClGasRegions& b) {
        return a.label == b.label && a.volume == b.volume && a.amount == b.amount && a.rho == b.rho;
    };
    EXPECT_TRUE(same(whole.gas_regions(), resumed.gas_regions())) << "right after the restore";
    whole.advance(40);
    resumed.advance(40);
    const gpu::ClGasRegions& a = whole.gas_regions();
    const gpu::ClGasRegions& b = resumed.gas_regions();
    std::printf("after 40 + 40 steps: %d regions, bubble rho_G %.7f (resumed %.7f)\n", a.regions(),
                a.rho.empty() ? 0.0 : double(a.rho.back()),
                b.rho.empty() ? 0.0 : double(b.rho.back()));
    EXPECT_GE(a.regions(), 2);
    EXPECT_TRUE(same(a, b)) << "40 steps after the restore";
    EXPECT_EQ(whole.cell_types(), resumed.cell_types());
}

}  // namespace
}  // namespace lbmtrace
