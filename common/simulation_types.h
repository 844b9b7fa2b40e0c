#pragma once
// What the commands give a simulation and get back from it, whichever backend runs it (the
// reference's lbm::Simulation<T> and the OpenCL port's gpu::ClSimulation).
#include <cstdint>
#include <functional>
#include <string>

namespace lbmtrace::lbm {

struct SimulationOptions {
    /// > 0: velocities above this are scaled down to it before the equilibrium is built, and
    /// each such cell update is counted and reported (never silent). 0: off.
    double clamp_velocity = 0.0;
    /// A cell outside the scene's plausible range (common/plausibility.h) stops the run with
    /// InstabilityError; otherwise the first such step is passed to `warn`, and counted.
    bool strict = false;
    /// --full-pipeline: run every stage the scene does not need (common/planner.h); the
    /// snapshots are bitwise those of the lean run. The reference honours it; the OpenCL port
    /// runs its lean plan.
    bool full_pipeline = false;
    /// The reference, and the OpenCL port where its vector kernel runs, stream one buffer in
    /// place, with or without free surface; this keeps pull streaming's two buffers instead
    /// (the same results bit for bit: tests and `bench lbm` compare the two).
    bool two_buffers = false;
    std::function<void(const std::string&)> warn;
};

/// Figures of one moment of a run (the columns of stats.csv).
struct SimulationStats {
    std::int64_t step = 0;
    double mass = 0;        ///< fluid rho + interface mass + excess held
    double mass_drift = 0;  ///< (mass - mass at step 0) / mass at step 0; 0 when there is none
    std::int64_t fluid = 0, interface = 0, gas = 0;
    double max_velocity = 0;   ///< max |u| over liquid cells
    std::int64_t clamped = 0;  ///< cell updates limited by --clamp-velocity so far
};

}  // namespace lbmtrace::lbm
