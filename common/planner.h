#pragma once
// The stage planner: from the scene and what was asked for, the stages to run and why, and the
// stages left out and why. Nothing outside the plan is computed.
#include <string>
#include <vector>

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

struct SimulationPlan {
    bool free_surface = false;
    bool force = false;
    bool hydrostatic = false;
    bool periodic_exchange = false;
    bool bubbles = false;        ///< per-region gas pressure (ideal-gas bubbles)
    std::vector<Stage> stages;   ///< in the order they run
    std::vector<Stage> skipped;  ///< what this scene does not need
};

SimulationPlan plan_simulation(const Scene& scene, const DomainFacts& facts);

/// The plan as printed by --verbose.
std::string describe(const SimulationPlan& plan);

}  // namespace lbmtrace
