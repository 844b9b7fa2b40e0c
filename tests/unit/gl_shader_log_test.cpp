// The GL adapter's compile-log rewriting (gpu/gl/gl_adapter.h, name_shader_log): a driver's
// message about a line of the joined source names the file and the line within it, in each of
// the three formats seen (Mesa, NVIDIA, glslangValidator).
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "gpu/gl/gl_adapter.h"

namespace lbmtrace {
namespace {

// Three sources of 2, 3 and 2 lines: joined lines 1-2, 3-5, 6-7.
const std::vector<GlSource> sources = {{"header", "#version 450\n#define A 1\n"},
                                       {"trace/base.glsl", "a\nb\nc\n"},
                                       {"entry.comp", "d\ne\n"}};

TEST(GlShaderLog, MesaMessagesNameTheFileAndLine) {
    const std::string log = name_shader_log("0:4(7): error: syntax error\n", sources);
    EXPECT_EQ(log, "trace/base.glsl:2: error: syntax error\n");
    EXPECT_EQ(name_shader_log("0:1(1): warning: x\n", sources), "header:1: warning: x\n");
    EXPECT_EQ(name_shader_log("0:7(2): error: y\n", sources), "entry.comp:2: error: y\n");
}

TEST(GlShaderLog, NvidiaAndGlslangMessagesNameTheFileAndLine) {
    EXPECT_EQ(name_shader_log("0(6) : error C0000: z\n", sources),
              "entry.comp:1: error C0000: z\n");
    EXPECT_EQ(name_shader_log("ERROR: 0:5: 'q' : undeclared identifier\n", sources),
              "ERROR: trace/base.glsl:3: 'q' : undeclared identifier\n");
    EXPECT_EQ(name_shader_log("ERROR: /tmp/x.comp:2: 'r' : reserved\n", sources),
              "ERROR: header:2: 'r' : reserved\n");
}

TEST(GlShaderLog, OtherLinesAreLeftAsTheyAre) {
    const std::string log = "error: linking failed\n1 compilation errors.\n";
    EXPECT_EQ(name_shader_log(log, sources), log);
}

}  // namespace
}  // namespace lbmtrace
