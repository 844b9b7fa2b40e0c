#include "tools/lbmtrace/golden_volumes.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include <fmt/format.h>

#include "common/errors.h"
#include "common/timing.h"
#include "common/vdb_io.h"
#include "reference/lbm/simulation.h"

namespace lbmtrace::cli {

namespace {

/// How two snapshots of the same grid differ: cells with any field unequal, and the largest
/// differences of fill, density and velocity (component-wise).
struct SnapshotDifference {
    std::int64_t cells = 0;  ///< cells where some field differs
    std::int64_t flags = 0;  ///< cells whose type differs
    double fill = 0, density = 0, velocity = 0;
};

SnapshotDifference difference(const Snapshot& a, const Snapshot& b) {
    SnapshotDifference d;
    for (std::size_t i = 0; i < a.fill.size(); ++i) {
        bool differs = a.flags[i] != b.flags[i];
        d.flags += differs;
        const auto note = [&](float x, float y, double& largest) {
            // Values, not bits: a stored 0 reads back as +0 whatever sign it was written with.
            if (x == y) return;
            differs = true;
            largest = std::max(largest, std::abs(double(x) - double(y)));
        };
        note(a.fill[i], b.fill[i], d.fill);
        note(a.density[i], b.density[i], d.density);
        for (int c = 0; c < 3; ++c) note(a.velocity[i][c], b.velocity[i][c], d.velocity);
        d.cells += differs;
    }
    return d;
}

/// One precision's run of a scene, advanced step by step to what is asked.
class Run {
  public:
    Run(const Scene& scene, bool double_precision) {
        if (double_precision)
            d_ = std::make_unique<lbm::Simulation<double>>(scene);
        else
            f_ = std::make_unique<lbm::Simulation<float>>(scene);
    }
    Snapshot at(std::int64_t step) {
        if (d_) {
            d_->advance(int(step - d_->steps_done()));
            return d_->snapshot();
        }
        f_->advance(int(step - f_->steps_done()));
        return f_->snapshot();
    }

  private:
    std::unique_ptr<lbm::Simulation<double>> d_;
    std::unique_ptr<lbm::Simulation<float>> f_;
};

}  // namespace

bool check_golden_volumes(const Scene& scene, const std::filesystem::path& dir,
                          const nlohmann::json& meta, const std::string& meta_file, bool quiet) {
    if (!meta.contains("volumes")) return true;
    struct Entry {
        std::string file;
        std::int64_t step = 0;
        bool double_precision = true;
    };
    std::vector<Entry> entries;
    try {
        for (const nlohmann::json& v : meta.at("volumes")) {
            Entry e{v.at("file").get<std::string>(), v.at("step").get<std::int64_t>()};
            const std::string precision = v.at("precision").get<std::string>();
            if (precision != "double" && precision != "float")
                throw InputError(
                    fmt::format("{}: volume {} has precision '{}', expected double "
                                "or float",
                                meta_file, e.file, precision));
            e.double_precision = precision == "double";
            if (e.step < 0)
                throw InputError(
                    fmt::format("{}: volume {} has step {}", meta_file, e.file, e.step));
            entries.push_back(e);
        }
    } catch (const nlohmann::json::exception& e) {
        throw InputError(fmt::format("{}: volumes: {}", meta_file, e.what()));
    }
    std::stable_sort(entries.begin(), entries.end(),
                     [](const Entry& a, const Entry& b) { return a.step < b.step; });

    // One run per precision, both advanced through the steps in order.
    Run double_run(scene, true), float_run(scene, false);
    bool all = true;
    for (const Entry& e : entries) {
        const std::filesystem::path file = dir / e.file;
        const Snapshot stored = read_snapshot(file, {scene.cells.x, scene.cells.y, scene.cells.z});
        Run& same = e.double_precision ? double_run : float_run;
        Run& other = e.double_precision ? float_run : double_run;
        Stopwatch watch;
        const Snapshot again = same.at(e.step);
        const double seconds = watch.seconds();
        const SnapshotDifference d = difference(again, stored);
        const SnapshotDifference scale = difference(other.at(e.step), stored);
        const bool pass = d.cells == 0;
        all = all && pass;
        if (!quiet || !pass)
            fmt::print(
                "{} {}: re-simulated in {} to step {} ({:.1f} s): {} (other precision: {} "
                "cells differ, {} in type, max |fill| difference {:.2e}, density {:.2e}, "
                "velocity {:.2e}){}\n",
                meta.value("scene", scene.name), e.file, e.double_precision ? "double" : "float",
                e.step, seconds,
                pass ? std::string("every value identical")
                     : fmt::format("{} cells differ, {} in type, max |fill| difference {:.2e}, "
                                   "density {:.2e}, velocity {:.2e}",
                                   d.cells, d.flags, d.fill, d.density, d.velocity),
                scale.cells, scale.flags, scale.fill, scale.density, scale.velocity,
                pass ? ": pass"
                     : ": FAIL (the simulation changed; `lbmtrace golden --update` "
                       "if that is intended)");
    }
    return all;
}

}  // namespace lbmtrace::cli
