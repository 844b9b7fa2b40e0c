// The OpenCL renderer against the CPU reference (issue 4, "Cross-validation tests"):
// - every golden frame (trace, cast, mesh, look),
//   rendered by OpenCL from the golden's stored volume, against the golden EXR: RMSE within
//   a margin times the recorded float/double noise floor (2, or 16 for caustic frames whose
//   floor holds no flips; mesh frames 10x the RMSE measured on PoCL), at most 0.4% of pixels
//   over 0.05 (`lbmtrace golden --check --backend opencl`, one test per golden scene);
// - the device's photons against the reference's in float, path by path for a sample (the same
//   random numbers on both sides), and the two caustic maps texel by texel; the device's map
//   the same when its work-items take the photons in reverse;
// - the floor beyond the board: the plane in the outside colour, lit as the reference lights it;
// - ray logs of 100 pixels spread over each golden trace frame: the same events (kinds, levels,
//   dual cells, roots, hits) on both sides, t within 10x the measured (at most 1e-4 cells).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "common/ray_log.h"
#include "common/render_settings.h"
#include "common/scene.h"
#include "common/timing.h"
#include "common/vdb_io.h"
#include "gpu/cl/cl_renderer.h"
#include "reference/render/liquid_intersector.h"
#include "reference/render/photon_map.h"
#include "reference/render/tracer.h"
#include "tests/crossval/gpu_render_checks.h"
#include "tests/support/cli.h"
#include "tests/support/fill_fields.h"
#include "tests/support/scenes.h"
#include "tools/lbmtrace/golden_frames.h"
#include "tools/lbmtrace/render_input.h"

namespace lbmtrace {
namespace {

namespace fs = std::filesystem;
using test::golden_step;
using test::GoldenStep;

class GoldenOnOpenCl : public ::testing::TestWithParam<std::string> {};

TEST_P(GoldenOnOpenCl, FramesMatchTheGoldenWithinTheirNoiseFloor) {
    test::check_golden_on("opencl", GetParam());
}

TEST(GoldenOnOpenClFloatOnly, DropSplashFramesMatchTheGoldenWithoutDoubles) {
    // The path a device without cl_khr_fp64 takes (positions in float too), forced on PoCL.
    test::check_golden_on("opencl", "drop_splash", "LBMTRACE_CL_FLOAT_ONLY=1 ");
}

INSTANTIATE_TEST_SUITE_P(AllScenes, GoldenOnOpenCl,
                         ::testing::Values("drop_splash", "dam_break", "gas_bubble", "sphere"));

TEST(CausticMapOnOpenCl, MatchesTheReferencePhotonByPhoton) {
    test::check_caustic_map_photon_by_photon<gpu::ClRenderer>("OpenCL");
}

TEST(CausticMapOnOpenCl, IsTheSameWhateverTheOrderOfArrival) {
    // The device's work-items take the photons by index in one build and in reverse in the
    // other, so every texel's sum meets its photons in another order; fixed-point sums make the
    // maps bitwise equal anyway.
    const GoldenStep g = golden_step("gas_bubble", 600);
    gpu::ClRenderer first(g.settings, g.volume.values(), "", gpu::ClPhotonOrder::by_index);
    gpu::ClRenderer second(g.settings, g.volume.values(), "", gpu::ClPhotonOrder::reversed);
    test::check_same_photon_map(first, second, "OpenCL");
}

using test::beyond_the_board_settings;

TEST(FloorOnOpenCl, BeyondTheBoardIsThePlaneInTheOutsideColor) {
    // chessboard.outside_color is the floor plane beyond the board (issue 10, part 7): unlit,
    // every pixel of this view is that colour; lit, the frame is the reference's.
    const render::Volume<float> sphere =
        test::sphere_fill_volume<float>(glm::ivec3(32), glm::dvec3(16.0), 10.0);
    const RenderSettings unlit = beyond_the_board_settings("unlit");
    gpu::ClRenderer device(unlit, sphere.values());
    const Image image = device.render();
    int outside_colored = 0;
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 16; ++x) {
            bool same = true;
            for (int c = 0; c < 3; ++c)
                same = same && image.pixels[image.index(x, y, c)] ==
                                   float(unlit.chessboard.outside_color[c]);
            outside_colored += same;
        }
    const RayRecording record = device.record(8, 8);
    const auto floor_hit =
        std::find_if(record.events.begin(), record.events.end(),
                     [](const RayEvent& e) { return e.kind == RayEventKind::floor_hit; });

    const RenderSettings lit = beyond_the_board_settings("lit");
    gpu::ClRenderer lit_device(lit, sphere.values());
    const render::Tracer<float> reference(lit, render::Volume<float>(sphere));
    const Image a = lit_device.render(), b = reference.render();
    double worst = 0.0, brightest = 0.0;
    for (std::size_t i = 0; i < a.pixels.size(); ++i) {
        worst = std::max(worst, double(std::abs(a.pixels[i] - b.pixels[i])));
        brightest = std::max(brightest, double(b.pixels[i]));
    }
    // Both sides compute the shading in float, in their own order: a few ulps apart. The bound
    // is 4 ulps (2^-23 relative) of the brightest value.
    const double bound = 4 * std::ldexp(brightest, -23);
    std::printf(
        "beyond the board on OpenCL: %d of 256 pixels exactly the outside colour (bound: all); "
        "lit, max |OpenCL - reference| %.3g of a brightest %.3g (bound %.3g: 4 float ulps)\n",
        outside_colored, worst, brightest, bound);
    EXPECT_EQ(outside_colored, 256);
    ASSERT_NE(floor_hit, record.events.end());
    EXPECT_EQ(floor_hit->color, unlit.chessboard.outside_color);
    EXPECT_GT(brightest, 0.0);
    EXPECT_LE(worst, bound);
}

class RayLogsOnOpenCl : public ::testing::TestWithParam<std::pair<std::string, int>> {};

// Against the reference in float. (Against the reference in double the bound cannot hold: the
// reference's own float build parts from its double build by more than 1e-4 on 3 to 14% of
// these pixels, where a ray crosses a dual-cell face at a grazing angle after a few
// refractions.)
TEST_P(RayLogsOnOpenCl, HundredPixelsFollowTheSamePath) {
    test::check_ray_logs<gpu::ClRenderer>(GetParam().first, GetParam().second, "opencl");
}

INSTANTIATE_TEST_SUITE_P(GoldenTraceFrames, RayLogsOnOpenCl, test::golden_trace_steps(),
                         test::golden_step_name);

}  // namespace
}  // namespace lbmtrace
