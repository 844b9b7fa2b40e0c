#pragma once
// What simulate and run share: the time-step loop with its progress line and output cadence,
// and the rows of stats.csv.
#include <algorithm>
#include <cmath>
#include <string>

#include <fmt/format.h>

#include "common/errors.h"
#include "common/interrupt.h"
#include "common/plausibility.h"
#include "common/progress.h"
#include "common/timing.h"
#include "reference/lbm/simulation.h"

namespace lbmtrace::cli {

/// The first line of stats.csv.
std::string stats_csv_header();
/// One line of stats.csv for `stats`, with the MLUPs measured since the previous row.
std::string stats_csv_row(const lbm::SimulationStats& stats, double mlups);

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

/// Steps `sim` (lbm::Simulation<T> or gpu::ClSimulation) from the step it is at (0, or the
/// step of the checkpoint it was restored from) to `steps` with the progress line, calling
/// output(mlups, seconds) after every `every`-th step and the last one, with the MLUPs and wall
/// seconds of the steps since the previous output, then after_step(stopping). A SIGINT or
/// SIGTERM (common/interrupt.h) stops the loop after the step it arrives in, with
/// after_step(true); the signal is returned, or 0 when the run reached its end (a signal in
/// the last step lets it end). An
/// InstabilityError ends the progress line and passes on.
template <class Sim, class Output, class AfterStep>
int step_with_outputs(Sim& sim, int steps, int every, const std::string& label, bool show_progress,
                      Output&& output, AfterStep&& after_step) {
    const int first = int(sim.steps_done()) + 1;
    Progress progress(label, steps, show_progress);
    const double cells = double(sim.shape().interior_cells());
    Stopwatch interval;
    int interval_steps = 0;
    try {
        for (int step = first; step <= steps; ++step) {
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
            const int signal = step < steps ? InterruptRequests::signal_received() : 0;
            after_step(signal != 0);
            if (signal != 0) {
                progress.finish();
                return signal;
            }
        }
    } catch (const InstabilityError&) {
        progress.finish();
        throw;
    }
    progress.finish();
    return 0;
}

}  // namespace lbmtrace::cli
