// Runs that cannot fit are refused before anything is allocated (issue 14, part 4): a 1200^3
// domain (about 576 GiB of lattice) exits 2 well under a second, naming the scene file, the
// estimate and the available memory, for simulate, run and render alike; --max-memory sets a
// lower limit, and a bad --max-memory is itself an exit 2.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/support/cli.h"

namespace {

namespace fs = std::filesystem;
using lbmtrace::test::quoted;

class MemoryLimit : public ::testing::Test {
  protected:
    void SetUp() override {
        ASSERT_FALSE(temp.path().empty());
        dir = temp.path();
        small = lbmtrace::test::write_small_drop_scene(dir);  // 16^3 cells
        huge = dir / "huge.json";
        std::ofstream(huge) << R"({"name": "huge", "domain": {"cells": [1200, 1200, 1200]},
            "liquid": [{"box": {"min": [0, 0, 0], "max": [1200, 300, 1200]}}]})";
        out = dir / "out";
    }

    /// Runs `lbmtrace ARGUMENTS` and expects exit 2 within `seconds`, every one of `parts` in
    /// the message and nothing written.
    void expect_refused(const std::string& arguments, const std::vector<std::string>& parts,
                        double seconds = 1.0) const {
        const auto start = std::chrono::steady_clock::now();
        const lbmtrace::test::CommandResult r =
            lbmtrace::test::run_command(std::string(LBMTRACE_BINARY) + " " + arguments);
        const double elapsed =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        std::printf("  %s -> exit %d in %.3f s (bound %.1f s): %s", arguments.c_str(), r.status,
                    elapsed, seconds, r.output.c_str());
        EXPECT_EQ(r.status, 2) << arguments;
        EXPECT_NE(r.output.find("lbmtrace: error: "), std::string::npos) << r.output;
        for (const std::string& part : parts)
            EXPECT_NE(r.output.find(part), std::string::npos)
                << "'" << part << "' not in " << r.output;
        EXPECT_LT(elapsed, seconds) << arguments;
        EXPECT_FALSE(fs::exists(out)) << arguments;
        EXPECT_FALSE(fs::exists(dir / "frame.png")) << arguments;
    }

    lbmtrace::test::TempDir temp{"memory_limit"};
    fs::path dir, small, huge, out;
};

TEST_F(MemoryLimit, A1200CubeIsRefusedAtOnceByEveryCommand) {
    const std::vector<std::string> parts = {huge.string() +
                                                ": /domain/cells: [1200,1200,1200] "
                                                "needs about ",
                                            "GiB", "available (MemAvailable in /proc/meminfo)"};
    expect_refused("simulate " + quoted(huge) + " --steps 1 --out " + quoted(out), parts);
    expect_refused("simulate " + quoted(huge) + " --precision double --out " + quoted(out),
                   {"1202 x 1202 x 1202 storage cells x 356 bytes, double"});
    expect_refused("run " + quoted(huge) + " --steps 1 --out " + quoted(out), parts);
    expect_refused("render " + quoted(huge) + " --step 0 --out " + quoted(dir / "frame.png"),
                   parts);
}

TEST_F(MemoryLimit, MaxMemoryIsALowerLimit) {
    // 16^3 cells: 18^3 storage cells x 184 bytes in float is 1.0 MiB, plus the snapshot.
    const std::vector<std::string> parts = {small.string() +
                                                ": /domain/cells: [16,16,16] needs "
                                                "about 1.",
                                            "more than the 1.0 MiB --max-memory"};
    expect_refused("simulate " + quoted(small) + " --steps 1 --max-memory 1M --out " + quoted(out),
                   parts);
    expect_refused("run " + quoted(small) + " --steps 1 --max-memory 1M --out " + quoted(out),
                   parts);
    expect_refused(
        "render " + quoted(small) + " --step 0 --max-memory 1M --out " + quoted(dir / "frame.png"),
        {small.string() + ": /domain/cells: [16,16,16] needs about 2.",
         "lattice 2.0 MiB for 18 x 18 x 18 storage cells x 356 bytes, double"});

    const lbmtrace::test::CommandResult fits =
        lbmtrace::test::run_command(std::string(LBMTRACE_BINARY) + " simulate " + quoted(small) +
                                    " --steps 1 --max-memory 64M --quiet --out " + quoted(out));
    EXPECT_EQ(fits.status, 0) << fits.output;
    EXPECT_TRUE(fs::exists(out / "stats.csv"));
}

TEST_F(MemoryLimit, BadMaxMemoryIsAnInputError) {
    for (const char* bad : {"lots", "8X", "0", "0.5K"}) {
        expect_refused("simulate " + quoted(small) + " --steps 1 --max-memory " + bad + " --out " +
                           quoted(out),
                       {std::string("--max-memory ") + bad + ": "});
    }
}

}  // namespace
