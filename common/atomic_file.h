#pragma once
// Outputs are written under a temporary name and renamed, so an interrupted run never leaves a
// half-written file behind.
#include <filesystem>
#include <functional>
#include <string_view>

namespace lbmtrace {

/// Calls `write` with a temporary path in the target's directory, then renames the temporary
/// over `target`. If `write` throws, the temporary is removed and the exception rethrown; the
/// target is then untouched. Missing parent directories are created. Failing to create,
/// find or rename the temporary throws InputError naming the path and the OS error.
void write_atomically(const std::filesystem::path& target,
                      const std::function<void(const std::filesystem::path& temporary)>& write);

/// Removes from `dir` the temporaries (temporary_path_for's names) that another process left
/// there: a run killed during a write leaves its temporary behind. Returns how many were removed.
int remove_stale_temporaries(const std::filesystem::path& dir);

/// write_atomically for a whole text (or binary) file held in memory.
void write_file_atomically(const std::filesystem::path& target, std::string_view contents);

/// The temporary write_atomically uses for `target`: hidden, in the same directory, unique per
/// process and call, and ending in the target's extension so that libraries which pick a format
/// by extension still do, e.g. `.fill_000100.vdb.tmp-1234-0.vdb` for `fill_000100.vdb`.
std::filesystem::path temporary_path_for(const std::filesystem::path& target);

}  // namespace lbmtrace
