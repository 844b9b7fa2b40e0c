#pragma once
// The reference's state at step 0: the rasterised initial state (common/initial_state.h) with
// equilibrium distributions at its densities, and the tracked mass of its interface cells.
#include "common/planner.h"
#include "common/scene.h"
#include "reference/lbm/lattice_state.h"

namespace lbmtrace::lbm {

/// Fills `state` from the scene and says whether the domain holds gas and liquid. The
/// free-surface fields are allocated when it holds both. The distributions are one buffer
/// streamed in place (LatticeState::in_place) unless `two_buffers` asks for pull streaming's
/// two.
template <class T>
DomainFacts initialise(LatticeState<T>& state, const Scene& scene, bool full_pipeline = false,
                       bool two_buffers = false);

/// Equilibrium distributions of one cell at density rho and physical velocity u under body
/// acceleration g (Guo: the stored post-collision state carries momentum rho (u + g/2)).
template <class T>
void set_equilibrium(LatticeState<T>& state, int buffer, std::int64_t cell, T rho, T ux, T uy,
                     T uz);

}  // namespace lbmtrace::lbm
