// The GL renderer (gpu/gl/gl_renderer.h, compute shaders on Mesa's llvmpipe in CI) against the CPU
// reference, with the checks and bounds the OpenCL port passes (gpu_render_checks.h): both are
// float implementations of the same specification, written apart from the reference:
// - every golden frame (trace, cast, mesh, look), rendered by GL from the golden's stored
//   volume, against the golden EXR (`lbmtrace golden --check --backend gl`);
// - the shader's photons against the reference's in float, path by path for a sample, and the
//   two caustic maps texel by texel; the map bitwise the same when the invocations take the
//   photons in reverse (integer atomics);
// - ray logs of 100 pixels spread over each golden trace frame, recorded by the trace shader;
// - the fill levels read from a 3D texture give the storage buffer's frames bit for bit.
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include "common/errors.h"
#include "common/scoped_environment.h"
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

TEST(FillTextureOnGl, FramesAreTheStorageBuffersBitForBit) {
    // LBMTRACE_GL_FILL=texture (the default off llvmpipe) reads the fill levels with texelFetch
    // from an R32F 3D texture and the min/max grid from an RG32F one that build_min_max.comp
    // writes as an image: the same floats, so every method's frame is the buffers' exactly (mesh
    // reads the fill only to ask whether a point lies in the liquid; trace, its photons and
    // viewspace walk the min/max grid).
    const test::GoldenStep g = test::golden_step("drop_splash", 700);
    for (const SurfaceMethod method : {SurfaceMethod::trace, SurfaceMethod::cast,
                                       SurfaceMethod::mesh, SurfaceMethod::viewspace}) {
        RenderSettings settings = g.settings;
        settings.tracer.method = method;
        settings.camera.width = settings.camera.height = 96;
        settings.camera.samples_per_pixel = 1;
        settings.caustics.enabled = method == SurfaceMethod::trace;  // the photon tracer too
        settings.caustics.photons = 1 << 14;
        std::vector<Image> frames;
        for (const char* mode : {"texture", "buffer"}) {
            const ScopedEnvironment fill("LBMTRACE_GL_FILL", mode);
            gpu::GlRenderer gl(settings, g.volume.values());
            EXPECT_EQ(gl.fill_in_texture(), std::string(mode) == "texture");
            frames.push_back(gl.render());
        }
        const std::size_t n = frames[0].pixels.size();
        std::size_t differ = 0;
        for (std::size_t i = 0; i < n; ++i)
            differ += std::memcmp(&frames[0].pixels[i], &frames[1].pixels[i], sizeof(float)) != 0;
        std::printf("%s: %zu of %zu values differ between the texture and the buffer (bound 0)\n",
                    surface_method_name(method), differ, n);
        EXPECT_EQ(differ, 0u) << surface_method_name(method);
    }
    const ScopedEnvironment neither("LBMTRACE_GL_FILL", "neither");
    const test::GoldenStep s = test::golden_step("sphere", 0);
    EXPECT_THROW(gpu::GlRenderer(s.settings, s.volume.values()), InputError);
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
