// The GPU port is a second implementation: nothing under gpu/ may include from reference/.
// The build runs gpu/cmake/check_includes.cmake before lbmtrace_gpu compiles; these tests run
// the same script on the real gpu/ folder and on a folder with a planted violation, so the
// check is seen both to pass and to fail.
#include <gtest/gtest.h>

#include <string>

#include "tests/support/cli.h"

namespace lbmtrace {
namespace {

test::CommandResult check(const std::string& root) {
    return test::run_command(std::string(LBMTRACE_CMAKE) + " -DROOT=" + test::quoted(root) +
                             " -P " +
                             test::quoted(LBMTRACE_SOURCE_DIR "/gpu/cmake/check_includes.cmake"));
}

TEST(GpuIncludeCheck, TheGpuFolderIncludesNothingFromReference) {
    const test::CommandResult result = check(LBMTRACE_SOURCE_DIR "/gpu");
    EXPECT_EQ(result.status, 0) << result.output;
    EXPECT_NE(result.output.find("include nothing from reference/"), std::string::npos)
        << result.output;
}

TEST(GpuIncludeCheck, APlantedReferenceIncludeFails) {
    const test::CommandResult result =
        check(LBMTRACE_SOURCE_DIR "/tests/support/include_check/gpu");
    EXPECT_NE(result.status, 0) << result.output;
    EXPECT_NE(result.output.find("cl/planted.cpp: #include \"reference/lbm/simulation.h\""),
              std::string::npos)
        << result.output;
}

}  // namespace
}  // namespace lbmtrace
