#pragma once
// What simulate and run share: the time-step loop with its progress line and output cadence,
// and the rows of stats.csv.
#include <algorithm>
#include <string>

#include "common/errors.h"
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
