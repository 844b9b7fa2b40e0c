// The GL renderer (gpu/gl/gl_renderer.h, compute shaders on Mesa's llvmpipe in CI) against the CPU
// reference, with the checks and bounds the OpenCL port passes (gpu_render_checks.h): both are
// float implementations of the same specification, written apart from the reference:
// - every golden frame (trace, cast, mesh, look), rendered by GL from the golden's stored
//   volume, against the golden EXR (`lbmtrace golden --check --backend gl`);
// - the shader's photons against the reference's in float, path by path for a sample, and the
//   two caustic maps texel by texel; the map bitwise the same when the invocations take the
//   photons in reverse (integer atomics);
// - ray logs of 100 pixels spread over each golden trace frame, recorded by the trace shader.
#include <cstdio>
#include <filesystem>
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include "gpu/gl/gl_renderer.h"
#include "tests/crossval/gpu_render_checks.h"

namespace lbmtrace {
namespace {

namespace fs = std::filesystem;

class GoldenOnGl : public ::testing::TestWithParam<std::string> {};

TEST_P(GoldenOnGl, FramesMatchTheGoldenWithinTheirNoiseFloor) {
    test::check_golden_on("gl", GetParam());
}

INSTANTIATE_TEST_SUITE_P(AllScenes, GoldenOnGl,
                         ::testing::Values("drop_splash", "dam_break", "gas_bubble", "sphere"));

TEST(GoldenOnGlFloatOnly, SphereFramesMatchTheGoldenWithoutDoubles) {
    // The float path for positions (LBMTRACE_FLOAT_ONLY in the shaders), for a driver whose
    // doubles are missing or slow.
    test::check_golden_on("gl", "sphere", "LBMTRACE_GL_FLOAT_ONLY=1 ");
}

TEST(CausticMapOnGl, MatchesTheReferencePhotonByPhoton) {
    test::check_caustic_map_photon_by_photon<gpu::GlRenderer>("GL");
}

TEST(CausticMapOnGl, IsTheSameWhateverTheOrderOfArrival) {
    const test::GoldenStep g = test::golden_step("sphere", 0);
    gpu::GlRenderer first(g.settings, g.volume.values(), "", false);
    gpu::GlRenderer second(g.settings, g.volume.values(), "", true);
    test::check_same_photon_map(first, second, "GL");
}

class RayLogsOnGl : public ::testing::TestWithParam<std::pair<std::string, int>> {};

TEST_P(RayLogsOnGl, HundredPixelsFollowTheSamePath) {
    test::check_ray_logs<gpu::GlRenderer>(GetParam().first, GetParam().second, "gl");
}

INSTANTIATE_TEST_SUITE_P(GoldenTraceFrames, RayLogsOnGl, test::golden_trace_steps(),
                         test::golden_step_name);

TEST(RayOnAllBackends, TheThreeTracersAgreePairByPair) {
    // `lbmtrace ray --backend all`: reference (float), OpenCL and GL on one golden pixel whose
    // path refracts through the sphere, compared pair by pair.
    const test::CommandResult r = test::run_command(
        std::string(LBMTRACE_BINARY) + " ray " +
        test::quoted(fs::path(LBMTRACE_SOURCE_DIR) / "golden" / "sphere" / "scene.json") +
        " --step 0 --pixel 128,128 --backend all --precision float");
    std::printf("exit %d:\n%s", r.status, r.output.c_str());
    EXPECT_EQ(r.status, 0);
    for (const char* pair :
         {"reference | opencl: agree", "reference | gl: agree", "opencl | gl: agree"})
        EXPECT_NE(r.output.find(pair), std::string::npos) << pair;
}

}  // namespace
}  // namespace lbmtrace
