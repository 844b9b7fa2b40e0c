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

/// Streams state.current into the other buffer and collides there; flips state.current.
/// Gas and wall cells are skipped; interface cells also update their mass and density.
template <class T>
SweepReport stream_collide(LatticeState<T>& state, const CollisionParams<T>& params,
                           CollisionModel model, bool with_force);

}  // namespace lbmtrace::lbm
