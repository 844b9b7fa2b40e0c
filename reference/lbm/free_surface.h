#pragma once
// Sweeps 4-6 of a free-surface time step (Koerner et al. 2005, Thuerey 2007): convert cells,
// distribute the excess mass of converted cells, update fill levels. Each sweep reads the state
// its predecessor left and writes only its own cell, so the result does not depend on the
// thread count.
#include <array>
#include <cstdint>

#include "common/scene.h"
#include "reference/lbm/collision.h"
#include "reference/lbm/lattice_state.h"

namespace lbmtrace::lbm {

/// How many cells each conversion made in one step.
struct ConversionCounts {
    std::int64_t to_fluid = 0;
    std::int64_t to_gas = 0;
    std::int64_t new_interface = 0;
};

/// Runs the conversion, excess-mass and fill-level sweeps on the post-collision state; `forced`
/// says whether the body force acts (the velocities then carry Guo's half-step shift).
template <class T>
ConversionCounts convert_and_redistribute(LatticeState<T>& state, const Physics& physics,
                                          const CollisionParams<T>& params, bool forced);

/// Marks the rows that hold interface cells or excess mass, and their neighbour rows.
template <class T>
void update_active_rows(LatticeState<T>& state);

/// Coordinates of the neighbour of (x, y, z) in direction i, wrapped across periodic faces.
/// Inline: the conversion sweeps call it 18 times a cell.
template <class T>
inline std::array<int, 3> neighbour_coords(const LatticeState<T>& state, int x, int y, int z,
                                           int i) {
    const GridShape& s = state.shape;
    std::array<int, 3> c = {x + d3q19::e[i][0], y + d3q19::e[i][1], z + d3q19::e[i][2]};
    const int n[3] = {s.nx, s.ny, s.nz};
    for (int a = 0; a < 3; ++a) {
        if (!state.periodic[a]) continue;
        if (c[a] < 0) c[a] += n[a];
        if (c[a] >= n[a]) c[a] -= n[a];
    }
    return c;
}

/// Storage index of the neighbour of (x, y, z) in direction i, wrapped across periodic faces
/// (a ghost cell of a wall face otherwise).
template <class T>
inline std::int64_t wrapped_neighbour(const LatticeState<T>& state, int x, int y, int z, int i) {
    const auto c = neighbour_coords(state, x, y, z, i);
    return state.shape.index(c[0], c[1], c[2]);
}

/// Where the post-collision f_i of cell (x, y, z) lies between a streaming sweep and the next:
/// slot i of the cell in the current buffer, or, in place after the first sweep of a pair
/// (state.streamed), slot opp(i) of the neighbour along e_i (stream_collide.h), wrapped across
/// periodic faces. There the periodic fold has left the same value in the ghost slot too.
template <class T>
inline std::int64_t post_collision_slot(const LatticeState<T>& state, int i, int x, int y, int z) {
    if (!state.streamed) return i * state.cells() + state.shape.index(x, y, z);
    return d3q19::opposite[i] * state.cells() + wrapped_neighbour(state, x, y, z, i);
}

template <class T>
inline T post_collision_f(const LatticeState<T>& state, int i, int x, int y, int z) {
    return state.distributions[state.current][std::size_t(post_collision_slot(state, i, x, y, z))];
}

/// Sets the post-collision f_i of cell (x, y, z); streamed, in the ghost slot as well, where the
/// next interface pass reads it (stream_collide.cpp).
template <class T>
inline void set_post_collision_f(LatticeState<T>& state, int i, int x, int y, int z, T value) {
    auto& f = state.distributions[state.current];
    f[std::size_t(post_collision_slot(state, i, x, y, z))] = value;
    if (state.streamed)
        f[std::size_t(d3q19::opposite[i] * state.cells() + state.shape.index(x, y, z) +
                      state.offset(i))] = value;
}

}  // namespace lbmtrace::lbm
