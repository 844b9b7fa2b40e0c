#pragma once
// Running a risky call in a forked child process, so that memory corruption inside a
// third-party library (OpenVDB 10.0.1's reader overruns the heap on some corrupt files, see
// vdb_io.cpp) ends the child, not this process. The child writes its result as bytes; the
// parent decodes them.
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <functional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace lbmtrace {

/// The child's side: its result, written straight to the file the parent reads back.
class ChildOutput {
  public:
    explicit ChildOutput(int fd) : fd_(fd) {}

    void bytes(const void* data, std::size_t size);
    template <typename T>
    void value(const T& v) {
        static_assert(std::is_trivially_copyable_v<T>);
        bytes(&v, sizeof v);
    }
    void text(std::string_view s) {
        value(std::uint64_t(s.size()));
        bytes(s.data(), s.size());
    }
    template <typename T>
    void values(const std::vector<T>& v) {
        static_assert(std::is_trivially_copyable_v<T>);
        value(std::uint64_t(v.size()));
        bytes(v.data(), v.size() * sizeof(T));
    }

  private:
    int fd_;
};

/// The parent's side: reads back what ChildOutput wrote, in the same order.
class ChildInput {
  public:
    explicit ChildInput(std::string_view bytes) : rest_(bytes) {}

    template <typename T>
    T value() {
        static_assert(std::is_trivially_copyable_v<T>);
        T v;
        std::memcpy(&v, take(sizeof v), sizeof v);
        return v;
    }
    std::string text() {
        const auto size = value<std::uint64_t>();
        return std::string(take(size), size);
    }
    template <typename T>
    std::vector<T> values() {
        static_assert(std::is_trivially_copyable_v<T>);
        const auto size = value<std::uint64_t>();
        if (size > rest_.size() / sizeof(T)) too_short(size * sizeof(T));
        std::vector<T> v(size);
        // An empty vector's data() may be null, and memcpy from or to null is undefined even
        // for 0 bytes (UBSan found it).
        if (size > 0) std::memcpy(v.data(), take(size * sizeof(T)), size * sizeof(T));
        return v;
    }

  private:
    const char* take(std::size_t size);
    [[noreturn]] void too_short(std::size_t wanted) const;

    std::string_view rest_;
};

/// What the child last said it was doing; the parent names it if the child dies.
class ChildStage {
  public:
    void set(std::string_view what);

  private:
    friend std::string run_in_child_process(
        const std::function<void(ChildOutput&, ChildStage&)>& work,
        std::chrono::milliseconds time_limit);
    explicit ChildStage(char* page) : page_(page) {}
    char* page_;
};

/// The child died (a signal, or an exit without a result): `how` says which, `stage` is what
/// it last reported.
class ChildProcessDied : public std::runtime_error {
  public:
    ChildProcessDied(std::string how, std::string stage)
        : std::runtime_error(how), how(std::move(how)), stage(std::move(stage)) {}
    std::string how;
    std::string stage;
};

/// How long a child may take when the caller names no limit: a corrupt file can send a reader
/// into a loop, and a run must never hang on one.
inline constexpr std::chrono::milliseconds default_child_time_limit{60'000};

/// Runs `work` in a forked child and returns the bytes it wrote. An InputError thrown in the
/// child is rethrown here as an InputError with the same message, any other exception as
/// std::runtime_error; a child that dies, or is still running after `time_limit` (then it is
/// killed with SIGKILL and reaped), throws ChildProcessDied. The child must not use TBB (its
/// worker threads do not exist after fork) and ends with _exit, never running this process's
/// destructors.
std::string run_in_child_process(const std::function<void(ChildOutput&, ChildStage&)>& work,
                                 std::chrono::milliseconds time_limit = default_child_time_limit);

}  // namespace lbmtrace
