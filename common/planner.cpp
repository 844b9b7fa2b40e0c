#include "common/planner.h"

#include <cmath>

#include <fmt/format.h>

#include "common/initial_state.h"

namespace lbmtrace {

namespace {

constexpr const char* axis_names = "xyz";

std::string gravity_text(const Scene& scene) {
    const glm::dvec3 g = scene.physics.gravity;
    return fmt::format("gravity ({}, {}, {})", g.x, g.y, g.z);
}

}  // namespace

HydrostaticStart hydrostatic_start(const Scene& scene, bool full_pipeline) {
    HydrostaticStart out;
    const glm::dvec3 g = scene.physics.gravity;
    if (!scene.has_gravity()) {
        out.run = full_pipeline;
        out.reason = full_pipeline ? "--full-pipeline (no gravity: rho = 1 everywhere)"
                                   : "no gravity: rho = 1";
        return out;
    }
    int axis = 0;
    for (int a = 1; a < 3; ++a)
        if (std::abs(g[a]) > std::abs(g[axis])) axis = a;
    out.axis = axis;
    if (scene.periodic(axis)) {
        out.correctness = true;
        out.reason = fmt::format(
            "gravity along the periodic {} axis drives a flow: a pressure column would jump at "
            "the wrap, so rho = 1 (even with --full-pipeline)",
            axis_names[axis]);
        return out;
    }
    out.run = true;
    out.reason = fmt::format("{}, column along {}", gravity_text(scene), axis_names[axis]);
    return out;
}

SimulationPlan plan_simulation(const Scene& scene, const DomainFacts& facts, bool full_pipeline) {
    SimulationPlan plan;
    plan.full_pipeline = full_pipeline;
    const bool full = full_pipeline;
    plan.free_surface = facts.has_liquid && (facts.has_gas || full);
    plan.force = facts.has_liquid && (scene.has_gravity() || full);
    const HydrostaticStart hydro = hydrostatic_start(scene, full);
    plan.hydrostatic = facts.has_liquid && hydro.run;
    bool periodic = false;
    for (int axis = 0; axis < 3; ++axis) periodic |= scene.periodic(axis);
    plan.periodic_exchange = facts.has_liquid && (periodic || full);
    const GasPressureModel gas = scene.physics.gas_pressure;
    const bool bubbles_needed = gas == GasPressureModel::bubbles ||
                                (gas == GasPressureModel::automatic && facts.enclosed_gas);
    plan.bubbles = plan.free_surface && (bubbles_needed || full);
    auto& run = plan.stages;
    auto& skip = plan.skipped;
    const char* forced = "--full-pipeline";

    run.push_back(
        {"initial_state", fmt::format("{} liquid, {} gas and {} obstacle shapes on {}x{}x{} cells",
                                      scene.liquid.size(), scene.gas.size(), scene.obstacles.size(),
                                      scene.cells.x, scene.cells.y, scene.cells.z)});
    if (!facts.has_liquid) {
        skip.push_back({"hydrostatic_density", "no liquid in the domain"});
        skip.push_back({"stream_collide", "no liquid in the domain: every step is empty"});
        return plan;
    }
    (plan.hydrostatic ? run : skip).push_back({"hydrostatic_density", hydro.reason});
    if (plan.periodic_exchange)
        run.push_back({"periodic_ghost_exchange", periodic ? "periodic faces" : forced});
    else
        skip.push_back({"periodic_ghost_exchange", "no periodic faces"});
    if (plan.free_surface) {
        const char* why = facts.has_gas ? "gas in the domain: free surface"
                                        : "--full-pipeline (no gas: no interface cell takes part)";
        // As the sweep runs them: one pass over the interface cells before each streaming
        // sweep exchanges their mass and rebuilds what gas sends them, in the slots the sweep
        // then streams from (reference/lbm/stream_collide.cpp, exchange_interface_mass).
        run.push_back({"exchange_interface_mass", why});
        run.push_back({"rebuild_from_gas", facts.has_gas
                                               ? "interface cells receive from gas, in the same "
                                                 "pass before the sweep"
                                               : "--full-pipeline (no gas)"});
        run.push_back({"stream", "the sweep, interface cells included"});
    } else {
        run.push_back({"stream", "no gas: plain LBM path, compiled without interface work"});
        skip.push_back({"free_surface_sweeps", "no gas in the domain"});
    }
    run.push_back({"collide", collision_name(scene.physics.collision)});
    if (plan.force)
        run.push_back({"guo_force", scene.has_gravity() ? gravity_text(scene)
                                                        : "--full-pipeline (no gravity: F = 0)"});
    else
        skip.push_back({"guo_force", "no gravity"});
    if (plan.free_surface) {
        run.push_back({"convert_cells", fmt::format("kappa {}", scene.physics.kappa)});
        run.push_back({"distribute_excess_mass", scene.physics.excess_mass == ExcessMassModel::even
                                                     ? "even"
                                                     : "along the normal"});
        run.push_back({"update_fill_levels", "fill = m / rho"});
        if (plan.bubbles)
            run.push_back(
                {"update_bubbles", gas == GasPressureModel::bubbles ? "gas_pressure bubbles"
                                   : facts.enclosed_gas ? "the initial state encloses gas"
                                   : facts.has_gas ? "--full-pipeline (every gas region open to "
                                                     "the atmosphere at the start)"
                                                   : "--full-pipeline (no gas region)"});
        else
            skip.push_back({"update_bubbles", gas == GasPressureModel::constant
                                                  ? "gas_pressure constant: rho_G = 1"
                                                  : "every gas region is open to the "
                                                    "atmosphere at the start: rho_G = 1"});
    }
    return plan;
}

RenderPlan plan_render(const RenderSettings& settings, bool has_volume, bool full_pipeline) {
    RenderPlan plan;
    plan.full_pipeline = full_pipeline;
    const bool full = full_pipeline;
    auto& run = plan.stages;
    auto& skip = plan.skipped;
    const SurfaceMethod method = settings.tracer.method;
    const bool lit = settings.chessboard.shading == SurfaceShading::lit;
    const bool light = settings.light.type != LightType::none;

    plan.liquid = has_volume && settings.needs_liquid_tracing();
    if (!has_volume)
        skip.push_back({"liquid_surface", "no liquid volume"});
    else if (!plan.liquid)
        skip.push_back({"liquid_surface",
                        "IOR 1 and no absorption: the liquid cannot change a ray (not forced: "
                        "its hits would move rays by the surface offset)"});
    else
        run.push_back(
            {"liquid_surface",
             fmt::format("method {}, iso {}", surface_method_name(method), settings.tracer.iso)});
    if (plan.liquid) {
        // viewspace (GL) finds its two layers with the exact DDA.
        const bool walks = method == SurfaceMethod::trace || method == SurfaceMethod::viewspace;
        plan.min_max_grid = walks || full;
        if (plan.min_max_grid)
            run.push_back({"min_max_grid", walks
                                               ? "the exact DDA skips blocks without the iso value"
                                               : "--full-pipeline (the method does not walk it)"});
        else
            skip.push_back({"min_max_grid", fmt::format("method {} does not walk dual cells",
                                                        surface_method_name(method))});
        plan.mesh = method == SurfaceMethod::mesh;
        if (plan.mesh)
            run.push_back({"mesh_extraction",
                           fmt::format("method mesh, refine {}", settings.tracer.mesh_refine)});
        else
            skip.push_back(
                {"mesh_extraction", method == SurfaceMethod::analytic
                                        ? std::string("method analytic traces the scene's shapes")
                                        : fmt::format("method {} traces the volume itself",
                                                      surface_method_name(method))});
        plan.absorption = settings.liquid.absorption != glm::dvec3(0.0) || full;
        if (plan.absorption)
            run.push_back({"absorption", settings.liquid.absorption != glm::dvec3(0.0)
                                             ? "liquid.absorption > 0"
                                             : "--full-pipeline (absorption 0: exp(0) = 1)"});
        else
            skip.push_back({"absorption", "liquid.absorption is 0"});
    }
    plan.caustics = plan.liquid && settings.with_caustics();
    plan.photon_map = plan.caustics || (plan.liquid && settings.caustics.enabled && light && full);
    if (plan.caustics)
        run.push_back(
            {"photon_map", fmt::format("{} photons, {}x{} texels", settings.caustics.photons,
                                       settings.caustics.texels.x, settings.caustics.texels.y)});
    else if (plan.photon_map)
        run.push_back({"photon_map", "--full-pipeline (built; nothing shades with it)"});
    else
        skip.push_back({"photon_map", !settings.caustics.enabled ? "caustics not asked for"
                                      : !plan.liquid             ? "no liquid surface traced"
                                      : settings.liquid.ior <= 1.0
                                          ? "IOR 1: nothing focuses the light"
                                          : "the board is unlit"});
    plan.shade_with_light = lit && light;
    plan.shadow_rays = plan.shade_with_light || (light && full);
    if (plan.shade_with_light)
        run.push_back({"shadow_rays", fmt::format("{} light on a lit board",
                                                  light_type_name(settings.light.type))});
    else if (plan.shadow_rays)
        run.push_back({"shadow_rays", "--full-pipeline (traced; the unlit board ignores them)"});
    else
        skip.push_back({"shadow_rays", !light ? "no light" : "the board and boxes are unlit"});
    return plan;
}

RunPlan plan_run(const Scene& scene, const RenderSettings* settings, bool simulates,
                 bool full_pipeline) {
    RunPlan plan;
    plan.simulates = simulates;
    if (simulates)
        plan.simulation = plan_simulation(
            scene, lbm::rasterise_initial_state(scene, full_pipeline).facts, full_pipeline);
    else
        plan.no_simulation = "a stored volume is rendered";
    plan.renders = settings != nullptr;
    if (settings)
        plan.render = plan_render(*settings, true, full_pipeline);
    else
        plan.no_render = "no frames asked for";
    return plan;
}

std::string describe(const SimulationPlan& plan) {
    std::string out = plan.full_pipeline ? "stages (--full-pipeline):\n" : "stages:\n";
    for (const Stage& s : plan.stages) out += fmt::format("  run   {:<26} {}\n", s.name, s.reason);
    for (const Stage& s : plan.skipped) out += fmt::format("  skip  {:<26} {}\n", s.name, s.reason);
    return out;
}

std::string describe(const RenderPlan& plan) {
    std::string out =
        plan.full_pipeline ? "render stages (--full-pipeline):\n" : "render stages:\n";
    for (const Stage& s : plan.stages) out += fmt::format("  run   {:<26} {}\n", s.name, s.reason);
    for (const Stage& s : plan.skipped) out += fmt::format("  skip  {:<26} {}\n", s.name, s.reason);
    return out;
}

std::string describe(const RunPlan& plan) {
    std::string out;
    if (plan.simulates)
        out += "simulation " + describe(plan.simulation);
    else
        out += fmt::format("simulation: skipped ({})\n", plan.no_simulation);
    if (plan.renders)
        out += describe(plan.render);
    else
        out += fmt::format("render: skipped ({})\n", plan.no_render);
    return out;
}

}  // namespace lbmtrace
