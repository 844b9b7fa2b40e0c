// The OpenCL backend from the command line: a device that does not exist is bad input (exit 2)
// with a message that names it and lists what exists.
#include <string>

#include <gtest/gtest.h>

#include "tests/support/cli.h"

namespace lbmtrace {
namespace {

TEST(OpenClCli, UnknownDeviceExitsTwoWithAClearMessage) {
    test::TempDir dir;
    const std::string scene = LBMTRACE_SOURCE_DIR "/golden/drop_splash/scene.json";
    const test::CommandResult r =
        test::run_command(std::string(LBMTRACE_BINARY) + " simulate " + test::quoted(scene) +
                          " --cells 16 --steps 1 --backend opencl --device nosuchdevice --out " +
                          test::quoted(dir.path() / "out"));
    std::printf("exit %d, output:\n%s", r.status, r.output.c_str());
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.output.find("nosuchdevice"), std::string::npos);
    EXPECT_NE(r.output.find("no OpenCL device matches"), std::string::npos);
}

TEST(OpenClCli, NoOpenClPlatformExitsTwoWithAClearMessage) {
    test::TempDir dir;
    const std::string scene = LBMTRACE_SOURCE_DIR "/golden/drop_splash/scene.json";
    // The ICD loader (ocl-icd) reads its vendor list from OCL_ICD_VENDORS: an empty folder
    // hides every platform.
    const test::CommandResult r = test::run_command(
        "OCL_ICD_VENDORS=" + test::quoted(dir.path()) + " " + std::string(LBMTRACE_BINARY) +
        " simulate " + test::quoted(scene) + " --cells 16 --steps 1 --backend opencl --out " +
        test::quoted(dir.path() / "out"));
    std::printf("exit %d, output:\n%s", r.status, r.output.c_str());
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.output.find("no OpenCL device found"), std::string::npos);
}

TEST(OpenClCli, SimulateWritesTheReferenceOutputs) {
    test::TempDir dir;
    const std::string scene = LBMTRACE_SOURCE_DIR "/golden/drop_splash/scene.json";
    const auto out = dir.path() / "out";
    const test::CommandResult r = test::run_command(
        std::string(LBMTRACE_BINARY) + " simulate " + test::quoted(scene) +
        " --cells 16 --steps 20 --every 10 --backend opencl --out " + test::quoted(out));
    std::printf("exit %d, output:\n%s", r.status, r.output.c_str());
    ASSERT_EQ(r.status, 0);
    for (const char* name : {"fill_000000.vdb", "fill_000010.vdb", "fill_000020.vdb", "stats.csv"})
        EXPECT_TRUE(std::filesystem::exists(out / name)) << name;
}

}  // namespace
}  // namespace lbmtrace
