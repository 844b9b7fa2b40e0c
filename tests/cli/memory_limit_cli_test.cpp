// Runs that cannot fit are refused before anything is allocated (issue 14, part 4): a 1200^3
// domain (about 576 GiB of lattice) exits 2 within a second of the program's start-up, naming
// the scene file, the estimate and the available memory, for simulate, run, render and ray
// alike; --max-memory sets a lower limit, and a bad --max-memory is itself an exit 2. `ray`
// holds its log within what is left of the limit: a path one event longer than fits is
// refused, naming the depth and pixel.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "common/memory_estimate.h"
#include "common/render_settings.h"
#include "common/scene.h"
#include "tests/support/cli.h"
#include "tests/support/drop_scene_fixture.h"

namespace {

namespace fs = std::filesystem;
using lbmtrace::test::quoted;

class MemoryLimit : public lbmtrace::test::SmallDropSceneTest {
  protected:
    MemoryLimit() : SmallDropSceneTest("memory_limit", "out") {}

    void SetUp() override {
        SmallDropSceneTest::SetUp();
        small = scene;
        huge = dir / "huge.json";
        std::ofstream(huge) << R"({"name": "huge", "domain": {"cells": [1200, 1200, 1200]},
            "liquid": [{"box": {"min": [0, 0, 0], "max": [1200, 300, 1200]}}]})";
    }

    /// Seconds `lbmtrace ARGUMENTS` takes, and its result.
    static std::pair<double, lbmtrace::test::CommandResult> timed(const std::string& arguments) {
        const auto start = std::chrono::steady_clock::now();
        lbmtrace::test::CommandResult r =
            lbmtrace::test::run_command(std::string(LBMTRACE_BINARY) + " " + arguments);
        return {std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
                std::move(r)};
    }

    /// Runs `lbmtrace ARGUMENTS` and expects exit 2, every one of `parts` in the message,
    /// nothing written, and no more time than the program takes to refuse a missing scene file
    /// plus `margin` (allocating a 1200^3 lattice before failing takes many seconds; the program's
    /// own start-up, a second or more on a loaded 2-core machine, is not what is measured).
    /// Under TSan our own code runs 5 to 15 times slower (the ray-log refusal, which builds the
    /// tracer first, took 1.1 s past its start-up there), so the margin is 5 s.
#if defined(__SANITIZE_THREAD__)
    static constexpr double margin = 5.0;
#else
    static constexpr double margin = 1.0;
#endif
    void expect_refused(const std::string& arguments, const std::vector<std::string>& parts) const {
        const double startup = timed("simulate " + quoted(dir / "missing.json")).first;
        const double seconds = startup + margin;
        const auto [elapsed, r] = timed(arguments);
        std::printf("  %s -> exit %d in %.3f s (bound %.3f s: start-up %.3f s + %.0f s): %s",
                    arguments.c_str(), r.status, elapsed, seconds, startup, margin,
                    r.output.c_str());
        EXPECT_EQ(r.status, 2) << arguments;
        EXPECT_NE(r.output.find("lbmtrace: error: "), std::string::npos) << r.output;
        for (const std::string& part : parts)
            EXPECT_NE(r.output.find(part), std::string::npos)
                << "'" << part << "' not in " << r.output;
        EXPECT_LT(elapsed, seconds) << arguments;
        EXPECT_FALSE(fs::exists(out)) << arguments;
        EXPECT_FALSE(fs::exists(dir / "frame.png")) << arguments;
    }

    fs::path small, huge;
};

TEST_F(MemoryLimit, A1200CubeIsRefusedAtOnceByEveryCommand) {
    const std::vector<std::string> parts = {huge.string() +
                                                ": /domain/cells: [1200,1200,1200] "
                                                "needs about ",
                                            "GiB", "available (MemAvailable in /proc/meminfo)"};
    expect_refused("simulate " + quoted(huge) + " --steps 1 --out " + quoted(out), parts);
    expect_refused(
        "simulate " + quoted(huge) + " --precision double --out " + quoted(out),
        {"1202 x 1202 x 1202 storage cells x 178 bytes + 1440000 rows x 96 bytes, double"});
    expect_refused("run " + quoted(huge) + " --steps 1 --out " + quoted(out), parts);
    expect_refused("render " + quoted(huge) + " --step 0 --out " + quoted(dir / "frame.png"),
                   parts);
    expect_refused("ray " + quoted(huge) + " --step 0 --pixel 0,0", parts);
}

TEST_F(MemoryLimit, RayLogPastWhatIsLeftIsRefused) {
    const std::string ray = std::string(LBMTRACE_BINARY) + " ray " + quoted(small) +
                            " --step 0 --pixel 12,8 --json --max-memory ";
    const lbmtrace::test::CommandResult whole = lbmtrace::test::run_command(ray + "1G");
    ASSERT_EQ(whole.status, 0) << whole.output;
    const auto events = std::count(whole.output.begin(), whole.output.end(), '\n');
    ASSERT_GT(events, 2);
    // What `ray --step 0` holds besides its log, as memory_estimate.h counts it.
    const lbmtrace::Scene scene = lbmtrace::load_scene(small);
    lbmtrace::MemoryEstimate memory;
    lbmtrace::add_lattice(memory, scene, 8);
    lbmtrace::add_snapshot(memory, scene);
    lbmtrace::add_render(memory, scene, lbmtrace::parse_render_settings(scene), 8);
    const auto limit_for = [&](std::int64_t log_events) {
        return std::to_string(memory.total() + log_events * lbmtrace::ray_log_bytes_per_event());
    };
    const lbmtrace::test::CommandResult fits = lbmtrace::test::run_command(ray + limit_for(events));
    EXPECT_EQ(fits.status, 0) << fits.output;
    EXPECT_EQ(fits.output, whole.output);
    std::printf("  pixel (12, 8): %ld events; room for %ld records them, room for %ld:\n",
                long(events), long(events), long(events - 1));
    expect_refused("ray " + quoted(small) + " --step 0 --pixel 12,8 --json --max-memory " +
                       limit_for(events - 1),
                   {small.string() +
                        ": /render/tracer/max_depth: 8: the path of pixel (12, 8) "
                        "sample 0 passed " +
                        std::to_string(events - 1) + " events",
                    "--max-memory beside the run's"});
}

TEST_F(MemoryLimit, MaxMemoryIsALowerLimit) {
    // 16^3 cells: 18^3 storage cells x 178 bytes in double is 1.0 MiB, plus the snapshot (in
    // float, 94 bytes a cell, the whole is under the 1 MiB that --max-memory allows at least).
    const std::vector<std::string> parts = {small.string() +
                                                ": /domain/cells: [16,16,16] needs "
                                                "about 1.",
                                            "more than the 1.0 MiB --max-memory"};
    expect_refused("simulate " + quoted(small) +
                       " --steps 1 --precision double --max-memory 1M --out " + quoted(out),
                   parts);
    expect_refused("run " + quoted(small) + " --steps 1 --precision double --max-memory 1M --out " +
                       quoted(out),
                   parts);
    expect_refused(
        "render " + quoted(small) + " --step 0 --max-memory 1M --out " + quoted(dir / "frame.png"),
        {small.string() + ": /domain/cells: [16,16,16] needs about 1.",
         "lattice 1.0 MiB for 18 x 18 x 18 storage cells x 178 bytes + 256 rows x 96 bytes, "
         "double"});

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
