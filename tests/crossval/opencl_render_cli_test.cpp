// The OpenCL renderer from the command line: render writes a frame close to the reference's,
// double precision on OpenCL is bad input, and `ray --backend both` agrees on a golden pixel and
// says so.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "common/image_compare.h"
#include "common/image_io.h"
#include "tests/support/cli.h"

namespace lbmtrace {
namespace {

namespace fs = std::filesystem;

const std::string golden = LBMTRACE_SOURCE_DIR "/golden/sphere";

TEST(OpenClRenderCli, RendersTheFrameTheReferenceRenders) {
    test::TempDir dir;
    const auto frame = [&](const std::string& name, const std::string& options) {
        const fs::path out = dir.path() / name;
        const test::CommandResult r = test::run_command(
            std::string(LBMTRACE_BINARY) + " render " + test::quoted(golden + "/scene.json") +
            " --volume " + test::quoted(golden + "/volume_0.vdb") + " " + options + " --out " +
            test::quoted(out));
        std::printf("exit %d: %s", r.status, r.output.c_str());
        EXPECT_EQ(r.status, 0);
        return out;
    };
    // Per method, RMSE within 10x what PoCL measured 2026-12-16 (trace 2.8e-8, cast 2.75e-8,
    // mesh 6.61e-6; it was 1e-3 for all) and no pixel over 0.05 (measured none; it was 0.5%).
    const struct {
        const char* name;
        double rmse_bound;
    } methods[] = {{"trace", 2.8e-7}, {"cast", 2.7e-7}, {"mesh", 6.6e-5}};
    for (const auto& [method, rmse_bound] : methods) {
        const std::string m = std::string("--method ") + method;
        const Image cl =
            read_image(frame(std::string("cl_") + method + ".exr", m + " --backend opencl"));
        const Image ref =
            read_image(frame(std::string("ref_") + method + ".exr", m + " --precision float"));
        const ImageComparison c = compare_images(cl, ref);
        std::printf(
            "%s: OpenCL against the reference in float: RMSE %.3g (bound %.2g), %.3f%% "
            "of pixels over 0.05 (bound 0%%)\n",
            method, c.rms_error, rmse_bound, 100 * c.visible_fraction);
        EXPECT_LE(c.rms_error, rmse_bound) << method;
        EXPECT_EQ(c.visible_fraction, 0.0) << method;
    }
}

TEST(OpenClRenderCli, DoublePrecisionOnOpenClIsBadInput) {
    test::TempDir dir;
    const fs::path out = dir.path() / "frame.exr";
    const test::CommandResult r = test::run_command(
        std::string(LBMTRACE_BINARY) + " render " + test::quoted(golden + "/scene.json") +
        " --volume " + test::quoted(golden + "/volume_0.vdb") +
        " --backend opencl --precision double --out " + test::quoted(out));
    std::printf("exit %d: %s", r.status, r.output.c_str());
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.output.find("--precision double"), std::string::npos);
    EXPECT_FALSE(fs::exists(out));
}

TEST(OpenClRenderCli, RayBothAgreesOnAGoldenPixelAndSaysSo) {
    const test::CommandResult r = test::run_command(
        std::string(LBMTRACE_BINARY) + " ray " + test::quoted(golden + "/scene.json") +
        " --volume " + test::quoted(golden + "/volume_0.vdb") +
        " --pixel 128,128 --backend both --precision float");
    std::printf("exit %d:\n%s", r.status, r.output.c_str());
    EXPECT_EQ(r.status, 0);
    EXPECT_NE(r.output.find("agree:"), std::string::npos);
    EXPECT_NE(r.output.find("| "), std::string::npos);  // side by side
    EXPECT_NE(r.output.find("opencl:"), std::string::npos);
}

TEST(OpenClRenderCli, RayOnOpenClPrintsTheDevicesLog) {
    const test::CommandResult r = test::run_command(
        std::string(LBMTRACE_BINARY) + " ray " + test::quoted(golden + "/scene.json") +
        " --volume " + test::quoted(golden + "/volume_0.vdb") +
        " --pixel 128,128 --backend opencl --json");
    EXPECT_EQ(r.status, 0);
    EXPECT_NE(r.output.find("\"kind\":\"camera_ray\""), std::string::npos);
    EXPECT_NE(r.output.find("\"kind\":\"dual_cell\""), std::string::npos);
    EXPECT_NE(r.output.find("\"kind\":\"radiance\""), std::string::npos);
}

}  // namespace
}  // namespace lbmtrace
