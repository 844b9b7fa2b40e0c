// `lbmtrace golden --check`: every stored volume re-simulates to identical values and every
// committed golden frame re-renders within its tolerance; a changed volume or frame fails with
// exit 1 (with --report, on a page that names the failure); missing goldens and bad arguments
// exit 2.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "common/image_io.h"
#include "common/vdb_io.h"
#include "tests/support/cli.h"
#include "tests/support/page_links.h"

namespace {

namespace fs = std::filesystem;
using lbmtrace::test::quoted;
using lbmtrace::test::run_command;

std::string golden(const std::string& arguments) {
    return std::string(LBMTRACE_BINARY) + " golden " + arguments;
}

const fs::path golden_dir = fs::path(LBMTRACE_SOURCE_DIR) / "golden";

TEST(GoldenCli, EveryGoldenFramePasses) {
    const auto r = run_command(golden("--check --dir " + quoted(golden_dir)));
    std::printf("%s", r.output.c_str());
    EXPECT_EQ(r.status, 0);
    EXPECT_NE(r.output.find("all volumes and frames pass"), std::string::npos);
    // Every stored volume of every golden scene was simulated again, and matched.
    std::size_t volumes = 0;
    for (std::size_t at = 0;
         (at = r.output.find("every value identical (", at)) != std::string::npos; ++at)
        ++volumes;
    std::size_t stored = 0;
    for (const auto& scene : fs::directory_iterator(golden_dir))
        if (scene.is_directory())
            for (const auto& file : fs::directory_iterator(scene.path()))
                stored += file.path().extension() == ".vdb";
    EXPECT_EQ(volumes, stored);
}

TEST(GoldenCli, AChangedStoredVolumeFails) {
    lbmtrace::test::TempDir temp{"golden_cli"};
    fs::copy(golden_dir / "dam_break", temp.path() / "dam_break", fs::copy_options::recursive);
    const fs::path volume = temp.path() / "dam_break" / "volume_600.vdb";
    lbmtrace::Snapshot snapshot = lbmtrace::read_snapshot(volume);
    // The smallest change there is: one interface cell's fill one float step lower, as a changed
    // LBM would leave it. The frames rendered from the volume may not show it; the check must.
    std::size_t changed = 0;
    for (std::size_t i = 0; i < snapshot.fill.size() && !changed; ++i)
        if (snapshot.fill[i] > 0.1f && snapshot.fill[i] < 0.9f) {
            snapshot.fill[i] = std::nextafter(snapshot.fill[i], 0.0f);
            changed = 1;
        }
    ASSERT_EQ(changed, 1u);
    lbmtrace::write_snapshot(volume, snapshot);
    const auto r = run_command(golden("--check dam_break --dir " + quoted(temp.path())));
    std::printf("%s", r.output.c_str());
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.output.find("volume_600.vdb: re-simulated in double to step 600"),
              std::string::npos);
    EXPECT_NE(r.output.find("1 cells differ, 0 in type"), std::string::npos);
    EXPECT_NE(r.output.find("FAIL (the simulation changed"), std::string::npos);
}

TEST(GoldenCli, AChangedFrameFails) {
    lbmtrace::test::TempDir temp{"golden_cli"};
    fs::copy(golden_dir / "sphere", temp.path() / "sphere", fs::copy_options::recursive);
    const fs::path frame = temp.path() / "sphere" / "trace_0.exr";
    lbmtrace::Image image = lbmtrace::read_image(frame);
    // A visible change in 1% of the pixels: over the 0.1% allowance.
    for (std::size_t p = 0; p < image.pixels.size(); p += 300) image.pixels[p] += 0.2f;
    lbmtrace::write_image(frame, image);
    const fs::path page = temp.path() / "page";
    const auto r = run_command(
        golden("--check sphere --dir " + quoted(temp.path()) + " --report " + quoted(page)));
    std::printf("%s", r.output.c_str());
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.output.find("trace_0.exr"), std::string::npos);
    EXPECT_NE(r.output.find("FAIL"), std::string::npos);
    // The failure names the page; the page has every frame's row, the failed frame's strip with
    // the worst pixel's ray command, and resolves offline.
    EXPECT_NE(r.output.find("golden --check: FAILED; open " + (page / "index.html").string()),
              std::string::npos);
    lbmtrace::test::expect_page_resolves(page, 4);
    std::ifstream in(page / "index.html");
    std::stringstream html;
    html << in.rdbuf();
    EXPECT_NE(html.str().find("FAIL: sphere trace_0.exr"), std::string::npos);
    EXPECT_NE(html.str().find("lbmtrace ray "), std::string::npos);
    for (const char* frame : {"sphere cast_0.exr", "sphere mesh_0.exr", "sphere look_0.exr"})
        EXPECT_NE(html.str().find(frame), std::string::npos) << frame;
}

TEST(GoldenCli, MissingGoldensAndBadArgumentsExitTwo) {
    lbmtrace::test::TempDir temp{"golden_cli"};
    fs::create_directories(temp.path() / "sphere");
    fs::copy(golden_dir / "sphere" / "scene.json", temp.path() / "sphere" / "scene.json");
    for (const std::string& arguments :
         {std::string("--dir ") + quoted(golden_dir),
          "--check --update --dir " + quoted(golden_dir),
          "--check nosuch --dir " + quoted(golden_dir),
          "--check sphere --dir " + quoted(temp.path()),
          "--check drop_splash --dir " + quoted(temp.path()),
          "--update sphere --report x --dir " + quoted(temp.path())}) {
        const auto r = run_command(golden(arguments));
        std::printf("%s -> %d: %s", arguments.c_str(), r.status, r.output.c_str());
        EXPECT_EQ(r.status, 2) << arguments;
        EXPECT_NE(r.output.find("error"), std::string::npos) << arguments;
    }
}

}  // namespace
