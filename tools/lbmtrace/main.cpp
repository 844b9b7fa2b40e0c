// lbmtrace: one executable, one subcommand per job. main() parses, sets the thread count and
// maps errors to exit statuses: 2 for bad input, 3 for an unstable simulation, 1 otherwise.
#include <cstdio>
#include <memory>

#include <fmt/format.h>
#include <tbb/global_control.h>

#include "common/errors.h"
#include "tools/lbmtrace/commands.h"

namespace {

using lbmtrace::cli::CommandAction;

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"lbmtrace: free-surface LBM simulation and validated volume tracing"};
    app.require_subcommand(1);
    lbmtrace::cli::GlobalOptions global;
    app.add_option("--threads", global.threads, "worker threads (default: all cores)")
        ->check(CLI::NonNegativeNumber);
    app.add_flag("--quiet,-q", global.quiet, "print nothing but errors");
    app.add_flag("--verbose,-v", global.verbose, "list the stages that run and why");
    app.add_flag("--full-pipeline", global.full_pipeline,
                 "run every stage, also those the scene does not need (the plan's lean run "
                 "gives bitwise the same snapshots and frames; for checking the planner)");
    app.set_help_all_flag("--help-all", "help for every subcommand");

    CommandAction action;
    lbmtrace::cli::register_simulate(app, global, action);
    lbmtrace::cli::register_info(app, global, action);
    lbmtrace::cli::register_bench(app, global, action);
    lbmtrace::cli::register_render(app, global, action);
    lbmtrace::cli::register_run(app, global, action);
    lbmtrace::cli::register_ray(app, global, action);
    lbmtrace::cli::register_golden(app, global, action);
    lbmtrace::cli::register_diff(app, global, action);
    lbmtrace::cli::register_report(app, global, action);
    lbmtrace::cli::register_plan(app, global, action);
    lbmtrace::cli::register_check(app, global, action);

    // Global options may also follow the subcommand: `lbmtrace simulate s.json --threads 2`.
    for (CLI::App* sub : app.get_subcommands({})) sub->fallthrough();

    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        app.exit(e);
        return 2;
    }
    std::unique_ptr<tbb::global_control> threads;
    if (global.threads > 0)
        threads = std::make_unique<tbb::global_control>(
            tbb::global_control::max_allowed_parallelism, std::size_t(global.threads));
    try {
        return action ? action() : 2;
    } catch (const lbmtrace::InputError& e) {
        fmt::print(stderr, "lbmtrace: error: {}\n", e.what());
        return 2;
    } catch (const lbmtrace::InstabilityError& e) {
        fmt::print(stderr, "lbmtrace: unstable: {}\n", e.what());
        return 3;
    } catch (const std::exception& e) {
        fmt::print(stderr, "lbmtrace: internal error: {}\n", e.what());
        return 1;
    }
}
