#pragma once
// `lbmtrace report` on a scene whose liquid at step 0 is its shapes (issue 13, section 1): the
// frames of every method measured against the `analytic` method's, the shapes themselves.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "common/scene.h"
#include "tools/lbmtrace/commands.h"

namespace lbmtrace::cli {

struct AnalyticReportOptions {
    std::filesystem::path out;
    std::optional<int> size;
    int runs = 3;
    std::vector<int> resolutions;       ///< domain cells (longest axis); empty: the defaults
    std::vector<std::string> backends;  ///< compared on the main scene's own volume
};

/// Whether `scene` can be rendered analytically (no steps, liquid shapes, no obstacles).
bool is_analytic_scene(const Scene& scene);

/// The report for `scene` and the companion scenes in `analytic_dir` (*.json, same domain).
int run_analytic_report(const Scene& scene, const std::filesystem::path& analytic_dir,
                        const AnalyticReportOptions& o, const GlobalOptions& g);

}  // namespace lbmtrace::cli
