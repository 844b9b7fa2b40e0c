// run_in_child_process: the child's bytes come back in order, its errors keep their kind and
// message, and a child that dies is reported with the stage it last named, not passed on.
#include "common/child_process.h"

#include <csignal>
#include <cstdlib>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "common/errors.h"

namespace {

using lbmtrace::ChildInput;
using lbmtrace::ChildOutput;
using lbmtrace::ChildStage;

TEST(ChildProcess, ResultBytesComeBackInOrder) {
    const std::vector<float> values = {1.0f, -2.5f, 3.25f};
    const std::string bytes = lbmtrace::run_in_child_process([&](ChildOutput& out, ChildStage&) {
        out.value(42);
        out.text("fill");
        out.values(values);
        out.values(std::vector<double>{});
    });
    ChildInput in(bytes);
    EXPECT_EQ(in.value<int>(), 42);
    EXPECT_EQ(in.text(), "fill");
    EXPECT_EQ(in.values<float>(), values);
    EXPECT_TRUE(in.values<double>().empty());
    EXPECT_THROW(in.value<int>(), std::runtime_error);  // nothing more was written
}

TEST(ChildProcess, InputErrorKeepsItsKindAndMessage) {
    try {
        lbmtrace::run_in_child_process([](ChildOutput&, ChildStage&) {
            throw lbmtrace::InputError("x.vdb: grid 'fill' holds nan at voxel (1, 2, 3)");
        });
        FAIL() << "nothing thrown";
    } catch (const lbmtrace::InputError& e) {
        EXPECT_STREQ(e.what(), "x.vdb: grid 'fill' holds nan at voxel (1, 2, 3)");
    }
    EXPECT_THROW(lbmtrace::run_in_child_process(
                     [](ChildOutput&, ChildStage&) { throw std::logic_error("other"); }),
                 std::runtime_error);
}

TEST(ChildProcess, ADyingChildIsReportedWithItsStage) {
    try {
        lbmtrace::run_in_child_process([](ChildOutput& out, ChildStage& stage) {
            out.value(1);  // a partial result must not be taken for a whole one
            stage.set("grid 'density'");
            // The default action, as for a reader that corrupts memory: a sanitizer's handler
            // would turn the signal into a report and an exit status.
            std::signal(SIGSEGV, SIG_DFL);
            std::raise(SIGSEGV);
        });
        FAIL() << "nothing thrown";
    } catch (const lbmtrace::ChildProcessDied& e) {
        std::printf("  how: %s; stage: %s\n", e.how.c_str(), e.stage.c_str());
        EXPECT_EQ(e.stage, "grid 'density'");
        EXPECT_NE(e.how.find("signal 11"), std::string::npos) << e.how;
        EXPECT_NE(e.how.find("SIGSEGV"), std::string::npos) << e.how;
    }
    try {
        lbmtrace::run_in_child_process([](ChildOutput&, ChildStage&) { std::_Exit(3); });
        FAIL() << "nothing thrown";
    } catch (const lbmtrace::ChildProcessDied& e) {
        EXPECT_TRUE(e.stage.empty()) << e.stage;
        EXPECT_NE(e.how.find("exited with status 3"), std::string::npos) << e.how;
    }
}

}  // namespace
