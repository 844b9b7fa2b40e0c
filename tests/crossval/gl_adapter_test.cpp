// The EGL/GL adapter (gpu/gl/gl_adapter.h) on this machine's driver (Mesa llvmpipe in CI): a
// headless 4.3+ core context with the limits the stages need, device choice and its errors, a
// compile error that names the file and line, buffers and a dispatch; the llvmpipe loop limit
// that the tracer's loop guard exists for; the guard's refusal; and `lbmtrace info`'s GL section.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "common/errors.h"
#include "gpu/gl/gl_adapter.h"
#include "gpu/gl/gl_shaders.h"
#include "tests/support/cli.h"

namespace lbmtrace {
namespace {

namespace fs = std::filesystem;

const std::string version_line = "#version 450\n";

TEST(GlAdapter, OpensAHeadlessCoreContextWithTheStagesLimits) {
    const GlContext context("");
    const GlInfo& info = context.info();
    std::printf(
        "%s (EGL %s): %s / %s, %s, GLSL %s; 3D texture %d, SSBO %lld bytes, %d "
        "invocations a group\n",
        info.display.c_str(), info.egl_version.c_str(), info.vendor.c_str(), info.renderer.c_str(),
        info.version.c_str(), info.glsl_version.c_str(), info.max_3d_texture_size,
        (long long)info.max_ssbo_bytes, info.max_work_group_invocations);
    // GL 4.3's minimums: compute shaders with 1024 invocations a group, 128 MiB storage blocks
    // (16 MiB in the spec; Mesa offers 128), 3D textures of 256^3 at least.
    ASSERT_GE(info.version.size(), 3u);
    const int major = info.version[0] - '0', minor = info.version[2] - '0';
    EXPECT_TRUE(major > 4 || (major == 4 && minor >= 3)) << info.version;
    EXPECT_GE(info.max_work_group_invocations, 1024);
    EXPECT_GE(info.max_ssbo_bytes, std::int64_t(16) << 20);
    EXPECT_GE(info.max_3d_texture_size, 256);
    EXPECT_TRUE(info.fp64);
}

TEST(GlAdapter, ADeviceIsChosenByIndexOrSurfacelessAndABadOneIsNamed) {
    EXPECT_NO_THROW(GlContext("surfaceless"));
    for (const char* bad : {"abc", "-1", "99"}) {
        try {
            GlContext context(bad);
            ADD_FAILURE() << "--device " << bad << " opened a context";
        } catch (const InputError& e) {
            std::printf("--device %s: %s\n", bad, e.what());
            EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
        }
    }
    setenv("LBMTRACE_GL_DEVICE", "abc", 1);
    try {
        GlContext context("");
        ADD_FAILURE() << "LBMTRACE_GL_DEVICE was not used";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("LBMTRACE_GL_DEVICE"), std::string::npos) << e.what();
    }
    EXPECT_NO_THROW(GlContext("surfaceless"));  // --device wins
    unsetenv("LBMTRACE_GL_DEVICE");
}

TEST(GlAdapter, ACompileErrorNamesTheFileAndLine) {
    GlContext context("");
    const std::vector<GlSource> parts = {{"gpu/gl/shaders/a.glsl",
                                          "float twice(float x) {\n"
                                          "    return 2.0 * x;\n}\n"},
                                         {"gpu/gl/shaders/b.comp",
                                          "layout(local_size_x = 1) in;\n"
                                          "void main() {\n    float y = undefined_name;\n}\n"}};
    try {
        context.compile("b.comp", version_line, parts);
        FAIL() << "a broken shader compiled";
    } catch (const std::runtime_error& e) {
        const std::string message = e.what();
        std::printf("%s\n", message.c_str());
        EXPECT_NE(message.find("gpu/gl/shaders/b.comp:3:"), std::string::npos);
        EXPECT_NE(message.find("undefined_name"), std::string::npos);  // the driver's log
    }
}

TEST(GlAdapter, BuffersRoundTripThroughADispatch) {
    GlContext context("");
    const GlProgram program =
        context.compile("double.comp", version_line,
                        {{"double.comp",
                          "layout(local_size_x = 64) in;\n"
                          "layout(std430, binding = 0) buffer B { float v[]; };\n"
                          "void main() { uint i = gl_GlobalInvocationID.x;\n"
                          "    if (i < 1000u) v[i] = 2.0 * v[i] + 1.0; }\n"}});
    std::vector<float> values(1000);
    for (std::size_t i = 0; i < values.size(); ++i) values[i] = float(i);
    GlBuffer buffer = context.allocate(values.size() * sizeof(float), "the test values");
    context.write(buffer, values.data(), values.size() * sizeof(float));
    context.bind(buffer, 0);
    context.run(program, {16, 1, 1});
    std::vector<float> back(values.size());
    context.read(buffer, back.data(), back.size() * sizeof(float));
    int wrong = 0;
    for (std::size_t i = 0; i < values.size(); ++i) wrong += back[i] != 2.0f * float(i) + 1.0f;
    EXPECT_EQ(wrong, 0);
    EXPECT_THROW(context.read(buffer, back.data(), 8 * sizeof(float), 996 * sizeof(float)),
                 std::logic_error);
}

// Large buffers a context released are reused for its next allocation of the same size
// (gl_adapter.cpp, BufferPool: llvmpipe zeroes and faults in a new one at about 0.5 GB/s), as
// they are for allocate_unset and cleared for allocate; a buffer of another size is a new one.
TEST(GlAdapter, ALargeReleasedBufferIsReusedAsItIsOrCleared) {
    GlContext context("");
    const std::size_t words = std::size_t(8) << 20 >> 2;  // 8 MiB, over the pool's 4 MiB
    std::vector<std::uint32_t> pattern(words);
    for (std::size_t i = 0; i < words; ++i) pattern[i] = std::uint32_t(i * 2654435761u) | 1u;
    const auto unset_mismatches = [&](std::size_t bytes) {
        const GlBuffer buffer = context.allocate_unset(bytes, "the reused buffer");
        std::vector<std::uint32_t> back(bytes / 4);
        context.read(buffer, back.data(), bytes);
        std::size_t differing = 0;
        for (std::size_t i = 0; i < back.size(); ++i) differing += back[i] != pattern[i];
        return differing;
    };
    {
        GlBuffer first = context.allocate_unset(words * 4, "the first buffer");
        context.write(first, pattern.data(), words * 4);
    }
    // The same size: the first buffer, as it was left.
    const std::size_t kept = unset_mismatches(words * 4);
    {
        GlBuffer again = context.allocate_unset(words * 4, "the first buffer");
        context.write(again, pattern.data(), words * 4);
    }
    std::size_t nonzero = 0;
    {
        const GlBuffer cleared = context.allocate(words * 4, "a zeroed buffer");
        std::vector<std::uint32_t> back(words);
        context.read(cleared, back.data(), words * 4);
        for (const std::uint32_t w : back) nonzero += w != 0;
    }
    std::printf(
        "  8 MiB buffer reused: %zu words differ from what its last user wrote (bound 0); "
        "allocate() of it: %zu words not zero (bound 0)\n",
        kept, nonzero);
    EXPECT_EQ(kept, 0u);
    EXPECT_EQ(nonzero, 0u);
    if (context.info().renderer.find("llvmpipe") != std::string::npos) {
        // Another size is a new buffer, which llvmpipe zeroes: no word of the pattern in it.
        const std::size_t other = (words - 1024) * 4;
        EXPECT_EQ(unset_mismatches(other), other / 4);
    }
}

/// One work group of the compute shader `source` (named `name`), binding 0 a buffer of `words`
/// uints zeroed before, read back after.
std::vector<std::uint32_t> run_words(GlContext& context, const char* name,
                                     const std::string& header, std::vector<GlSource> sources,
                                     std::size_t words) {
    const GlProgram program = context.compile(name, header, std::move(sources));
    std::vector<std::uint32_t> n(words, 0);
    GlBuffer buffer = context.allocate(words * sizeof(std::uint32_t), "the counts");
    context.write(buffer, n.data(), words * sizeof(std::uint32_t));
    context.bind(buffer, 0);
    context.run(program, {1, 1, 1});
    context.read(buffer, n.data(), words * sizeof(std::uint32_t));
    return n;
}

// Why the tracer's shaders count their loops (gpu/gl/shaders/trace/base.glsl, "the loop
// guard"): llvmpipe ends every loop once 65534 iterations of all the loops have run (its
// LP_MAX_TGSI_LOOP_ITERATIONS is 65535), without a word. If a Mesa release lifts the limit, this
// test says so.
TEST(GlAdapter, LlvmpipeEndsAnInvocationsLoopsAfter65535Iterations) {
    GlContext context("");
    if (context.info().renderer.find("llvmpipe") == std::string::npos)
        GTEST_SKIP() << "not llvmpipe: " << context.info().renderer;
    const std::vector<std::uint32_t> n =
        run_words(context, "loops.comp", version_line,
                  {{"loops.comp",
                    "layout(local_size_x = 1) in;\n"
                    "layout(std430, binding = 0) buffer B { uint n[]; };\n"
                    "void main() { uint a = 0u, b = 0u;\n"
                    "    for (uint i = 0u; i < 50000u; ++i) a += 1u;\n"
                    "    for (uint i = 0u; i < 50000u; ++i) b += 1u;\n"
                    "    n[0] = a; n[1] = b; }\n"}},
                  2);
    std::printf("two loops of 50000 iterations on %s: %u and %u iterations ran (together %u)\n",
                context.info().renderer.c_str(), n[0], n[1], n[0] + n[1]);
    EXPECT_EQ(n[0], 50000u);
    EXPECT_LT(n[1], 50000u);
    EXPECT_LE(n[0] + n[1], 65536u);
}

// The limit counts a SIMD vector's iterations, not an invocation's: two invocations of one
// vector (8 lanes at 256 bits), each looping 40000 times in a loop of its own, are cut short
// together, though neither reached 65535. So the tracer's guard sums its invocations' counts
// over each vector's invocations (base.glsl).
TEST(GlAdapter, LlvmpipesLimitCountsTheVectorsIterationsNotTheLanes) {
    GlContext context("");
    if (context.info().renderer.find("llvmpipe") == std::string::npos)
        GTEST_SKIP() << "not llvmpipe: " << context.info().renderer;
    const std::vector<std::uint32_t> n =
        run_words(context, "lanes.comp", version_line,
                  {{"lanes.comp",
                    "layout(local_size_x = 8) in;\n"
                    "layout(std430, binding = 0) buffer B { uint n[]; };\n"
                    "void main() { uint lane = gl_LocalInvocationIndex, a = 0u, b = 0u;\n"
                    "    uint na = lane == 0u ? 40000u : 0u, nb = lane == 1u ? 40000u : 0u;\n"
                    "    for (uint i = 0u; i < na; ++i) a += 1u;\n"
                    "    for (uint i = 0u; i < nb; ++i) b += 1u;\n"
                    "    n[2u * lane] = a; n[2u * lane + 1u] = b; }\n"}},
                  16);
    std::printf("lane 0 looped %u of 40000 times, lane 1 %u of 40000, on %s\n", n[0], n[3],
                context.info().renderer.c_str());
    EXPECT_EQ(n[0], 40000u);
    EXPECT_LT(n[3], 40000u);  // the vector's 65535 were spent on both lanes' loops
}

// The tracer's own guard (gpu/gl/shaders/trace/base.glsl) on the same two lanes: each counts
// fewer than 65534 iterations of its own, their vector's sum reaches the limit, and the guard
// flags the vector's invocations.
/// One work group of 8 invocations of `body` (main's, between loop_guard_start() and
/// report_loop_ticks(), with `lane`), compiled with the tracer's base.glsl and its loop guard;
/// n[lane] is what the body leaves in `count`. Returns n and the guard buffer.
struct GuardRun {
    std::uint32_t n[8] = {};
    std::uint32_t guard[3] = {};
};
GuardRun run_guarded(GlContext& context, const std::string& body, int limit = 65534) {
    std::string base;
    for (const gpu::ShaderFile& file : gpu::gl_shader_files())
        if (std::string(file.path) == "trace/base.glsl") base = file.text;
    EXPECT_FALSE(base.empty());
    const GlProgram program = context.compile(
        "guard.comp",
        gpu::gl_trace_header() + "#define LOOP_GUARD 1\n#define LOOP_LIMIT " +
            std::to_string(limit) + "\n#define LOOP_LANES 8\n",
        {{"gpu/gl/shaders/trace/base.glsl", base},
         {"guard.comp",
          "layout(local_size_x = 8) in;\n"
          "layout(std430, binding = 0) buffer B { uint n[]; };\n"
          "void main() { loop_guard_start(); uint lane = gl_LocalInvocationIndex, count = 0u;\n" +
              body + "    n[lane] = count; report_loop_ticks(); }\n"}});
    GlBuffer counts = context.allocate(64 * sizeof(std::uint32_t), "the counts");
    GlBuffer guard = context.allocate(3 * sizeof(std::uint32_t), "the loop guard");
    const std::uint32_t sentinel = 2;  // as the renderer sets it
    context.write(guard, &sentinel, sizeof(sentinel), 2 * sizeof(std::uint32_t));
    context.bind(counts, 0);
    context.bind(guard, 16);
    context.run(program, {1, 1, 1});
    GuardRun r;
    context.read(counts, r.n, sizeof(r.n));
    context.read(guard, r.guard, sizeof(r.guard));
    return r;
}

TEST(GlAdapter, TheLoopGuardSumsTheVectorsInvocations) {
    GlContext context("");
    if (context.info().renderer.find("llvmpipe") == std::string::npos)
        GTEST_SKIP() << "not llvmpipe: " << context.info().renderer;
    const std::string two_lanes =
        "    uint na = lane == 0u ? 40000u : 0u, nb = lane == 1u ? 40000u : 0u;\n"
        "    for (uint i = 0u; i < na; ++i) LOOP_TICK;\n"
        "    for (uint i = 0u; i < nb; ++i) LOOP_TICK;\n"
        "    count = uint(g_loop_ticks);\n";
    const GuardRun r = run_guarded(context, two_lanes);
    // The renderer's guard: no limit on the sum, the sentinel alone.
    const GuardRun sentinel = run_guarded(context, two_lanes, 0);
    std::printf(
        "lanes counted %u and %u (each under 65534); the vector's sum %u, %u invocations "
        "flagged (bound: at least 1); by the sentinel alone %u (bound: at least 1)\n",
        r.n[0], r.n[1], r.guard[1], r.guard[0], sentinel.guard[0]);
    EXPECT_LT(r.n[0], 65534u);
    EXPECT_LT(r.n[1], 65534u);
    EXPECT_GE(r.guard[1], 65534u);
    EXPECT_GE(r.guard[0], 1u);
    EXPECT_GE(sentinel.guard[0], 1u);
}

// A pass of a loop in which no lane runs the body still counts for llvmpipe: an outer loop of
// 40000 iterations around an inner loop of zero trips (a count the compiler cannot see) is cut
// at 32768, while its lanes' ticks sum to that, under the limit. The sentinel loop of
// report_loop_ticks() finds the driver's count run out and flags the vector; a vector well under
// the limit is not flagged.
TEST(GlAdapter, TheLoopGuardsSentinelSeesACutTheSumMisses) {
    GlContext context("");
    if (context.info().renderer.find("llvmpipe") == std::string::npos)
        GTEST_SKIP() << "not llvmpipe: " << context.info().renderer;
    // Lane 0 loops `outer` times around an inner loop of n[32 + lane] = 0 trips.
    const auto nested = [&](unsigned outer) {
        return run_guarded(
            context,
            fmt::format("    uint na = lane == 0u ? {}u : 0u;\n"
                        "    for (uint i = 0u; i < na; ++i) {{ LOOP_TICK; ++count;\n"
                        "        for (uint j = 0u; j < n[32u + lane]; ++j) LOOP_TICK; }}\n",
                        outer));
    };
    const GuardRun cut = nested(40000), fine = nested(20000);  // sums limited at 65534
    std::printf(
        "outer loop of 40000 around zero-trip inner loops: ran %u, the vector's sum %u (under "
        "65534), %u invocations flagged (bound: at least 1); of 20000: ran %u, sum %u, %u "
        "flagged (bound 0)\n",
        cut.n[0], cut.guard[1], cut.guard[0], fine.n[0], fine.guard[1], fine.guard[0]);
    EXPECT_LT(cut.n[0], 40000u);      // the driver cut it
    EXPECT_LT(cut.guard[1], 65534u);  // and the sum alone does not see it
    EXPECT_GE(cut.guard[0], 1u);
    EXPECT_EQ(fine.n[0], 20000u);
    EXPECT_EQ(fine.guard[0], 0u);
}

TEST(GlAdapter, TheTracersLoopGuardRefusesAFrameAtTheLimit) {
    // A limit of 100 iterations (LBMTRACE_GL_LOOP_LIMIT, for this test) is reached by every pixel
    // that meets the sphere: the frame is refused, exit 2, and no image is written.
    const fs::path out = fs::temp_directory_path() / "lbmtrace_gl_loop_guard.exr";
    fs::remove(out);
    const test::CommandResult r = test::run_command(
        "LBMTRACE_GL_LOOP_LIMIT=100 " + std::string(LBMTRACE_BINARY) + " render " +
        test::quoted(fs::path(LBMTRACE_SOURCE_DIR) / "golden" / "sphere" / "scene.json") +
        " --step 0 --backend gl --out " + test::quoted(out));
    std::printf("exit %d: %s", r.status, r.output.c_str());
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.output.find("reached the limit of 100 loop iterations"), std::string::npos);
    EXPECT_FALSE(fs::exists(out));
}

TEST(GlAdapter, InfoPrintsTheContextAndItsLimits) {
    const test::CommandResult r = test::run_command(std::string(LBMTRACE_BINARY) + " info");
    std::printf("%s", r.output.c_str());
    EXPECT_EQ(r.status, 0);
    const std::size_t gl = r.output.find("OpenGL\n");
    ASSERT_NE(gl, std::string::npos);
    for (const char* row : {"display", "renderer", "version", "limits", "extensions"})
        EXPECT_NE(r.output.find(row, gl), std::string::npos) << row;
    EXPECT_EQ(r.output.find("error", gl), std::string::npos);
}

}  // namespace
}  // namespace lbmtrace
