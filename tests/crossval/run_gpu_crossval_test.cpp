// `lbmtrace run --backend gpu` (issue 11, the paper's whole pipeline: the simulation in OpenCL,
// every frame by the GL tracer) against `lbmtrace run` (the CPU reference simulation in float,
// frames by the double-precision reference tracer) on drop_splash at 48^3, at three steps. Each
// frame is gated as `golden --check --backend gl` gates a golden frame, with the floor measured
// here: the reference float tracer's frame of the reference run's snapshot against its double
// frame. RMSE over the pixels within 0.05 at most 2x that floor's RMSE (16x for a floor without
// flips, whose caustic map the port traces itself; at least a float's rounding of 1), and the
// share of pixels over 0.05 at most 2x the floor's share (at least the golden gate's 0.4%).
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#include <gtest/gtest.h>

#include "common/image_io.h"
#include "common/render_settings.h"
#include "common/scene.h"
#include "common/vdb_io.h"
#include "reference/render/tracer.h"
#include "tests/support/cli.h"
#include "tools/lbmtrace/render_input.h"

namespace lbmtrace {
namespace {

namespace fs = std::filesystem;

/// RMSE over the pixels whose largest channel difference is at most 0.05, and their share over.
struct FrameDifference {
    double rmse = 0, visible = 0;
};
FrameDifference difference(const Image& a, const Image& b) {
    double sum = 0;
    std::int64_t values = 0, over = 0;
    for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x) {
            double largest = 0, squares = 0;
            for (int c = 0; c < 3; ++c) {
                const double d = double(a.pixels[a.index(x, y, c)]) - b.pixels[b.index(x, y, c)];
                largest = std::max(largest, std::abs(d));
                squares += d * d;
            }
            if (largest > 0.05) {
                ++over;
                continue;
            }
            sum += squares;
            values += 3;
        }
    return {values ? std::sqrt(sum / double(values)) : 0.0, double(over) / (a.width * a.height)};
}

double rmse_all(const Image& a, const Image& b) {
    double sum = 0;
    for (std::size_t i = 0; i < a.pixels.size(); ++i) {
        const double d = double(a.pixels[i]) - b.pixels[i];
        sum += d * d;
    }
    return std::sqrt(sum / double(a.pixels.size()));
}

TEST(RunOnGpu, DropSplashFramesMatchTheReferenceRunsWithinTheirNoiseFloor) {
    const fs::path scene_file =
        fs::path(LBMTRACE_SOURCE_DIR) / "golden" / "drop_splash" / "scene.json";
    const fs::path dir =
        fs::temp_directory_path() / ("lbmtrace_run_gpu_" + std::to_string(getpid()));
    fs::remove_all(dir);
    const std::string args = " --cells 48 --steps 600 --every 300 --out ";
    for (const std::string backend : {"reference", "gpu"}) {
        // The gpu run's summary (not --quiet) measures the hand-over of the fill to GL.
        const test::CommandResult r = test::run_command(
            std::string(LBMTRACE_BINARY) + " run " + test::quoted(scene_file) + " --backend " +
            backend + (backend == "gpu" ? "" : " --quiet") + args + test::quoted(dir / backend));
        ASSERT_EQ(r.status, 0) << backend << ":\n" << r.output;
        if (backend != "gpu") continue;
        const std::size_t at = r.output.find("hand-over OpenCL to GL by host copy, per frame: ");
        ASSERT_NE(at, std::string::npos) << r.output;
        std::printf("%s", r.output.substr(at, r.output.find('\n', at) + 1 - at).c_str());
        EXPECT_NE(r.output.find("cl_khr_gl_sharing", at), std::string::npos);
    }
    const Scene scene = rescale(load_scene(scene_file), 48);
    const RenderSettings settings = parse_render_settings(scene);
    for (const char* step : {"000000", "000300", "000600"}) {
        const Image reference =
            read_image(dir / "reference" / (std::string("frame_") + step + ".exr"));
        const Image gpu = read_image(dir / "gpu" / (std::string("frame_") + step + ".exr"));
        // The floor: the reference float tracer on the reference run's snapshot.
        const Snapshot snapshot =
            read_snapshot(dir / "reference" / (std::string("fill_") + step + ".vdb"));
        std::optional<render::Volume<float>> volume;
        if (settings.needs_liquid_tracing())
            volume.emplace(cli::liquid_volume<float>(scene, settings, snapshot, ""));
        const Image in_float = render::Tracer<float>(settings, std::move(volume)).render();
        const double floor = rmse_all(in_float, reference);
        const FrameDifference floor_diff = difference(in_float, reference);
        const bool caustics = settings.with_caustics() && settings.light.type != LightType::none;
        const double margin = caustics && floor_diff.visible == 0 ? 16.0 : 2.0;
        const double rmse_bound = margin * std::max(floor, 1.0 / (1 << 23));
        const double visible_bound = std::max(4e-3, 2.0 * floor_diff.visible);
        const FrameDifference d = difference(gpu, reference);
        std::printf(
            "step %s: GPU pipeline against the reference run: RMSE %.3g without the pixels "
            "over 0.05 (bound %.3g: %.0fx the float noise floor %.3g), %.3f%% of pixels "
            "over 0.05 (bound %.3f%%: the floor's %.3f%%)\n",
            step, d.rmse, rmse_bound, margin, floor, 100 * d.visible, 100 * visible_bound,
            100 * floor_diff.visible);
        EXPECT_LE(d.rmse, rmse_bound) << step;
        EXPECT_LE(d.visible, visible_bound) << step;
    }
    fs::remove_all(dir);
}

TEST(RunOnGpu, DoublePrecisionIsRefusedBeforeAnythingIsWritten) {
    const fs::path out =
        fs::temp_directory_path() / ("lbmtrace_run_gpu_double_" + std::to_string(getpid()));
    const test::CommandResult r = test::run_command(
        std::string(LBMTRACE_BINARY) + " run " +
        test::quoted(fs::path(LBMTRACE_SOURCE_DIR) / "golden" / "drop_splash" / "scene.json") +
        " --backend gpu --precision double --cells 16 --steps 1 --out " + test::quoted(out));
    std::printf("exit %d: %s", r.status, r.output.c_str());
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.output.find("--precision double"), std::string::npos);
    EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace lbmtrace
