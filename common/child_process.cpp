#include "common/child_process.h"

#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <thread>
#include <utility>

#include <fmt/format.h>
#include <tbb/task_arena.h>

#include "common/errors.h"

namespace lbmtrace {

namespace {

// The stage text lives in one shared page; longer texts are cut.
constexpr std::size_t stage_page_size = 4096;

// First byte of the result file: how the child's work ended. 0 means it never got there.
constexpr char result_ok = 'K';
constexpr char result_input_error = 'I';
constexpr char result_other_error = 'E';

std::runtime_error system_error(const char* what) {
    return std::runtime_error(fmt::format("{}: {}", what, std::strerror(errno)));
}

/// Owns a file descriptor.
class Descriptor {
  public:
    explicit Descriptor(int fd) : fd_(fd) {}
    ~Descriptor() {
        if (fd_ >= 0) ::close(fd_);
    }
    Descriptor(const Descriptor&) = delete;
    Descriptor& operator=(const Descriptor&) = delete;
    int get() const { return fd_; }

  private:
    int fd_;
};

/// Owns a shared anonymous mapping, which parent and child both see after fork.
class SharedPage {
  public:
    SharedPage() {
        page_ = ::mmap(nullptr, stage_page_size, PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS,
                       -1, 0);
        if (page_ == MAP_FAILED) throw system_error("mmap of the child's stage page");
        std::memset(page_, 0, stage_page_size);
    }
    ~SharedPage() { ::munmap(page_, stage_page_size); }
    SharedPage(const SharedPage&) = delete;
    SharedPage& operator=(const SharedPage&) = delete;
    char* data() const { return static_cast<char*>(page_); }

  private:
    void* page_;
};

void write_all(int fd, const void* data, std::size_t size) {
    const char* next = static_cast<const char*>(data);
    while (size > 0) {
        const ssize_t n = ::write(fd, next, size);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) throw system_error("writing the child's result");
        next += n;
        size -= std::size_t(n);
    }
}

/// The child: runs the work, writes the result after a status byte, and leaves with _exit.
[[noreturn]] void child_main(int fd, ChildStage& stage,
                             const std::function<void(ChildOutput&, ChildStage&)>& work) {
    char status = result_ok;
    std::string message;
    try {
        if (::lseek(fd, 1, SEEK_SET) != 1) throw system_error("lseek");
        // A crash here is what the child is for (a corrupt file inside a third-party reader):
        // it dies of the signal and the parent reports the file, also in a sanitizer build,
        // whose own handler would turn the expected crash into a report.
        std::signal(SIGSEGV, SIG_DFL);
        std::signal(SIGBUS, SIG_DFL);
        ChildOutput out(fd);
        // The fork has only this thread. An arena of one slot keeps every parallel loop in the
        // work (ours, or TBB's inside OpenVDB) on it, so no worker threads start in a process
        // forked from a threaded one.
        tbb::task_arena one_thread(1);
        one_thread.execute([&] { work(out, stage); });
    } catch (const InputError& e) {
        status = result_input_error;
        message = e.what();
    } catch (const std::exception& e) {
        status = result_other_error;
        message = e.what();
    } catch (...) {
        status = result_other_error;
        message = "unknown exception";
    }
    if (status != result_ok) {
        if (::ftruncate(fd, 1) != 0 || ::lseek(fd, 1, SEEK_SET) != 1) ::_exit(1);
        try {
            write_all(fd, message.data(), message.size());
        } catch (...) {
            ::_exit(1);
        }
    }
    // The status goes in last: a child that dies before this leaves 0 there.
    if (::pwrite(fd, &status, 1, 0) != 1) ::_exit(1);
    ::_exit(0);
}

std::string read_result(int fd) {
    struct stat info {};
    if (::fstat(fd, &info) != 0) throw system_error("fstat of the child's result");
    std::string bytes(std::size_t(info.st_size), '\0');
    std::size_t done = 0;
    while (done < bytes.size()) {
        const ssize_t n = ::pread(fd, bytes.data() + done, bytes.size() - done, off_t(done));
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) throw system_error("reading the child's result");
        done += std::size_t(n);
    }
    return bytes;
}

