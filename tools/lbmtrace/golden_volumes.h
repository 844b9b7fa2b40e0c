#pragma once
// `golden --check`, the simulation's half: each golden's stored volumes are simulated again from
// its scene, in the precision they were stored in, and compared value for value with the
// stored ones (the reference is deterministic for any thread count, so a difference is a change
// in the LBM, not noise), with the other precision's difference beside it for scale.
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "common/scene.h"

namespace lbmtrace::cli {

/// Simulates `scene` to every step meta.json's "volumes" lists and compares each with the file
/// in `dir`; prints a line per volume unless `quiet` (a failing one always). True when all are
/// identical. InputError for a missing or unreadable volume or a bad "volumes" entry (naming
/// `meta_file`).
bool check_golden_volumes(const Scene& scene, const std::filesystem::path& dir,
                          const nlohmann::json& meta, const std::string& meta_file, bool quiet);

}  // namespace lbmtrace::cli
