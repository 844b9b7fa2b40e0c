// --checkpoint-every and --resume: a run killed with SIGKILL at a random moment, or stopped by
// SIGINT or SIGTERM, goes on from its newest checkpoint to outputs equal to an uninterrupted
// run's, on the reference and on the OpenCL backend; a damaged or foreign checkpoint is
// refused with exit 2 and nothing written.
//
// Equal means byte for byte, but for what differs between any two runs: the 36-byte UUID that
// OpenVDB draws anew for each snapshot, the date in each EXR frame's header, and the mlups
// column of stats.csv (a wall-clock rate).
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "tests/support/cli.h"

namespace {

namespace fs = std::filesystem;
using lbmtrace::test::CommandResult;
using lbmtrace::test::run_command;

std::string read_bytes(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_bytes(const fs::path& path, const std::string& bytes) {
    std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

/// stats.csv without its mlups column (the 8th).
std::string without_mlups(const std::string& csv) {
    std::istringstream in(csv);
    std::string out;
    for (std::string line; std::getline(in, line);) {
        std::vector<std::string> fields;
        std::stringstream row(line);
        for (std::string field; std::getline(row, field, ',');) fields.push_back(field);
        if (fields.size() > 7) fields.erase(fields.begin() + 7);
        for (std::size_t i = 0; i < fields.size(); ++i) {
            if (i) out += ',';
            out += fields[i];
        }
        out += '\n';
    }
    return out;
}

/// The bytes of an output file as the comparison sees them: a snapshot without the UUID of
/// its header (magic 8, format 4, library version 8, grid offsets flag 1, then 36 bytes), an
/// EXR frame without the time it was written (attribute capDate: name, type, size, 19 chars).
std::string comparable(const fs::path& path) {
    std::string bytes = read_bytes(path);
    if (path.extension() == ".vdb" && bytes.size() > 57) bytes.replace(21, 36, 36, '-');
    const std::string date_attribute("capDate\0string\0", 15);
    const std::size_t date = bytes.find(date_attribute);
    if (path.extension() == ".exr" && date != std::string::npos &&
        date + date_attribute.size() + 4 + 19 <= bytes.size())
        bytes.replace(date + date_attribute.size() + 4, 19, 19, '-');
    if (path.filename() == "stats.csv") bytes = without_mlups(bytes);
    return bytes;
}

/// The output files of a run folder (not its checkpoints), by name.
std::map<std::string, fs::path> outputs(const fs::path& dir) {
    std::map<std::string, fs::path> files;
    for (const auto& entry : fs::directory_iterator(dir))
        if (entry.is_regular_file()) files[entry.path().filename().string()] = entry.path();
    return files;
}

/// Every output of `expected` is in `actual` with equal bytes (as comparable() sees them), and
/// `actual` has no other outputs.
void expect_same_outputs(const fs::path& expected, const fs::path& actual) {
    const auto want = outputs(expected), got = outputs(actual);
    int equal = 0;
    for (const auto& [name, path] : want) {
        const auto it = got.find(name);
        if (it == got.end()) {
            ADD_FAILURE() << name << " is missing from " << actual;
            continue;
        }
        const bool same = comparable(path) == comparable(it->second);
        EXPECT_TRUE(same) << name << " differs";
        equal += same;
    }
    std::printf("%d of %zu outputs equal to the uninterrupted run's (%zu written after resume)\n",
                equal, want.size(), got.size());
    EXPECT_EQ(got.size(), want.size());
}

/// Every file under `dir` (checkpoints too) with its bytes: to show that nothing changed.
std::map<std::string, std::string> folder_contents(const fs::path& dir) {
    std::map<std::string, std::string> files;
    for (const auto& entry : fs::recursive_directory_iterator(dir))
        if (entry.is_regular_file())
            files[fs::relative(entry.path(), dir).string()] = read_bytes(entry.path());
    return files;
}

std::vector<std::string> checkpoint_names(const fs::path& out) {
    std::vector<std::string> names;
    if (!fs::is_directory(out / "checkpoints")) return names;
    for (const auto& entry : fs::directory_iterator(out / "checkpoints"))
        names.push_back(entry.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
}

/// lbmtrace started in the background with its stdout and stderr in `log`.
pid_t start(const std::vector<std::string>& arguments, const fs::path& log) {
    const pid_t pid = fork();
    if (pid == 0) {
        const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        dup2(fd, 1);
        dup2(fd, 2);
        std::vector<char*> argv;
        static std::string binary = LBMTRACE_BINARY;
        argv.push_back(binary.data());
        for (const std::string& a : arguments) argv.push_back(const_cast<char*>(a.c_str()));
        argv.push_back(nullptr);
        execv(binary.c_str(), argv.data());
        _exit(127);
    }
    return pid;
}

/// The exit status, or 128 + the signal that ended it.
int wait_for(pid_t pid) {
    int status = 0;
    waitpid(pid, &status, 0);
    if (WIFEXITED(status)) return WEXITSTATUS(status);
    return WIFSIGNALED(status) ? 128 + WTERMSIG(status) : -1;
}

/// The step of the last row of stats.csv, or -1.
long last_output_step(const fs::path& out) {
    std::istringstream in(read_bytes(out / "stats.csv"));
    long step = -1;
    for (std::string line; std::getline(in, line);)
        if (!line.empty() && line[0] != 's') step = std::stol(line);
    return step;
}

class CheckpointCli : public ::testing::Test {
  protected:
    void SetUp() override {
        ASSERT_FALSE(tmp.path().empty());
        // gas_bubble at 24 cells: free surface, gravity and an enclosed bubble with its own
        // pressure, so the bubble state has to come back too.
        scene = tmp.path() / "bubble.json";
        fs::copy_file(fs::path(LBMTRACE_SOURCE_DIR) / "golden/gas_bubble/scene.json", scene);
    }

    /// simulate arguments: the scene at 24 cells, --steps steps, output every 40.
    std::vector<std::string> simulate_args(int steps, const std::vector<std::string>& more) const {
        std::vector<std::string> a = {
            "simulate", scene.string(),        "--quiet", "--threads", "2", "--cells", "24",
            "--steps",  std::to_string(steps), "--every", "40"};
        a.insert(a.end(), more.begin(), more.end());
        return a;
    }

    CommandResult lbmtrace(const std::vector<std::string>& arguments) const {
        std::string line = LBMTRACE_BINARY;
        for (const std::string& a : arguments) {
            line += ' ';  // appended piecewise: GCC 12 warns falsely (-Wrestrict) on " " + s
            line += lbmtrace::test::quoted(fs::path(a));
        }
        return run_command(line);
    }

    /// An uninterrupted run into `out`; returns its wall seconds.
    double uninterrupted(const std::vector<std::string>& arguments) const {
        const auto t0 = std::chrono::steady_clock::now();
        const CommandResult r = lbmtrace(arguments);
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        EXPECT_EQ(r.status, 0) << r.output;
        return seconds;
    }

    lbmtrace::test::TempDir tmp{"checkpoint_cli"};
    fs::path scene;
};

TEST_F(CheckpointCli, SigkillAtARandomMomentThenResumeEqualsUninterrupted) {
    const int steps = 800;
    const fs::path whole = tmp.path() / "whole", killed = tmp.path() / "killed";
    // The time it steps: from its first output (stats.csv appears) to its exit, without the
    // start-up, which varies with the machine's load.
    const auto stepping = [&](const fs::path& out, pid_t pid) {
        while (!fs::exists(out / "stats.csv") && waitpid(pid, nullptr, WNOHANG) == 0)
            std::this_thread::sleep_for(std::chrono::milliseconds(2));
        return std::chrono::steady_clock::now();
    };
    const pid_t first =
        start(simulate_args(steps, {"--out", whole.string(), "--checkpoint-every", "25"}),
              tmp.path() / "whole.log");
    const auto first_output = stepping(whole, first);
    ASSERT_EQ(wait_for(first), 0) << read_bytes(tmp.path() / "whole.log");
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - first_output).count();

    const char* given = std::getenv("LBMTRACE_TEST_SEED");
    const unsigned seed =
        given ? unsigned(std::strtoul(given, nullptr, 10)) : std::random_device{}();
    std::mt19937 random(seed);
    double delay = std::uniform_real_distribution<double>(0.2, 0.8)(random) * seconds;
    int status = 0;
    // A run that ends before the kill (the machine got faster than during the first run, as
    // a shared or sanitizer-slowed one does) is started again with half the delay.
    for (int attempt = 0; attempt < 4; ++attempt) {
        fs::remove_all(killed);
        const pid_t pid =
            start(simulate_args(steps, {"--out", killed.string(), "--checkpoint-every", "25"}),
                  tmp.path() / "killed.log");
        stepping(killed, pid);
        std::this_thread::sleep_for(std::chrono::duration<double>(delay));
        kill(pid, SIGKILL);
        status = wait_for(pid);
        if (status == 128 + SIGKILL) break;
        std::printf("the run ended (exit %d) before the kill at %.2f s; again at half that\n",
                    status, delay);
        delay /= 2;
    }
    const std::vector<std::string> left = checkpoint_names(killed);
    // The step it died in lies after its newest checkpoint and its last output row.
    const long newest = left.empty() ? -1 : std::stol(left.back().substr(5, 9));
    std::printf(
        "seed %u (LBMTRACE_TEST_SEED=%u repeats it): SIGKILL %.2f s into %.2f s of stepping, exit "
        "%d; it died after step %ld (newest checkpoint %ld, last stats.csv row %ld), %zu "
        "checkpoints left\n",
        seed, seed, delay, seconds, status, std::max(newest, last_output_step(killed)), newest,
        last_output_step(killed), left.size());
    ASSERT_EQ(status, 128 + SIGKILL)
        << "the run ended before the kill; " << read_bytes(tmp.path() / "killed.log");
    ASSERT_FALSE(left.empty());

    const CommandResult resumed =
        lbmtrace(simulate_args(steps, {"--resume", killed.string(), "--checkpoint-every", "25"}));
    std::printf("%s", resumed.output.c_str());
    ASSERT_EQ(resumed.status, 0);
    expect_same_outputs(whole, killed);
}

TEST_F(CheckpointCli, KeepsTheNewestTwoCheckpoints) {
    const fs::path out = tmp.path() / "out";
    uninterrupted(simulate_args(100, {"--out", out.string(), "--checkpoint-every", "30"}));
    const std::vector<std::string> names = checkpoint_names(out);
    std::printf("checkpoints after 100 steps, one every 30: %zu (%s ...)\n", names.size(),
                names.empty() ? "" : names.front().c_str());
    EXPECT_EQ(names, (std::vector<std::string>{"step_000000060.ckpt", "step_000000090.ckpt"}));
}

TEST_F(CheckpointCli, SigintStopsSimulateWithALastCheckpointAndResumeFinishesEqual) {
    const int steps = 800;
    const fs::path whole = tmp.path() / "whole", stopped = tmp.path() / "stopped";
    // Checkpoints every 1000 steps: the one the signal writes is the one that comes back.
    uninterrupted(simulate_args(steps, {"--out", whole.string(), "--checkpoint-every", "1000"}));
    const fs::path log = tmp.path() / "stopped.log";
    const pid_t pid =
        start(simulate_args(steps, {"--out", stopped.string(), "--checkpoint-every", "1000"}), log);
    while (last_output_step(stopped) < 40 && waitpid(pid, nullptr, WNOHANG) == 0)
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    kill(pid, SIGINT);
    const int status = wait_for(pid);
    const std::string message = read_bytes(log);
    const std::vector<std::string> left = checkpoint_names(stopped);
    std::printf("SIGINT: exit %d (expected 130); %s; checkpoints: %s\n", status, message.c_str(),
                left.empty() ? "none" : left.back().c_str());
    ASSERT_EQ(status, 130);
    EXPECT_NE(message.find("stopped by SIGINT after step"), std::string::npos);
    ASSERT_EQ(left.size(), 1u);
    EXPECT_NE(left.back(), "step_000001000.ckpt");

    const CommandResult resumed = lbmtrace(
        simulate_args(steps, {"--resume", stopped.string(), "--checkpoint-every", "1000"}));
    std::printf("%s", resumed.output.c_str());
    ASSERT_EQ(resumed.status, 0);
    expect_same_outputs(whole, stopped);
}

TEST_F(CheckpointCli, SigtermStopsRunWithALastCheckpointAndResumeFinishesEqual) {
    // `run` renders too: frames, and a contact sheet whose earlier tiles come from the
    // checkpoint.
    const fs::path whole = tmp.path() / "whole", stopped = tmp.path() / "stopped";
    const auto args = [&](const std::vector<std::string>& more) {
        std::vector<std::string> a = {"run",     scene.string(),
                                      "--quiet", "--threads",
                                      "2",       "--cells",
                                      "24",      "--steps",
                                      "240",     "--every",
                                      "40",      "--spp",
                                      "1",       "--checkpoint-every",
                                      "1000"};
        a.insert(a.end(), more.begin(), more.end());
        return a;
    };
    uninterrupted(args({"--out", whole.string()}));
    const fs::path log = tmp.path() / "stopped.log";
    const pid_t pid = start(args({"--out", stopped.string()}), log);
    while (last_output_step(stopped) < 80 && waitpid(pid, nullptr, WNOHANG) == 0)
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    kill(pid, SIGTERM);
    const int status = wait_for(pid);
    const std::string message = read_bytes(log);
    std::printf("SIGTERM: exit %d (expected 143); %s", status, message.c_str());
    ASSERT_EQ(status, 143);
    EXPECT_NE(message.find("stopped by SIGTERM after step"), std::string::npos);
    EXPECT_TRUE(fs::exists(stopped / "contact_sheet.png"));  // of the frames so far

    const CommandResult resumed = lbmtrace(args({"--resume", stopped.string()}));
    std::printf("%s", resumed.output.c_str());
    ASSERT_EQ(resumed.status, 0);
    expect_same_outputs(whole, stopped);
}

TEST_F(CheckpointCli, OpenclResumeEqualsUninterruptedAndOtherBackendIsRefused) {
    const fs::path whole = tmp.path() / "whole", cut = tmp.path() / "cut";
    uninterrupted(simulate_args(100, {"--out", whole.string(), "--backend", "opencl"}));
    uninterrupted(simulate_args(
        100, {"--out", cut.string(), "--backend", "opencl", "--checkpoint-every", "60"}));
    // What a run killed after step 60 leaves: its checkpoint, and no outputs past step 40.
    fs::remove(cut / "fill_000080.vdb");
    fs::remove(cut / "fill_000100.vdb");
    ASSERT_EQ(checkpoint_names(cut), std::vector<std::string>{"step_000000060.ckpt"});

    const auto before = folder_contents(cut);
    const CommandResult reference = lbmtrace(simulate_args(100, {"--resume", cut.string()}));
    std::printf("reference backend on an OpenCL checkpoint: exit %d: %s", reference.status,
                reference.output.c_str());
    EXPECT_EQ(reference.status, 2);
    EXPECT_NE(reference.output.find("backend is 'opencl on "), std::string::npos);
    EXPECT_TRUE(folder_contents(cut) == before) << "the folder changed";

    const CommandResult resumed =
        lbmtrace(simulate_args(100, {"--resume", cut.string(), "--backend", "opencl"}));
    std::printf("%s", resumed.output.c_str());
    ASSERT_EQ(resumed.status, 0);
    expect_same_outputs(whole, cut);
}

class DamagedCheckpoint : public CheckpointCli {
  protected:
    void SetUp() override {
        CheckpointCli::SetUp();
        whole = tmp.path() / "whole";
        done = tmp.path() / "done";
        uninterrupted(simulate_args(80, {"--out", whole.string()}));
        // The run to go on with: the same run, with its checkpoints of steps 30 and 60.
        uninterrupted(simulate_args(80, {"--out", done.string(), "--checkpoint-every", "30"}));
    }

    /// Resumes `done` as an 80-step run with `more`; expects exit 2 with `field` in the
    /// message and the folder unchanged.
    void expect_refused(const std::vector<std::string>& more, const std::string& field,
                        const fs::path& scene_file) {
        const auto before = folder_contents(done);
        std::vector<std::string> a = {
            "simulate", scene_file.string(), "--quiet",     "--cells",
            "24",       "--steps",           "80",          "--every",
            "40",       "--resume",          done.string(), "--checkpoint-every",
            "30"};
        a.insert(a.end(), more.begin(), more.end());
        const CommandResult r = lbmtrace(a);
        std::printf("exit %d: %s", r.status, r.output.c_str());
        EXPECT_EQ(r.status, 2);
        EXPECT_NE(r.output.find(field), std::string::npos) << "expected " << field;
        EXPECT_NE(r.output.find("checkpoint"), std::string::npos);
        EXPECT_TRUE(folder_contents(done) == before) << "the folder changed";
    }

    fs::path newest() const { return done / "checkpoints/step_000000060.ckpt"; }
    fs::path older() const { return done / "checkpoints/step_000000030.ckpt"; }

    fs::path whole, done;
};

TEST_F(DamagedCheckpoint, FlippedByteInBothIsRefused) {
    for (const fs::path& file : {newest(), older()}) {
        std::string bytes = read_bytes(file);
        bytes[bytes.size() / 2] ^= 0x10;
        write_bytes(file, bytes);
    }
    expect_refused({}, "checksum", scene);
}

TEST_F(DamagedCheckpoint, TruncatedBothIsRefused) {
    for (const fs::path& file : {newest(), older()}) {
        const std::string bytes = read_bytes(file);
        write_bytes(file, bytes.substr(0, bytes.size() - 100));
    }
    expect_refused({}, "no valid checkpoint", scene);
}

TEST_F(DamagedCheckpoint, OtherSceneIsRefused) {
    std::string text = read_bytes(scene);
    const std::size_t at = text.find("\"tau\": 0.6");
    ASSERT_NE(at, std::string::npos);
    text.replace(at, 10, "\"tau\": 0.61");
    const fs::path other = tmp.path() / "other.json";
    write_bytes(other, text);
    expect_refused({}, "scene_hash", other);
}

TEST_F(DamagedCheckpoint, OtherPrecisionIsRefused) {
    expect_refused({"--precision", "double"}, "precision is 'float', this run's is 'double'",
                   scene);
}

TEST_F(DamagedCheckpoint, DamagedNewestFallsBackToTheOlderAndFinishesEqual) {
    std::string bytes = read_bytes(newest());
    bytes[bytes.size() - 3] ^= 0x01;
    write_bytes(newest(), bytes);
    // The same scene reformatted: its canonical content, not its bytes, is what must match.
    const fs::path reformatted = tmp.path() / "reformatted.json";
    write_bytes(reformatted, "\n\n" + read_bytes(scene) + "\n");
    const CommandResult r =
        lbmtrace({"simulate", reformatted.string(), "--cells", "24", "--steps", "80", "--every",
                  "40", "--resume", done.string(), "--checkpoint-every", "30"});
    std::printf("exit %d: %s", r.status, r.output.c_str());
    ASSERT_EQ(r.status, 0);
    EXPECT_NE(r.output.find("checksum"), std::string::npos);
    EXPECT_NE(r.output.find("step_000000060.ckpt"), std::string::npos);
    EXPECT_NE(r.output.find("at step 30"), std::string::npos);
    expect_same_outputs(whole, done);
}

}  // namespace
