#pragma once
// Sweeps 1-3 of a time step, fused into one pass over the cells because each reads only the
// previous state and writes only its own cell: stream (pull) with bounce-back walls, exchange
// mass for interface cells, reconstruct the distributions that stream in from gas, collide.
#include <cstdint>

#include "common/scene.h"
#include "reference/lbm/collision.h"
#include "reference/lbm/lattice_state.h"

namespace lbmtrace::lbm {

/// Where a sweep found its first unstable cell (NaN, rho <= 0 or |u| above the sound speed).
struct SweepReport {
    bool unstable = false;
    bool implausible = false;  ///< a cell outside CollisionParams' plausible range
    std::int64_t clamped = 0;  ///< cell updates whose velocity --clamp-velocity limited
};

/// Which parts of the sweep the plan runs (common/planner.h).
struct SweepStages {
    bool force = false;              ///< the Guo force term
    bool free_surface = false;       ///< gas and interface work; false: compiled without it
    bool periodic_exchange = false;  ///< refresh the periodic ghost copies first
};

/// Streams state.current into the other buffer and collides there; flips state.current.
/// Gas and wall cells are skipped; interface cells also update their mass and density. Without
/// stages.free_surface the domain must hold no gas: the sweep is instantiated without the gas
/// and interface branches (not a branch per cell).
template <class T>
SweepReport stream_collide(LatticeState<T>& state, const CollisionParams<T>& params,
                           CollisionModel model, const SweepStages& stages);

}  // namespace lbmtrace::lbm