std::string death_text(int status) {
    if (WIFSIGNALED(status)) {
        const int signal = WTERMSIG(status);
        const char* name = ::sigabbrev_np(signal);
        return fmt::format("was killed by signal {} (SIG{}: {})", signal, name ? name : "?",
                           ::strsignal(signal));
    }
    if (WIFEXITED(status)) return fmt::format("exited with status {}", WEXITSTATUS(status));
    return fmt::format("ended with wait status {}", status);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Result bytes

void ChildOutput::bytes(const void* data, std::size_t size) {
    write_all(fd_, data, size);
}

void ChildInput::too_short(std::size_t wanted) const {
    throw std::runtime_error(fmt::format(
        "a child process's result ends early: {} bytes wanted, {} left", wanted, rest_.size()));
}

const char* ChildInput::take(std::size_t size) {
    if (size > rest_.size()) too_short(size);
    const char* start = rest_.data();
    rest_.remove_prefix(size);
    return start;
}

void ChildStage::set(std::string_view what) {
    const std::size_t size = std::min(what.size(), stage_page_size - 1);
    std::memcpy(page_, what.data(), size);
    page_[size] = '\0';
}

// ---------------------------------------------------------------------------------------------
// Running

namespace {

/// Waits for `pid`, killing it once `time_limit` has passed; its wait status, and whether it
/// was killed for the limit.
std::pair<int, bool> wait_for_child(pid_t pid, std::chrono::milliseconds time_limit) {
    using clock = std::chrono::steady_clock;
    const clock::time_point deadline = clock::now() + time_limit;
    // Polls: a short child (most reads) costs one or two sleeps of at most 10 ms.
    auto pause = std::chrono::microseconds(200);
    for (;;) {
        int status = 0;
        const pid_t done = ::waitpid(pid, &status, WNOHANG);
        if (done == pid) return {status, false};
        if (done < 0 && errno != EINTR) throw system_error("waitpid for a child process");
        if (clock::now() >= deadline) {
            ::kill(pid, SIGKILL);
            while (::waitpid(pid, &status, 0) < 0) {
                if (errno != EINTR) throw system_error("waitpid for a killed child process");
            }
            return {status, true};
        }
        std::this_thread::sleep_for(pause);
        pause = std::min<std::chrono::microseconds>(pause * 2, std::chrono::milliseconds(10));
    }
}

}  // namespace

std::string run_in_child_process(const std::function<void(ChildOutput&, ChildStage&)>& work,
                                 std::chrono::milliseconds time_limit) {
    const Descriptor result(::memfd_create("lbmtrace-child-result", MFD_CLOEXEC));
    if (result.get() < 0) throw system_error("memfd_create for a child's result");
    const SharedPage page;
    ChildStage stage(page.data());

    const pid_t pid = ::fork();
    if (pid < 0) throw system_error("fork");
    if (pid == 0) child_main(result.get(), stage, work);

    const auto [status, timed_out] = wait_for_child(pid, time_limit);
    const std::string stage_text(page.data());
    if (timed_out) {
        throw ChildProcessDied(
            fmt::format("did not finish within {} s and was killed", time_limit.count() / 1e3),
            stage_text);
    }
    std::string bytes = read_result(result.get());
    if (!(WIFEXITED(status) && WEXITSTATUS(status) == 0) || bytes.empty() || bytes[0] == 0) {
        throw ChildProcessDied(death_text(status), stage_text);
    }
    const char outcome = bytes[0];
    if (outcome == result_input_error) throw InputError(bytes.substr(1));
    if (outcome != result_ok) throw std::runtime_error(bytes.substr(1));
    bytes.erase(0, 1);
    return bytes;
}

}  // namespace lbmtrace
