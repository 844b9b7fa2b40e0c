#pragma once
// The state at step 0, rasterised from the scene's analytic shapes, as both backends start
// from it: walls from the faces and obstacles, fill levels from the liquid's signed distance
// (fill = clamp(0.5 - d / ramp, 0, 1), ramp the shape's, 1 cell by default), the cell types
// (a fluid cell that touches gas becomes an interface cell of fill 1), the gas regions, and
// the hydrostatic density under gravity. What each backend builds from it (equilibrium
// distributions, tracked mass, bubble densities) is its own.
#include <array>
#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include "common/grid.h"
#include "common/planner.h"
#include "common/scene.h"

namespace lbmtrace::lbm {

/// All grids in the storage layout of `shape` (one ghost layer), periodic ghosts filled.
struct InitialState {
    GridShape shape;
    std::array<bool, 3> periodic{};
    /// The face open to the outside air (0..5), or atmosphere_none: `auto` resolved, and none
    /// when no gas region touches that face at the start (a full box has no atmosphere).
    int atmosphere_face = atmosphere_none;
    std::array<glm::dvec3, 6> wall_velocity{};  ///< per face; zero but for moving walls
    std::vector<std::uint8_t> flags;            ///< CellType | near_wall
    std::vector<std::uint8_t> wall_face;  ///< ghost cells: face index + 1 of a moving wall, else 0
    std::vector<double> fill;             ///< fluid 1, interface its level, others 0
    std::vector<double> density;          ///< hydrostatic rho of liquid cells, 1 elsewhere
    /// Gas regions (common/gas_regions.h) when the domain holds gas and liquid, else empty.
    std::vector<std::int32_t> gas_region;
    int gas_regions = 0;
    DomainFacts facts;
    bool full_pipeline = false;  ///< --full-pipeline: free-surface fields even without gas

    bool free_surface() const { return facts.has_liquid && (facts.has_gas || full_pipeline); }
};

/// `full_pipeline`: every stage the scene does not need runs anyway (common/planner.h): the
/// free-surface fields and gas regions without gas, the hydrostatic pass without gravity.
InitialState rasterise_initial_state(const Scene& scene, bool full_pipeline = false);

}  // namespace lbmtrace::lbm
