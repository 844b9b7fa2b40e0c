// `lbmtrace plan SCENE` lists every stage of the run as run or left out with its reason;
// --full-pipeline turns the left-out ones on; `simulate --verbose --full-pipeline` writes the
// same volumes as the lean run, every value bit for bit.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "common/vdb_io.h"
#include "tests/support/bitwise.h"
#include "tests/support/cli.h"

namespace {

namespace fs = std::filesystem;
using lbmtrace::test::quoted;
using lbmtrace::test::run_command;

std::string binary() {
    return std::string(LBMTRACE_BINARY);
}
std::string scene(const char* name) {
    return quoted(fs::path(LBMTRACE_SOURCE_DIR) / "golden" / name / "scene.json");
}

bool lists(const std::string& out, const std::string& verb, const std::string& stage) {
    return out.find(verb + "  " + stage) != std::string::npos ||
           out.find(verb + "   " + stage) != std::string::npos;
}

TEST(PlanCli, LidCavityLeavesOutTheFreeSurfaceAndTheForce) {
    const auto r = run_command(binary() + " plan " + scene("lid_cavity"));
    std::printf("%s", r.output.c_str());
    ASSERT_EQ(r.status, 0);
    EXPECT_TRUE(lists(r.output, "skip", "free_surface_sweeps"));
    EXPECT_TRUE(lists(r.output, "skip", "guo_force"));
    EXPECT_TRUE(lists(r.output, "run", "stream"));
    EXPECT_TRUE(lists(r.output, "run", "min_max_grid"));
    EXPECT_TRUE(lists(r.output, "skip", "mesh_extraction"));
    const auto full = run_command(binary() + " --full-pipeline plan " + scene("lid_cavity"));
    std::printf("%s", full.output.c_str());
    ASSERT_EQ(full.status, 0);
    EXPECT_TRUE(lists(full.output, "run", "guo_force"));
    EXPECT_TRUE(lists(full.output, "run", "exchange_interface_mass"));
    EXPECT_TRUE(lists(full.output, "run", "absorption"));
    const auto stored =
        run_command(binary() + " plan " + scene("dam_break") + " --volume --method mesh");
    ASSERT_EQ(stored.status, 0);
    EXPECT_NE(stored.output.find("simulation: skipped"), std::string::npos) << stored.output;
    EXPECT_TRUE(lists(stored.output, "run", "mesh_extraction"));
    EXPECT_TRUE(lists(stored.output, "skip", "min_max_grid"));
}

TEST(PlanCli, PoiseuilleHasNoHydrostaticColumnAlongItsPeriodicFlow) {
    const auto r = run_command(binary() + " plan " + scene("poiseuille") + " --no-render");
    std::printf("%s", r.output.c_str());
    ASSERT_EQ(r.status, 0);
    EXPECT_TRUE(lists(r.output, "skip", "hydrostatic_density"));
    EXPECT_NE(r.output.find("periodic x axis"), std::string::npos);
    EXPECT_NE(r.output.find("render: skipped"), std::string::npos);
}

using lbmtrace::test::differing;

TEST(PlanCli, SimulateFullPipelineWritesTheLeanVolume) {
    lbmtrace::test::TempDir temp{"plan_cli"};
    const std::string common = " simulate " + scene("lid_cavity") + " --cells 24 --steps 20 ";
    const auto lean = run_command(binary() + " -v" + common + "--out " + quoted(temp.path() / "a"));
    const auto full = run_command(binary() + " -v --full-pipeline" + common + "--out " +
                                  quoted(temp.path() / "b"));
    std::printf("%s%s", lean.output.c_str(), full.output.c_str());
    ASSERT_EQ(lean.status, 0);
    ASSERT_EQ(full.status, 0);
    EXPECT_TRUE(lists(lean.output, "skip", "guo_force"));
    EXPECT_TRUE(lists(full.output, "run", "guo_force"));
    int compared = 0;
    for (const auto& entry : fs::directory_iterator(temp.path() / "a")) {
        if (entry.path().extension() != ".vdb") continue;
        const fs::path other = temp.path() / "b" / entry.path().filename();
        ASSERT_TRUE(fs::exists(other)) << other;
        // The files themselves differ (OpenVDB writes a fresh UUID); their grids may not.
        const lbmtrace::Snapshot a = lbmtrace::read_snapshot(entry.path());
        const lbmtrace::Snapshot b = lbmtrace::read_snapshot(other);
        const std::int64_t differ = differing(a.fill, b.fill) + differing(a.density, b.density) +
                                    differing(a.velocity, b.velocity) + differing(a.flags, b.flags);
        std::printf("%s: %lld of %zu cells' values differ (bound 0)\n",
                    entry.path().filename().c_str(), (long long)differ, a.fill.size());
        EXPECT_EQ(differ, 0) << entry.path().filename();
        EXPECT_EQ(a.step, b.step);
        ++compared;
    }
    std::printf("%d volumes compared byte for byte\n", compared);
    EXPECT_GT(compared, 0);
}

}  // namespace
