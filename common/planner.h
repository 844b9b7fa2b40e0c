#pragma once
// The stage planner: one plan for the whole run, simulation and rendering. From the scene, the
// rasterised initial state and what was asked for, the stages to run and why, and the stages
// left out and why. Nothing outside the plan is computed.
//
// --full-pipeline (full_pipeline below) runs every stage that the plan leaves out because the
// scene does not need it; tests/validation/full_pipeline_test.cpp shows that the lean run's
// snapshots and frames are bitwise equal to the full run's for each such stage. A stage left
// out because running it would be wrong (a hydrostatic column along a periodic gravity axis)
// stays out under --full-pipeline too.
#include <string>
#include <vector>

#include "common/render_settings.h"
#include "common/scene.h"

namespace lbmtrace {

struct Stage {
    std::string name;
    std::string reason;
};

/// Facts about the rasterised initial state that the plan depends on.
struct DomainFacts {
    bool has_gas = false;       ///< gas or interface cells exist: free-surface sweeps needed
    bool has_liquid = false;    ///< fluid or interface cells exist
    bool enclosed_gas = false;  ///< a gas region not open to the atmosphere (atmosphere_face)
};

/// Whether the initial state gets the hydrostatic density, and why (before any liquid is
/// known: rasterise_initial_state also needs liquid). Along a periodic gravity axis there is no
/// hydrostatic balance: gravity then drives a flow (poiseuille) and a pressure column would
/// jump at the wrap, so the start is uniform (rho = 1) even with --full-pipeline.
struct HydrostaticStart {
    bool run = false;
    bool correctness = false;  ///< left out because it would be wrong, not because unneeded
    int axis = -1;             ///< gravity's dominant axis, -1 without gravity
    std::string reason;
};
HydrostaticStart hydrostatic_start(const Scene& scene, bool full_pipeline = false);

struct SimulationPlan {
    bool full_pipeline = false;  ///< every stage the scene does not need runs anyway
    bool free_surface = false;
    bool force = false;
    bool hydrostatic = false;
    bool periodic_exchange = false;
    bool bubbles = false;        ///< per-region gas pressure (ideal-gas bubbles)
    std::vector<Stage> stages;   ///< in the order they run
    std::vector<Stage> skipped;  ///< what this scene does not need
};

SimulationPlan plan_simulation(const Scene& scene, const DomainFacts& facts,
                               bool full_pipeline = false);

/// The rendering stages of one frame (the reference tracer's; the OpenCL renderer follows the
/// same settings).
struct RenderPlan {
    bool full_pipeline = false;
    bool liquid = false;            ///< the volume is loaded and its surface traced
    bool min_max_grid = false;      ///< block ranges for the exact DDA (method trace)
    bool mesh = false;              ///< marching cubes and its BVH (method mesh)
    bool photon_map = false;        ///< built
    bool caustics = false;          ///< the photon map shades the board (settings.with_caustics())
    bool absorption = false;        ///< Beer-Lambert attenuation inside the liquid
    bool shadow_rays = false;       ///< traced
    bool shade_with_light = false;  ///< the shadow rays' light reaches the pixel
    std::vector<Stage> stages;
    std::vector<Stage> skipped;
};

/// `has_volume`: a liquid volume exists to trace (a stored or simulated snapshot).
RenderPlan plan_render(const RenderSettings& settings, bool has_volume = true,
                       bool full_pipeline = false);

/// The whole run: the simulation's plan (absent when a stored volume is rendered) and the
/// render's (absent when nothing is rendered).
struct RunPlan {
    bool simulates = false;
    SimulationPlan simulation;
    std::string no_simulation;  ///< why none runs, when simulates is false
    bool renders = false;
    RenderPlan render;
    std::string no_render;  ///< why nothing is rendered, when renders is false
};

/// The run's plan from the scene alone (rasterises the initial state for its facts):
/// `simulates` false when a stored volume is rendered, `settings` null when nothing is.
RunPlan plan_run(const Scene& scene, const RenderSettings* settings, bool simulates,
                 bool full_pipeline = false);

/// The plan as printed by --verbose and `lbmtrace plan`.
std::string describe(const SimulationPlan& plan);
std::string describe(const RenderPlan& plan);
std::string describe(const RunPlan& plan);

}  // namespace lbmtrace
