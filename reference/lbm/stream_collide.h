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
/// and interface branches (not a branch per cell). With it, a pass over the interface cells
/// comes first: their mass exchange and the values streaming in from gas, computed from the
/// previous step's post-collision state before the sweep overwrites it.
///
/// With state.in_place the one buffer is updated in place, two sweeps to a pair (Bailey et al.'s
/// AA pattern). The first pulls each f_i from x - e_i as the two-buffer sweep does, collides,
/// and writes f*_i where the second will read it, slot opp(i) of x + e_i (the slots x read: no
/// two cells touch the same value, so rows run in parallel); it leaves state.streamed set. The
/// second reads and writes its own cell only. Each cell sees the same 19 values in the same
/// order as in the two-buffer sweep, so the results are bitwise those of pull streaming; the
/// buffer is read and written once a sweep, with no line written that was not read first (no
/// write-allocate traffic) and half the memory. Between the two, a cell's post-collision values
/// lie in its neighbours' slots (post_collision_slot in free_surface.h).
template <class T>
SweepReport stream_collide(LatticeState<T>& state, const CollisionParams<T>& params,
                           CollisionModel model, const SweepStages& stages);

/// After an odd number of in-place sweeps: moves every interior cell's streamed values back
/// into its own slots, so that f() reads the post-collision state again; clears state.streamed.
/// Does nothing otherwise. Wall and ghost slots are left as they are (nothing reads them).
template <class T>
void settle_in_place(LatticeState<T>& state);

}  // namespace lbmtrace::lbm
