// The planner leaves out every stage a scene does not need, and says why.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "common/initial_state.h"
#include "common/planner.h"
#include "reference/lbm/simulation.h"
#include "tests/support/scenes.h"

namespace lbmtrace {
namespace {

std::vector<std::string> names(const std::vector<Stage>& stages) {
    std::vector<std::string> out;
    for (const Stage& s : stages) out.push_back(s.name);
    return out;
}

bool has(const std::vector<Stage>& stages, const std::string& name) {
    const auto n = names(stages);
    return std::find(n.begin(), n.end(), name) != n.end();
}

TEST(Planner, PlainPeriodicBoxRunsOnlyStreamAndCollide) {
    const Scene scene = test::box_scene(8, 8, 8, BoundaryType::periodic);
    lbm::Simulation<float> sim(scene);
    const SimulationPlan& plan = sim.plan();
    std::printf("%s", describe(plan).c_str());
    EXPECT_EQ(names(plan.stages),
              (std::vector<std::string>{"initial_state", "periodic_ghost_exchange", "stream",
                                        "collide"}));
    EXPECT_TRUE(has(plan.skipped, "free_surface_sweeps"));
    EXPECT_TRUE(has(plan.skipped, "guo_force"));
    EXPECT_TRUE(has(plan.skipped, "hydrostatic_density"));
    EXPECT_FALSE(sim.free_surface());
    EXPECT_FALSE(sim.with_force());
}

TEST(Planner, PoolUnderGravityRunsTheFreeSurfaceSweepsAndTheForce) {
    Scene scene = test::box_scene(8, 8, 8, BoundaryType::wall, 4.0);
    scene.physics.gravity = {0.0, -1e-4, 0.0};
    lbm::Simulation<float> sim(scene);
    const SimulationPlan& plan = sim.plan();
    std::printf("%s", describe(plan).c_str());
    for (const char* stage :
         {"hydrostatic_density", "exchange_interface_mass", "rebuild_from_gas", "stream", "collide",
          "guo_force", "convert_cells", "distribute_excess_mass", "update_fill_levels"})
        EXPECT_TRUE(has(plan.stages, stage)) << stage;
    EXPECT_FALSE(has(plan.skipped, "free_surface_sweeps"));
    EXPECT_TRUE(has(plan.skipped, "periodic_ghost_exchange"));
    EXPECT_TRUE(sim.free_surface());
    EXPECT_TRUE(sim.with_force());
}

TEST(Planner, FullDomainUnderGravityHasNoFreeSurface) {
    Scene scene = test::box_scene(6, 6, 6, BoundaryType::wall);
    scene.physics.gravity = {0.0, -1e-4, 0.0};
    lbm::Simulation<float> sim(scene);
    EXPECT_FALSE(sim.free_surface());
    EXPECT_TRUE(has(sim.plan().stages, "guo_force"));
    EXPECT_TRUE(has(sim.plan().skipped, "free_surface_sweeps"));
}

TEST(Planner, AllGasDomainSimulatesNothing) {
    Scene scene = test::box_scene(6, 6, 6, BoundaryType::wall);
    scene.liquid.clear();
    scene.physics.gravity = {0.0, -1e-4, 0.0};
    lbm::Simulation<float> sim(scene);
    const SimulationPlan& plan = sim.plan();
    EXPECT_EQ(names(plan.stages), (std::vector<std::string>{"initial_state"}));
    EXPECT_TRUE(has(plan.skipped, "stream_collide"));
    sim.advance(3);
    EXPECT_EQ(sim.steps_done(), 3);
    EXPECT_EQ(sim.stats().mass, 0.0);
}

std::string reason(const std::vector<Stage>& stages, const std::string& name) {
    for (const Stage& s : stages)
        if (s.name == name) return s.reason;
    return "(not listed)";
}

// The skip reason names the cause: under gravity with no liquid it is the missing liquid.
TEST(Planner, NoLiquidUnderGravityIsNotCalledNoGravity) {
    Scene scene = test::box_scene(6, 6, 6, BoundaryType::wall);
    scene.liquid.clear();
    scene.physics.gravity = {0.0, -1e-4, 0.0};
    const SimulationPlan plan = plan_run(scene, nullptr, true).simulation;
    const std::string why = reason(plan.skipped, "hydrostatic_density");
    std::printf("hydrostatic_density: %s\n", why.c_str());
    EXPECT_NE(why.find("no liquid"), std::string::npos) << why;
    EXPECT_EQ(why.find("gravity"), std::string::npos) << why;
}

/// Densities of the rasterised initial state's interior cells.
std::vector<double> initial_density(const Scene& scene, bool full_pipeline = false) {
    const lbm::InitialState init = lbm::rasterise_initial_state(scene, full_pipeline);
    std::vector<double> out;
    for (int z = 0; z < scene.cells.z; ++z)
        for (int y = 0; y < scene.cells.y; ++y)
            for (int x = 0; x < scene.cells.x; ++x)
                out.push_back(init.density[init.shape.index(x, y, z)]);
    return out;
}

// Poiseuille: periodic along the flow, gravity the driving force along it. A hydrostatic column
// along a periodic axis is inconsistent (the density would jump at the wrap, a pressure step
// that drives a flow of its own): the start is uniform, with --full-pipeline too.
TEST(Planner, GravityAlongAPeriodicAxisStartsUniform) {
    Scene scene = test::box_scene(8, 12, 1, BoundaryType::periodic);
    test::set_axis(scene, 1, BoundaryType::wall);
    scene.physics.gravity = {1e-4, 0.0, 0.0};
    for (const bool full : {false, true}) {
        const SimulationPlan plan = plan_run(scene, nullptr, true, full).simulation;
        EXPECT_FALSE(plan.hydrostatic);
        EXPECT_TRUE(plan.force);
        const std::string why = reason(plan.skipped, "hydrostatic_density");
        std::printf("full %d: hydrostatic_density: %s\n", int(full), why.c_str());
        EXPECT_NE(why.find("periodic x axis"), std::string::npos) << why;
        const std::vector<double> rho = initial_density(scene, full);
        const auto [lo, hi] = std::minmax_element(rho.begin(), rho.end());
        std::printf("  initial rho %.17g .. %.17g (bound: exactly 1)\n", *lo, *hi);
        EXPECT_EQ(*lo, 1.0);
        EXPECT_EQ(*hi, 1.0);
    }
    // The same channel with gravity across the flow, towards a wall, keeps its column: rho
    // grows with depth by exp(3 g) per cell.
    scene.physics.gravity = {0.0, -1e-4, 0.0};
    const SimulationPlan plan = plan_run(scene, nullptr, true).simulation;
    EXPECT_TRUE(plan.hydrostatic);
    const std::vector<double> rho = initial_density(scene);
    const double top = rho[std::size_t(11 * 8)], bottom = rho[0];
    std::printf("gravity -y: rho %.9f at the top row, %.9f at the bottom (expected %.9f, %.9f)\n",
                top, bottom, std::exp(3e-4 * 0.5), std::exp(3e-4 * 11.5));
    EXPECT_NEAR(top, std::exp(3e-4 * 0.5), 1e-15);
    EXPECT_NEAR(bottom, std::exp(3e-4 * 11.5), 1e-15);
}

TEST(Planner, RenderPlanNamesWhatEachMethodLeavesOut) {
    const auto settings = [](const nlohmann::json& render) {
        return test::render_settings_for(glm::ivec3(16), render);
    };
    const RenderPlan trace = plan_render(settings({{"tracer", {{"method", "trace"}}}}));
    std::printf("%s", describe(trace).c_str());
    EXPECT_TRUE(trace.liquid && trace.min_max_grid && trace.shadow_rays);
    EXPECT_FALSE(trace.mesh || trace.photon_map || trace.absorption);
    EXPECT_TRUE(has(trace.skipped, "mesh_extraction"));
    const RenderPlan mesh = plan_render(settings({{"tracer", {{"method", "mesh"}}}}));
    EXPECT_TRUE(mesh.mesh);
    EXPECT_FALSE(mesh.min_max_grid);
    const RenderPlan invisible = plan_render(settings({{"liquid", {{"ior", 1.0}}}}));
    EXPECT_FALSE(invisible.liquid);
    EXPECT_NE(reason(invisible.skipped, "liquid_surface").find("IOR 1"), std::string::npos);
    const RenderPlan unlit = plan_render(settings({{"chessboard", {{"shading", "unlit"}}}}));
    EXPECT_FALSE(unlit.shadow_rays);
    const RenderPlan caustics =
        plan_render(settings({{"caustics", {{"photons", 1000}}}}), true, false);
    EXPECT_TRUE(caustics.photon_map && caustics.caustics);
    const RenderPlan full = plan_render(
        settings({{"tracer", {{"method", "cast"}}}, {"chessboard", {{"shading", "unlit"}}}}), true,
        true);
    std::printf("%s", describe(full).c_str());
    EXPECT_TRUE(full.min_max_grid && full.absorption && full.shadow_rays);
    EXPECT_FALSE(full.shade_with_light);
    const RenderPlan stored = plan_render(settings(nlohmann::json::object()), false);
    EXPECT_FALSE(stored.liquid);
}

}  // namespace
}  // namespace lbmtrace
