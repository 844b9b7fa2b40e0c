#pragma once
// An environment variable set for one scope: the bench and the tests switch the GPU port's
// LBMTRACE_GL_* choices this way and get the caller's value back, also when an exception or a
// failed assertion leaves the scope.
#include <cstdlib>
#include <optional>
#include <string>

namespace lbmtrace {

class ScopedEnvironment {
  public:
    ScopedEnvironment(const char* name, const char* value) : name_(name) {
        if (const char* before = std::getenv(name)) before_ = before;
        ::setenv(name, value, 1);
    }
    ~ScopedEnvironment() { before_ ? ::setenv(name_, before_->c_str(), 1) : ::unsetenv(name_); }
    ScopedEnvironment(const ScopedEnvironment&) = delete;
    ScopedEnvironment& operator=(const ScopedEnvironment&) = delete;

  private:
    const char* name_;
    std::optional<std::string> before_;
};

}  // namespace lbmtrace
