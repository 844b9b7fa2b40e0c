// lbmtrace simulate: run a scene, write snapshots (OpenVDB) and stats.csv.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#include <fmt/format.h>

#include "common/atomic_file.h"
#include "common/checkpoint_file.h"
#include "common/errors.h"
#include "common/interrupt.h"
#include "common/memory_estimate.h"
#include "common/progress.h"
#include "common/scene.h"
#include "common/timing.h"
#include "common/vdb_io.h"
#include "reference/lbm/simulation.h"
#include "tools/lbmtrace/checkpointing.h"
#include "tools/lbmtrace/commands.h"
#include "tools/lbmtrace/lbm_backend.h"
#include "tools/lbmtrace/run_outputs.h"

namespace lbmtrace::cli {

namespace {

struct SimulateOptions {
    std::string scene;
    std::optional<int> steps;
    std::optional<int> every;
    std::optional<int> cells;
    std::string out;
    std::string precision = "float";
    double clamp_velocity = 0.0;
    bool strict = false;
    std::string backend = "reference";
    std::string device;
    std::string max_memory;
    CheckpointOptions checkpoints;
};

/// The backend as a checkpoint names it: the OpenCL port's bits depend on its device too.
std::string backend_identity(const lbm::Simulation<float>&) {
    return "reference";
}
std::string backend_identity(const lbm::Simulation<double>&) {
    return "reference";
}
#if LBMTRACE_WITH_OPENCL
std::string backend_identity(const gpu::ClSimulation& sim) {
    return fmt::format("opencl on {} / {} ({})", sim.device().platform, sim.device().device,
                       sim.device().version);
}
#endif

/// What --verbose says about the backend beyond the scene.
void describe_backend(const lbm::Simulation<float>&) {}
void describe_backend(const lbm::Simulation<double>&) {}
#if LBMTRACE_WITH_OPENCL
void describe_backend(const gpu::ClSimulation& sim) {
    fmt::print(stderr, "OpenCL device: {} / {} ({}); kernels compiled in {:.2f} s\n",
               sim.device().platform, sim.device().device, sim.device().version,
               sim.compile_seconds());
}
#endif

/// The flags that change what simulate writes; a resumed run must give the same.
std::string run_settings(const Scene& scene, const SimulateOptions& o) {
    return fmt::format("steps {} every {} clamp_velocity {}", o.steps.value_or(scene.steps),
                       o.every.value_or(scene.output_every), o.clamp_velocity);
}

template <class Sim>
int simulate(Sim& sim, const SimulateOptions& o, const GlobalOptions& g) {
    const Scene& scene = sim.scene();
    const int steps = o.steps.value_or(scene.steps);
    const int every = o.every.value_or(scene.output_every);
    const std::filesystem::path out =
        output_folder(o.checkpoints, o.out, std::filesystem::path("out") / scene.name);
    RunCheckpoints checkpoints(out,
                               checkpoint_identity("simulate", scene, o.precision,
                                                   backend_identity(sim), run_settings(scene, o)),
                               o.checkpoints.every);

    if (g.verbose) {
        fmt::print(stderr, "scene {} ({}x{}x{} cells, {} precision, tau {:.6g}, backend {})\n",
                   scene.name, scene.cells.x, scene.cells.y, scene.cells.z, o.precision,
                   scene.physics.tau, o.backend);
        describe_backend(sim);
        if (scene.units.given) fmt::print(stderr, "{}\n", scene.units.describe());
        fmt::print(stderr, "{}", describe(sim.plan()));
        if (o.clamp_velocity > 0)
            fmt::print(stderr, "velocity clamp ON at |u| = {} (counted in stats.csv)\n",
                       o.clamp_velocity);
    }

    std::string csv = stats_csv_header();
    bool warned = false;
    const auto write_outputs = [&](double mlups) {
        const lbm::SimulationStats stats = sim.stats();
        if (o.backend != "reference") check_plausible_output(scene, stats, o.strict, warned);
        csv += stats_csv_row(stats, mlups);
        write_snapshot(out / fmt::format("fill_{:06d}.vdb", sim.steps_done()), sim.snapshot());
        write_file_atomically(out / "stats.csv", csv);
        return stats;
    };
    // Everything is checked before anything is written: a refused checkpoint changes nothing.
    const bool resumed = resume_or_start(checkpoints, o.checkpoints, out, scene.name, g.quiet,
                                         [&](const Checkpoint& checkpoint) {
                                             sim.restore_state(checkpoint.sections);
                                             csv = checkpoint.sections.bytes("outputs.stats_csv");
                                             // stats.csv goes back to the checkpoint's step; later
                                             // snapshots are written again.
                                             write_file_atomically(out / "stats.csv", csv);
                                         });
    if (!resumed) write_outputs(0.0);

    const double cells = double(sim.shape().interior_cells());
    const std::int64_t first_step = sim.steps_done();
    Stopwatch total;
    const InterruptRequests interrupts;
    const int signal = step_with_outputs(
        sim, steps, every, "simulate " + scene.name, !g.quiet,
        [&](double mlups, double) { write_outputs(mlups); },
        [&](bool stopping) {
            if (!checkpoints.due(sim.steps_done(), stopping)) return;
            CheckpointSections sections;
            sim.save_state(sections);
            sections.put_bytes("outputs.stats_csv", csv);
            checkpoints.write(sim.steps_done(), std::move(sections));
        });
    if (signal != 0) return report_interrupted(signal, sim.steps_done(), checkpoints, out);
    const lbm::SimulationStats last = sim.stats();
    if (!g.quiet) {
        const std::int64_t stepped = steps - first_step;
        fmt::print(
            "{}: {} steps in {:.1f} s ({:.1f} MLUPs), mass drift {:.2e}, {} fluid, {} "
            "interface, {} gas cells, max |u| {:.4f}\n",
            scene.name, stepped, total.seconds(),
            cells * stepped / std::max(total.seconds(), 1e-9) / 1e6, last.mass_drift, last.fluid,
            last.interface, last.gas, last.max_velocity);
        if (last.clamped > 0) fmt::print("velocity clamp limited {} cell updates\n", last.clamped);
        fmt::print("snapshots and stats.csv in {}\n", out.string());
    }
    return 0;
}

}  // namespace

void register_simulate(CLI::App& app, const GlobalOptions& global, CommandAction& action) {
    auto o = std::make_shared<SimulateOptions>();
    CLI::App* sub = app.add_subcommand("simulate", "run a scene; write snapshots and stats.csv");
    sub->add_option("scene", o->scene, "scene file (JSON)")->required();
    sub->add_option("--steps", o->steps, "time steps (default: the scene's)")
        ->check(CLI::NonNegativeNumber);
    sub->add_option("--every", o->every, "output every K steps (default: the scene's)")
        ->check(CLI::PositiveNumber);
    sub->add_option("--cells", o->cells,
                    "rescale to N cells on the longest axis (same Froude and Reynolds numbers)")
        ->check(CLI::Range(2, 4096));
    sub->add_option("--out", o->out, "output folder (default: out/<scene name>)");
    sub->add_option("--precision", o->precision, "float or double")
        ->check(CLI::IsMember({"float", "double"}));
    sub->add_option("--clamp-velocity", o->clamp_velocity,
                    "limit |u| to U (0 < U < 0.577) instead of stopping; counted and reported")
        ->check(CLI::Range(0.0, 0.57));
    sub->add_flag("--strict", o->strict,
                  "stop with exit 3 when the flow leaves the scene's plausible range (otherwise "
                  "a warning); the reference checks every step, OpenCL every output");
    sub->add_option("--backend", o->backend, "reference (CPU) or opencl")
        ->check(CLI::IsMember({"reference", "opencl"}));
    sub->add_option("--device", o->device,
                    "OpenCL device: index or part of its name (default: $LBMTRACE_CL_DEVICE, "
                    "else the first)");
    sub->add_option("--max-memory", o->max_memory, max_memory_help);
    add_checkpoint_options(*sub, o->checkpoints);
    sub->callback([o, &global, &action] {
        action = [o, &global] {
            Scene scene = load_scene(o->scene);
            if (o->cells) scene = rescale(scene, *o->cells);
            // The OpenCL lattice lives on the device: the host holds the snapshots.
            MemoryEstimate memory;
            if (o->backend == "reference") {
                add_lattice(memory, scene, o->precision == "double" ? 8 : 4);
            }
            add_snapshot(memory, scene);
            check_memory(scene, memory,
                         o->max_memory.empty() ? 0 : parse_memory_size(o->max_memory));
            lbm::SimulationOptions options = plausibility_options(o->strict);
            options.clamp_velocity = o->clamp_velocity;
            options.full_pipeline = global.full_pipeline;
            return with_lbm_backend(o->backend, o->precision, o->device, scene, options,
                                    [&](auto& sim) { return simulate(sim, *o, global); });
        };
    });
}

}  // namespace lbmtrace::cli
