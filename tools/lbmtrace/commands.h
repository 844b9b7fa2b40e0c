#pragma once
// Each subcommand registers itself on the CLI11 app; main() dispatches and maps errors to exit
// statuses (InputError -> 2, InstabilityError -> 3, anything else -> 1).
#include <functional>

#include <CLI/CLI.hpp>

namespace lbmtrace::cli {

/// Options every subcommand understands.
struct GlobalOptions {
    int threads = 0;  ///< 0: all hardware threads
    bool quiet = false;
    bool verbose = false;
    /// --full-pipeline: run every stage the scene does not need (common/planner.h); the
    /// outputs are bitwise the lean run's, only slower.
    bool full_pipeline = false;
};

/// The help of --max-memory (simulate, run, render, ray; common/memory_estimate.h checks it).
inline constexpr const char* max_memory_help =
    "refuse to start when the run is estimated to need more memory than this, e.g. 512M or 8G "
    "(default: the available memory, MemAvailable)";

/// What a subcommand hands back to main(): the function to run once parsing succeeded.
using CommandAction = std::function<int()>;

/// Registration functions, one per file cmd_<name>.cpp. Each adds a subcommand to `app` and
/// sets `action` when that subcommand is the one parsed.
void register_simulate(CLI::App& app, const GlobalOptions& global, CommandAction& action);
void register_info(CLI::App& app, const GlobalOptions& global, CommandAction& action);
void register_bench(CLI::App& app, const GlobalOptions& global, CommandAction& action);
/// `bench render`, added to the bench subcommand (cmd_bench_render.cpp).
void register_bench_render(CLI::App& bench, const GlobalOptions& global, CommandAction& action);
/// `bench stability`, added to the bench subcommand (cmd_bench_stability.cpp).
void register_bench_stability(CLI::App& bench, const GlobalOptions& global, CommandAction& action);
void register_check(CLI::App& app, const GlobalOptions& global, CommandAction& action);
void register_diff(CLI::App& app, const GlobalOptions& global, CommandAction& action);
void register_render(CLI::App& app, const GlobalOptions& global, CommandAction& action);
void register_ray(CLI::App& app, const GlobalOptions& global, CommandAction& action);
void register_golden(CLI::App& app, const GlobalOptions& global, CommandAction& action);
void register_report(CLI::App& app, const GlobalOptions& global, CommandAction& action);
void register_run(CLI::App& app, const GlobalOptions& global, CommandAction& action);
void register_plan(CLI::App& app, const GlobalOptions& global, CommandAction& action);

}  // namespace lbmtrace::cli
