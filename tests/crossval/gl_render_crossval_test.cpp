// The GL renderer (gpu/gl/gl_renderer.h, compute shaders on Mesa's llvmpipe in CI) against the CPU
// reference, with the checks and bounds the OpenCL port passes (gpu_render_checks.h): both are
// float implementations of the same specification, written apart from the reference:
// - every golden trace, cast and look frame, rendered by GL from the golden's stored volume,
//   against the golden EXR (`lbmtrace golden --check --backend gl`; mesh frames are skipped until
//   the GL HistoPyramid exists, and the command says so);
// - the shader's photons against the reference's in float, path by path for a sample, and the
//   two caustic maps texel by texel; the map bitwise the same when the invocations take the
//   photons in reverse (integer atomics);
// - ray logs of 100 pixels spread over each golden trace frame, recorded by the trace shader.
#include <cstdio>
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include "gpu/gl/gl_renderer.h"
#include "tests/crossval/gpu_render_checks.h"

namespace lbmtrace {
namespace {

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
    ASSERT_NE(first.caustic_map(), nullptr);
    ASSERT_NE(second.caustic_map(), nullptr);
    std::size_t differ = 0, lit = 0;
    for (std::size_t t = 0; t < first.caustic_map()->values().size(); ++t) {
        differ += first.caustic_map()->values()[t] != second.caustic_map()->values()[t];
        lit += first.caustic_map()->values()[t] != glm::dvec3(0.0);
    }
    std::printf("GL photons by index and reversed: %zu of %zu texels differ (%zu lit; bound 0)\n",
                differ, first.caustic_map()->values().size(), lit);
    EXPECT_GT(lit, 0u);
    EXPECT_EQ(differ, 0u);
    EXPECT_EQ(first.photon_stats().on_floor, second.photon_stats().on_floor);
}

class RayLogsOnGl : public ::testing::TestWithParam<std::pair<std::string, int>> {};

TEST_P(RayLogsOnGl, HundredPixelsFollowTheSamePath) {
    test::check_ray_logs<gpu::GlRenderer>(GetParam().first, GetParam().second, "gl");
}

INSTANTIATE_TEST_SUITE_P(GoldenTraceFrames, RayLogsOnGl,
                         ::testing::Values(std::pair{std::string("drop_splash"), 500},
                                           std::pair{std::string("drop_splash"), 700},
                                           std::pair{std::string("dam_break"), 600},
                                           std::pair{std::string("gas_bubble"), 600},
                                           std::pair{std::string("sphere"), 0}),
                         [](const auto& info) {
                             return info.param.first + "_" + std::to_string(info.param.second);
                         });

}  // namespace
}  // namespace lbmtrace
