#include "common/planner.h"

#include <fmt/format.h>

namespace lbmtrace {

SimulationPlan plan_simulation(const Scene& scene, const DomainFacts& facts) {
    SimulationPlan plan;
    plan.free_surface = facts.has_gas && facts.has_liquid;
    plan.force = scene.has_gravity() && facts.has_liquid;
    plan.hydrostatic = plan.force;
    for (int axis = 0; axis < 3; ++axis) plan.periodic_exchange |= scene.periodic(axis);
    const GasPressureModel gas = scene.physics.gas_pressure;
    plan.bubbles =
        plan.free_surface && (gas == GasPressureModel::bubbles ||
                              (gas == GasPressureModel::automatic && facts.enclosed_gas));
    const glm::dvec3 g = scene.physics.gravity;
    auto& run = plan.stages;
    auto& skip = plan.skipped;

    run.push_back(
        {"initial_state", fmt::format("{} liquid, {} gas and {} obstacle shapes on {}x{}x{} cells",
                                      scene.liquid.size(), scene.gas.size(), scene.obstacles.size(),
                                      scene.cells.x, scene.cells.y, scene.cells.z)});
    if (plan.hydrostatic)
        run.push_back({"hydrostatic_density", fmt::format("gravity ({}, {}, {})", g.x, g.y, g.z)});
    else
        skip.push_back({"hydrostatic_density", "no gravity"});
    if (!facts.has_liquid) {
        skip.push_back({"stream_collide", "no liquid in the domain: every step is empty"});
        return plan;
    }
    if (plan.periodic_exchange)
        run.push_back({"periodic_ghost_exchange", "periodic faces"});
    else
        skip.push_back({"periodic_ghost_exchange", "no periodic faces"});
    if (plan.free_surface) {
        run.push_back({"stream_and_exchange_mass", "gas in the domain: free surface"});
        run.push_back({"reconstruct_from_gas", "interface cells receive from gas"});
    } else {
        run.push_back({"stream", "no gas: plain LBM path"});
        skip.push_back({"free_surface_sweeps", "no gas in the domain"});
    }
    run.push_back({"collide", collision_name(scene.physics.collision)});
    if (plan.force)
        run.push_back({"guo_force", fmt::format("gravity ({}, {}, {})", g.x, g.y, g.z)});
    else
        skip.push_back({"guo_force", "no gravity"});
    if (plan.free_surface) {
        run.push_back({"convert_cells", fmt::format("kappa {}", scene.physics.kappa)});
        run.push_back({"distribute_excess_mass", scene.physics.excess_mass == ExcessMassModel::even
                                                     ? "even"
                                                     : "along the normal"});
        run.push_back({"update_fill_levels", "fill = m / rho"});
        if (plan.bubbles)
            run.push_back({"update_bubbles", gas == GasPressureModel::bubbles
                                                 ? "gas_pressure bubbles"
                                                 : "the initial state encloses gas"});
        else
            skip.push_back({"update_bubbles", gas == GasPressureModel::constant
                                                  ? "gas_pressure constant: rho_G = 1"
                                                  : "every gas region is open to the "
                                                    "atmosphere at the start: rho_G = 1"});
    }
    return plan;
}

std::string describe(const SimulationPlan& plan) {
    std::string out = "stages:\n";
    for (const Stage& s : plan.stages) out += fmt::format("  run   {:<26} {}\n", s.name, s.reason);
    for (const Stage& s : plan.skipped) out += fmt::format("  skip  {:<26} {}\n", s.name, s.reason);
    return out;
}

}  // namespace lbmtrace
