// lbmtrace plan SCENE: the whole run's plan (simulation and rendering), every stage listed as
// run or left out, with its reason; what --verbose prints for the other commands. Computes
// nothing but the initial state's facts.
#include <memory>
#include <string>

#include <fmt/format.h>

#include "common/planner.h"
#include "common/render_settings.h"
#include "common/scene.h"
#include "tools/lbmtrace/commands.h"
#include "tools/lbmtrace/render_method.h"

namespace lbmtrace::cli {

namespace {

struct PlanOptions {
    std::string scene;
    bool stored_volume = false;
    bool no_render = false;
    std::string method;
    bool no_caustics = false;
};

int run_plan(const PlanOptions& o, const GlobalOptions& g) {
    const Scene scene = load_scene(o.scene);
    RenderSettings settings = parse_render_settings(scene);
    apply_method_options(settings.tracer, o.method, {}, {}, {});
    if (o.no_caustics) settings.caustics.enabled = false;
    settings.full_pipeline = g.full_pipeline;
    const RunPlan plan =
        plan_run(scene, o.no_render ? nullptr : &settings, !o.stored_volume, g.full_pipeline);
    fmt::print("plan for {} ({}x{}x{} cells)\n{}", scene.name, scene.cells.x, scene.cells.y,
               scene.cells.z, describe(plan));
    return 0;
}

}  // namespace

void register_plan(CLI::App& app, const GlobalOptions& global, CommandAction& action) {
    auto o = std::make_shared<PlanOptions>();
    CLI::App* sub = app.add_subcommand(
        "plan",
        "list the stages a run of the scene runs and leaves out, each with its reason "
        "(with --full-pipeline: every stage)");
    sub->add_option("scene", o->scene, "scene file (JSON)")->required();
    sub->add_flag("--volume", o->stored_volume,
                  "plan for rendering a stored volume (no simulation)");
    sub->add_flag("--no-render", o->no_render, "plan the simulation only (simulate)");
    sub->add_option("--method", o->method,
                    "the render method: trace, cast, mesh or viewspace (GL's 2.5D approximation)")
        ->check(CLI::IsMember({"trace", "cast", "mesh", "viewspace"}));
    sub->add_flag("--no-caustics", o->no_caustics, "as render --no-caustics");
    sub->callback(
        [o, &global, &action] { action = [o, &global] { return run_plan(*o, global); }; });
}

}  // namespace lbmtrace::cli
