// `simulate` on a scene the stability map says fails (a BGK lid cavity at tau 0.51, lid speed
// 0.4) stops with exit 3 and a message naming the step, the cell and the values; `check` warns
// about that scene before it runs, prints the margins of a sane one with no warning, gives
// Reynolds and Froude numbers in physical units where the scene has units, falls back to rules
// of thumb without a map, and exits 2 for a bad scene file.
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include <gtest/gtest.h>

#include "tests/support/cli.h"

namespace {

namespace fs = std::filesystem;
using lbmtrace::test::quoted;
using lbmtrace::test::run_command;
using lbmtrace::test::TempDir;

fs::path write_cavity(const fs::path& dir, const char* name, const char* collision, double tau,
                      double lid) {
    return lbmtrace::test::write_lid_cavity(dir, name, collision, tau, lid, 500, 100);
}

std::string binary() {
    return std::string(LBMTRACE_BINARY);
}

TEST(StabilityCli, UnstableSceneStopsWithExit3NamingStepCellAndValues) {
    const TempDir dir("lbmtrace_stability_cli");
    const fs::path scene = write_cavity(dir.path(), "fastlid", "bgk", 0.51, 0.4);
    const auto result = run_command(binary() + " simulate " + quoted(scene) + " --quiet --out " +
                                    quoted(dir.path() / "out"));
    std::printf("%s", result.output.c_str());
    EXPECT_EQ(result.status, 3);
    const std::regex message(
        R"(lbmtrace: unstable: fastlid: unstable at step (\d+), cell \(\d+, \d+, \d+\) \[\w+\]: )"
        R"(rho = \S+, u = \(\S+, \S+, \S+\), \|u\| = \S+ \(stable needs rho > 0 and \|u\| <= )");
    std::smatch m;
    ASSERT_TRUE(std::regex_search(result.output, m, message)) << result.output;
    EXPECT_GT(std::stoi(m[1].str()), 0);
    EXPECT_LT(std::stoi(m[1].str()), 500);
    // Snapshots written before the stop hold finite values only (write_snapshot refuses NaN).
    for (const auto& entry : fs::directory_iterator(dir.path() / "out"))
        EXPECT_NE(entry.path().extension(), ".tmp") << entry.path();
}

TEST(StabilityCli, CheckWarnsBeforeASceneTheMapSaysFails) {
    const TempDir dir("lbmtrace_check_cli");
    const fs::path scene = write_cavity(dir.path(), "fastlid", "bgk", 0.51, 0.4);
    const auto result = run_command(binary() + " check " + quoted(scene));
    std::printf("%s", result.output.c_str());
    EXPECT_EQ(result.status, 0);
    EXPECT_NE(result.output.find("tau - 0.5            0.01"), std::string::npos);
    EXPECT_NE(result.output.find("Mach 0.693"), std::string::npos);
    EXPECT_NE(result.output.find("bounded by the map point lid bgk tau 0.51 lid speed 0.4: "
                                 "unstable (exit 3 at step"),
              std::string::npos);
    EXPECT_NE(result.output.find("warning: fastlid: the stability map says this run will fail"),
              std::string::npos);
}

TEST(StabilityCli, CheckPrintsTheMarginsOfASaneSceneWithoutWarning) {
    const TempDir dir("lbmtrace_check_cli");
    const fs::path scene = write_cavity(dir.path(), "cavity", "bgk", 0.8, 0.1);
    const auto result = run_command(binary() + " check " + quoted(scene));
    std::printf("%s", result.output.c_str());
    EXPECT_EQ(result.status, 0);
    EXPECT_NE(result.output.find("Reynolds (lattice)   U L / nu = 32 "), std::string::npos);
    EXPECT_NE(result.output.find("Froude (lattice)     U / sqrt(|g| L) = no gravity"),
              std::string::npos);
    EXPECT_NE(result.output.find(": stable (max |u|"), std::string::npos);
    EXPECT_NE(result.output.find("cavity: no stability warnings"), std::string::npos);
    EXPECT_EQ(result.output.find("warning:"), std::string::npos);
}

TEST(StabilityCli, CheckGivesPhysicalNumbersAndFallsBackToRulesWithoutAMap) {
    const TempDir dir("lbmtrace_check_cli");
    const fs::path scene = dir.path() / "tank.json";
    std::ofstream(scene) << R"({"name": "tank", "domain": {"cells": [32, 32, 32]},
        "liquid": [{"box": {"min": [0, 0, 0], "max": [32, 8, 32]}}],
        "units": {"domain_length_m": 0.4, "viscosity_m2_s": 1e-3, "gravity_m_s2": [0, -9.81, 0]}})";
    const auto result = run_command(binary() + " check " + quoted(scene) + " --map " +
                                    quoted(dir.path() / "no.csv"));
    std::printf("%s", result.output.c_str());
    EXPECT_EQ(result.status, 0);
    // U = sqrt(|g| L) = 1.981 m/s by default: Re = 1.981 * 0.4 / 1e-3, Fr = 1.
    EXPECT_NE(result.output.find("Reynolds (physical)  U L / nu = 792.4 (U = 1.981 m/s"),
              std::string::npos);
    EXPECT_NE(result.output.find("lattice 792.4 with U"), std::string::npos);
    EXPECT_NE(result.output.find("Froude (physical)    U / sqrt(|g| L) = 1;"), std::string::npos);
    EXPECT_NE(result.output.find("rules of thumb only"), std::string::npos);
}

TEST(StabilityCli, CheckRejectsABadSceneWithExit2) {
    const TempDir dir("lbmtrace_check_cli");
    const fs::path scene = dir.path() / "bad.json";
    std::ofstream(scene) << R"({"name": "bad", "domain": {"cells": [32, 32, 0]}})";
    const auto result = run_command(binary() + " check " + quoted(scene));
    std::printf("%s", result.output.c_str());
    EXPECT_EQ(result.status, 2);
    EXPECT_NE(result.output.find("lbmtrace: error: "), std::string::npos);
    EXPECT_NE(result.output.find("bad.json"), std::string::npos);
}

}  // namespace
