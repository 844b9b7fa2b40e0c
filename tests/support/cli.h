#pragma once
// Running the built lbmtrace from a test: a command line's exit status and output, quoting,
// a temporary folder that removes itself, and the small scene files the CLI tests write.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace lbmtrace::test {

struct CommandResult {
    int status = -1;  ///< exit status, or -1 when the process did not exit normally
    std::string output;
};

/// Runs a shell command line and captures its stdout (and stderr too unless told not to).
inline CommandResult run_command(const std::string& command, bool with_stderr = true) {
    CommandResult result;
    FILE* pipe = popen((with_stderr ? command + " 2>&1" : command).c_str(), "r");
    if (!pipe) return result;
    char buffer[4096];
    while (const std::size_t n = std::fread(buffer, 1, sizeof buffer, pipe))
        result.output.append(buffer, n);
    const int status = pclose(pipe);
    if (status != -1 && WIFEXITED(status)) result.status = WEXITSTATUS(status);
    return result;
}

/// A path in single quotes for the shell.
inline std::string quoted(const std::filesystem::path& path) {
    // Appended piecewise: GCC 12 warns falsely (-Wrestrict) on "'" + std::string at -O3.
    std::string out(1, '\'');
    out += path.string();
    out += '\'';
    return out;
}

/// Writes DIR/NAME.json (DIR made if missing): a quasi-2D 32 x 32 lid cavity full of liquid,
/// the lid (y+) moving along x at `lid`, `collision` at `tau`, `steps` steps, output every
/// `every`.
inline std::filesystem::path write_lid_cavity(const std::filesystem::path& dir,
                                              const std::string& name, const std::string& collision,
                                              double tau, double lid, int steps, int every) {
    std::filesystem::create_directories(dir);
    const std::filesystem::path file = dir / (name + ".json");
    std::ofstream(file) << R"({"name": ")" << name << R"(", "domain": {"cells": [32, 32, 1]},
        "boundaries": {"y+": {"type": "moving_wall", "velocity": [)"
                        << lid << R"(, 0, 0]}, "z-": "periodic", "z+": "periodic"},
        "liquid": [{"box": {"min": [0, 0, 0], "max": [32, 32, 1]}}],
        "physics": {"collision": ")"
                        << collision << R"(", "tau": )" << tau << R"(},
        "steps": )" << steps
                        << R"(, "output_every": )" << every << "}";
    return file;
}

/// A fresh temporary folder, removed with its contents.
class TempDir {
  public:
    explicit TempDir(const std::string& prefix = "lbmtrace_test") {
        std::string pattern =
            (std::filesystem::temp_directory_path() / (prefix + "_XXXXXX")).string();
        if (mkdtemp(pattern.data())) path_ = pattern;
    }
    ~TempDir() {
        std::error_code ignored;
        if (!path_.empty()) std::filesystem::remove_all(path_, ignored);
    }
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    const std::filesystem::path& path() const { return path_; }

  private:
    std::filesystem::path path_;
};

/// A 16^3 scene with a liquid sphere of radius 4 and a 24 x 16 camera, written to
/// dir/drop.json: the smallest scene render, ray and run can work on.
inline std::filesystem::path write_small_drop_scene(const std::filesystem::path& dir) {
    const std::filesystem::path scene = dir / "drop.json";
    std::ofstream(scene) << R"({"name": "drop", "domain": {"cells": [16, 16, 16]},
            "liquid": [{"sphere": {"center": [8, 8, 8], "radius": 4}}],
            "render": {"camera": {"width": 24, "height": 16}}})";
    return scene;
}

}  // namespace lbmtrace::test
