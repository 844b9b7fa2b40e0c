#include "common/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <cstdint>
#include <fstream>
#include <regex>
#include <system_error>

#include <fmt/format.h>

#include "common/errors.h"

namespace lbmtrace {

namespace fs = std::filesystem;

fs::path temporary_path_for(const fs::path& target) {
    static std::atomic<std::uint64_t> counter{0};
    const std::uint64_t n = counter.fetch_add(1);
    const fs::path name = target.filename();
    return target.parent_path() /
           fmt::format(".{}.tmp-{}-{}{}", name.string(), ::getpid(), n, name.extension().string());
}

int remove_stale_temporaries(const fs::path& dir) {
    // ".NAME.tmp-PID-N.EXT", as temporary_path_for makes them; this process's own are left.
    static const std::regex temporary(R"(^\..+\.tmp-(\d+)-\d+.*$)");
    int removed = 0;
    std::error_code error;
    for (const auto& entry : fs::directory_iterator(dir, error)) {
        const std::string name = entry.path().filename().string();
        std::smatch m;
        if (!entry.is_regular_file(error) || !std::regex_match(name, m, temporary)) continue;
        if (m[1].str() == std::to_string(::getpid())) continue;
        removed += fs::remove(entry.path(), error) ? 1 : 0;
    }
    return removed;
}

void write_atomically(const fs::path& target,
                      const std::function<void(const fs::path& temporary)>& write) {
    if (target.filename().empty()) {
        throw InputError(fmt::format("cannot write {}: the path names no file", target.string()));
    }
    std::error_code error;
    const fs::path directory = target.parent_path();
    if (!directory.empty() && !fs::is_directory(directory)) {
        fs::create_directories(directory, error);
        if (error) {
            throw InputError(fmt::format("cannot create directory {} for {}: {}",
                                         directory.string(), target.string(), error.message()));
        }
    }

    const fs::path temporary = temporary_path_for(target);
    try {
        write(temporary);
    } catch (...) {
        fs::remove(temporary, error);  // best effort; the original error is what matters
        throw;
    }
    if (!fs::exists(temporary, error)) {
        throw InputError(fmt::format("cannot write {}: the temporary {} was not created",
                                     target.string(), temporary.string()));
    }
    fs::rename(temporary, target, error);
    if (error) {
        const std::string reason = error.message();
        fs::remove(temporary, error);
        throw InputError(
            fmt::format("cannot rename {} to {}: {}", temporary.string(), target.string(), reason));
    }
}

void write_file_atomically(const fs::path& target, std::string_view contents) {
    write_atomically(target, [&](const fs::path& temporary) {
        std::ofstream stream(temporary, std::ios::binary | std::ios::trunc);
        if (!stream) {
            throw InputError(fmt::format("cannot create {}: {}", temporary.string(),
                                         std::generic_category().message(errno)));
        }
        stream.write(contents.data(), std::streamsize(contents.size()));
        stream.close();
        if (!stream) {
            throw InputError(fmt::format("cannot write {}: {}", temporary.string(),
                                         std::generic_category().message(errno)));
        }
    });
}

}  // namespace lbmtrace
