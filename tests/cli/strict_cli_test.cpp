// Runs that stay finite but leave what the scene can produce: Smagorinsky at tau 0.5001 in a
// lid cavity at lid speed 0.1 (cells 3 times faster than the lid by step 2000). `simulate` warns
// once and finishes; with --strict it stops with exit 3 naming the step, the cell and the values.
// A sane lid cavity prints no warning.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "tests/support/cli.h"

namespace {

namespace fs = std::filesystem;
using lbmtrace::test::quoted;
using lbmtrace::test::run_command;

fs::path write_cavity(const fs::path& dir, const char* collision, double tau, double lid) {
    return lbmtrace::test::write_lid_cavity(dir, "cavity", collision, tau, lid, 2000, 1000);
}

fs::path test_dir(const char* name) {
    const fs::path dir = fs::temp_directory_path() / "lbmtrace_strict_test" / name;
    fs::remove_all(dir);
    return dir;
}

TEST(StrictCli, StiffSmagorinskyWarnsAndStrictStops) {
    const fs::path dir = test_dir("stiff");
    const fs::path scene = write_cavity(dir, "smagorinsky", 0.5001, 0.1);
    const std::string base = std::string(LBMTRACE_BINARY) + " simulate " + quoted(scene);

    const auto warned = run_command(base + " --quiet --out " + quoted(dir / "warn"));
    std::printf("%s", warned.output.c_str());
    EXPECT_EQ(warned.status, 0);
    EXPECT_NE(warned.output.find("warning: cavity: implausible flow at step"), std::string::npos);
    EXPECT_NE(warned.output.find("x the drive speed"), std::string::npos);

    const auto stopped = run_command(base + " --quiet --strict --out " + quoted(dir / "strict"));
    std::printf("%s", stopped.output.c_str());
    EXPECT_EQ(stopped.status, 3);
    EXPECT_NE(stopped.output.find("implausible flow at step"), std::string::npos);
    EXPECT_NE(stopped.output.find(", cell ("), std::string::npos);
    EXPECT_NE(stopped.output.find("rho = "), std::string::npos);
    EXPECT_NE(stopped.output.find("(--strict)"), std::string::npos);
}

TEST(StrictCli, SaneCavityPrintsNoWarning) {
    const fs::path dir = test_dir("sane");
    const fs::path scene = write_cavity(dir, "bgk", 0.8, 0.1);
    const auto result = run_command(std::string(LBMTRACE_BINARY) + " simulate " + quoted(scene) +
                                    " --quiet --strict --steps 1000 --out " + quoted(dir / "out"));
    EXPECT_EQ(result.status, 0) << result.output;
    EXPECT_EQ(result.output.find("implausible"), std::string::npos) << result.output;
}

}  // namespace
