// The OpenCL adapter: device choice by index, name and environment, and a kernel that does not
// compile reports the compiler's log.
#include <cstdlib>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "common/errors.h"
#include "gpu/cl/opencl_adapter.h"

namespace lbmtrace {
namespace {

TEST(OpenClAdapter, ChoosesDevicesByIndexNameAndEnvironment) {
    const auto devices = list_opencl_devices();
    ASSERT_FALSE(devices.empty()) << "crossval needs an OpenCL device (PoCL in CI)";
    const ClDeviceInfo& first = devices.front();
    std::printf("device 0: %s / %s (%s)\n", first.platform.c_str(), first.device.c_str(),
                first.version.c_str());
    EXPECT_EQ(choose_opencl_device("0").device, first.device);
    // Any part of "platform device", in any case.
    std::string part = first.device.substr(0, std::min<std::size_t>(first.device.size(), 6));
    for (char& c : part) c = char(std::toupper(static_cast<unsigned char>(c)));
    EXPECT_EQ(choose_opencl_device(part).device, first.device);
    EXPECT_THROW(choose_opencl_device(std::to_string(devices.size())), InputError);
    EXPECT_THROW(choose_opencl_device("no such device anywhere"), InputError);

    setenv("LBMTRACE_CL_DEVICE", "no such device anywhere", 1);
    try {
        choose_opencl_device("");
        ADD_FAILURE() << "LBMTRACE_CL_DEVICE was not used";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("LBMTRACE_CL_DEVICE"), std::string::npos) << e.what();
    }
    EXPECT_EQ(choose_opencl_device("0").device, first.device);  // --device wins
    unsetenv("LBMTRACE_CL_DEVICE");
}

TEST(OpenClAdapter, ACompileErrorCarriesTheBuildLog) {
    ClContext context("");
    const std::string source =
        "#line 1 \"broken.cl\"\n__kernel void k(__global float* a) {\n"
        "    a[0] = undefined_name;\n}\n";
    try {
        context.build("broken.cl", source);
        FAIL() << "a broken kernel built";
    } catch (const std::runtime_error& e) {
        const std::string message = e.what();
        std::printf("%s\n", message.c_str());
        EXPECT_NE(message.find("broken.cl"), std::string::npos);
        EXPECT_NE(message.find("undefined_name"), std::string::npos);  // the compiler's log
        EXPECT_NE(message.find("CL_BUILD_PROGRAM_FAILURE"), std::string::npos);
    }
}

}  // namespace
}  // namespace lbmtrace
