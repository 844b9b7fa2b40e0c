// run_in_child_process: the child's bytes come back in order, its errors keep their kind and
// message, and a child that dies is reported with the stage it last named, not passed on.
#include "common/child_process.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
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

// A reader that loops forever on a corrupt file: the child is killed at the limit and reaped
// (no zombie left), and the parent hears of it with the stage the child last named.
TEST(ChildProcess, AChildPastItsTimeLimitIsKilled) {
    using namespace std::chrono;
    const auto limit = milliseconds(300);
    const auto start = steady_clock::now();
    try {
        lbmtrace::run_in_child_process(
            [](ChildOutput&, ChildStage& stage) {
                stage.set("grid 'fill'");
                for (;;) ::pause();
            },
            limit);
        FAIL() << "nothing thrown";
    } catch (const lbmtrace::ChildProcessDied& e) {
        const double seconds = duration<double>(steady_clock::now() - start).count();
        // Bound: the limit plus the poll interval (10 ms) and a fork, with a 0.5 s margin for
        // a loaded 2-core machine.
        std::printf("  how: %s; stage: %s; returned after %.3f s (limit 0.3 s, bound 0.8 s)\n",
                    e.how.c_str(), e.stage.c_str(), seconds);
        EXPECT_EQ(e.stage, "grid 'fill'");
        EXPECT_NE(e.how.find("did not finish within 0.3 s"), std::string::npos) << e.how;
        EXPECT_GE(seconds, 0.3);
        EXPECT_LE(seconds, 0.8);
    }
    errno = 0;
    EXPECT_EQ(::waitpid(-1, nullptr, WNOHANG), -1) << "a child process was left unreaped";
    EXPECT_EQ(errno, ECHILD);
}

}  // namespace
