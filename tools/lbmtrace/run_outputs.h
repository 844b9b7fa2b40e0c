#pragma once
// What simulate and run share: the time-step loop with its progress line and output cadence,
// and the rows of stats.csv.
#include <algorithm>
#include <cmath>
#include <string>

#include <fmt/format.h>

#include "common/errors.h"
#include "common/plausibility.h"
#include "common/progress.h"
#include "common/timing.h"
#include "reference/lbm/simulation.h"

namespace lbmtrace::cli {

/// The first line of stats.csv.
std::string stats_csv_header();
/// One line of stats.csv for `stats`, with the MLUPs measured since the previous row.
std::string stats_csv_row(const lbm::SimulationStats& stats, double mlups);

/// Steps `sim` (lbm::Simulation<T> or gpu::ClSimulation) `steps` times with the progress line,
/// calling output(mlups, seconds) after every `every`-th step and the last one, with the MLUPs
/// and wall seconds of the steps since the previous output. An InstabilityError ends the
/// progress line and passes on.
/// SimulationOptions for --strict: stop on implausible flow, else print its first warning.
inline lbm::SimulationOptions plausibility_options(bool strict) {
    lbm::SimulationOptions options;
    options.strict = strict;
    options.warn = [](const std::string& message) {
        fmt::print(stderr, "lbmtrace: warning: {}\n", message);
    };
    return options;
}

/// The per-output check for backends that do not check every step (OpenCL): the largest |u|
/// of `stats` against the scene's plausible range. Throws InstabilityError when strict, else
/// warns once (`warned`).
inline void check_plausible_output(const Scene& scene, const lbm::SimulationStats& stats,
                                   bool strict, bool& warned) {
    const PlausibleRange range = plausible_range(scene);
    if (!(stats.max_velocity > range.max_speed)) return;
    const std::string message = fmt::format(
        "{}: implausible flow at step {}: max |u| = {:.4g} ({:.2f} x the drive speed); {}",
        scene.name, stats.step, stats.max_velocity,
        range.drive_speed > 0 ? stats.max_velocity / range.drive_speed : 0.0, range.describe());
    if (strict) throw InstabilityError(message + " (--strict)");
    if (!warned) fmt::print(stderr, "lbmtrace: warning: {}; not a result\n", message);
    warned = true;
}

template <class Sim, class Output>
void step_with_outputs(Sim& sim, int steps, int every, const std::string& label, bool show_progress,
                       Output&& output) {
    Progress progress(label, steps, show_progress);
    const double cells = double(sim.shape().interior_cells());
    Stopwatch interval;
    int interval_steps = 0;
    try {
        for (int step = 1; step <= steps; ++step) {
            sim.step();
            ++interval_steps;
            const double seconds = interval.seconds();
            const double rate = cells * interval_steps / std::max(seconds, 1e-9) / 1e6;
            progress.update(step, rate, "MLUPs");
            if (step % every == 0 || step == steps) {
                output(rate, seconds);
                interval = Stopwatch();
                interval_steps = 0;
            }
        }
    } catch (const InstabilityError&) {
        progress.finish();
        throw;
    }
    progress.finish();
}

}  // namespace lbmtrace::cli
