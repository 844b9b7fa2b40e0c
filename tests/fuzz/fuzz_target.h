#pragma once
// What every libFuzzer target shares: the input as a file, as the command line reads it.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace lbmtrace::fuzz {

/// Writes the input to one file per process under $TMPDIR (its name ends in `extension`, which
/// the image reader goes by) and returns its path.
inline std::filesystem::path input_file(const std::uint8_t* data, std::size_t size,
                                        const char* extension) {
    static const std::filesystem::path path =
        std::filesystem::temp_directory_path() /
        ("lbmtrace_fuzz_" + std::to_string(::getpid()) + extension);
    std::FILE* out = std::fopen(path.c_str(), "wb");
    if (!out || std::fwrite(data, 1, size, out) != size || std::fclose(out) != 0) {
        std::perror(path.c_str());
        std::abort();  // not a finding: the target cannot do its job
    }
    return path;
}

}  // namespace lbmtrace::fuzz
