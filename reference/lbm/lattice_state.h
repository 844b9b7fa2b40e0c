#pragma once
// Storage of the lattice: structure of arrays with a one-cell ghost layer, the distributions
// (two buffers for pull streaming, or one streamed in place), flags and the free-surface fields.
#include <array>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "common/cell_flags.h"
#include "common/grid.h"
#include "common/lattice.h"

namespace lbmtrace::lbm {

template <class T>
struct LatticeState {
    GridShape shape;
    std::array<bool, 3> periodic{};
    /// Moving-wall velocity per face (x-, x+, y-, y+, z-, z+); zero for resting walls.
    std::array<std::array<T, 3>, 6> wall_velocity{};

    std::vector<T> distributions[2];  ///< 19 direction-major blocks of storage_cells values
    int current = 0;                  ///< buffer holding the post-collision state of this step
    /// One buffer, streamed in place (the AA pattern: stream_collide.h); distributions[1] stays
    /// empty and `current` 0.
    bool in_place = false;
    /// In place, between two sweeps of a pair: the buffer holds each direction already streamed
    /// (slot opp(i) of cell x + e_i holds the post-collision f_i of x), not the canonical
    /// post-collision state that f() describes. settle_in_place() turns it back.
    bool streamed = false;
    std::vector<std::uint8_t> flags;      ///< CellType | near_wall
    std::vector<std::uint8_t> wall_face;  ///< ghost cells: face index + 1 of a moving wall, else 0
    bool moving_walls = false;            ///< some wall_face is set (from the scene)

    // Free-surface fields (empty on the plain path).
    std::vector<T> mass;    ///< interface cells: liquid mass; fluid cells carry rho instead
    std::vector<T> rho;     ///< density from the last collision (interface cells)
    std::vector<T> fill;    ///< fill level eps in [0, 1]
    std::vector<T> excess;  ///< excess mass held by a cell that found no taker yet
    std::vector<std::uint8_t> conversion;  ///< marks of the conversion sweeps
    std::vector<std::uint8_t> next_flags;
    /// Per (y, z) row, index y + ny z: rows that hold interface cells or held excess mass, and
    /// their neighbour rows; the conversion sweeps visit only these.
    std::vector<std::uint8_t> active_rows;
    /// Interface cells with no fluid neighbour in the last streaming sweep, in index order, with
    /// their post-collision distributions from before it: the droplet cells that hand liquid to
    /// gas, and what their receivers need in the conversion sweep after the sweep has
    /// overwritten it in place (stream_collide.cpp). Few cells, so not counted in cell_bytes().
    std::vector<std::pair<std::int64_t, std::array<T, 19>>> droplets;

    // Gas regions (connected gas cells), labelled at the start and, with the bubble pressure
    // model, after every step. Each region is an ideal gas: rho_G = amount / volume.
    bool bubble_pressure = false;
    /// Face open to the outside air (0..5), or -1: gas regions touching it are the atmosphere.
    int atmosphere_face = -1;
    std::vector<std::int32_t>
        bubble;  ///< gas cells: index of their region, else -1 (bubble model only)
    std::vector<double> bubble_amount;  ///< per region: rho_G times volume
    std::vector<double> bubble_volume;  ///< per region: gas cells
    std::vector<T> bubble_rho;          ///< per region: the gas density

    std::int64_t cells() const { return shape.storage_cells(); }
    /// Bytes the state holds in its per-cell arrays (both distribution buffers, flags and the
    /// free-surface fields), ghost layer included; per-region bubble data left out.
    std::size_t cell_bytes() const {
        std::size_t bytes = 0;
        const auto add = [&](const auto& v) { bytes += v.size() * sizeof(v[0]); };
        add(distributions[0]);
        add(distributions[1]);
        add(flags);
        add(wall_face);
        add(mass);
        add(rho);
        add(fill);
        add(excess);
        add(conversion);
        add(next_flags);
        add(bubble);
        return bytes;
    }
    T* f(int buffer, int i) { return distributions[buffer].data() + i * cells(); }
    const T* f(int buffer, int i) const { return distributions[buffer].data() + i * cells(); }
    /// Storage offset of the neighbour in direction i.
    std::int64_t offset(int i) const {
        const auto& e = d3q19::e[i];
        return shape.offset(e[0], e[1], e[2]);
    }
    /// All 19, for loops over cells that would compute them again for every cell.
    std::array<std::int64_t, 19> offsets() const {
        std::array<std::int64_t, 19> all;
        for (int i = 0; i < d3q19::q; ++i) all[i] = offset(i);
        return all;
    }
};

/// Density of the gas in a gas cell: its region's with the bubble model, 1 otherwise.
template <class T>
T gas_density(const LatticeState<T>& state, std::int64_t cell) {
    return state.bubble_pressure ? state.bubble_rho[state.bubble[cell]] : T(1);
}

/// Whether a cell has a fluid cell among its 18 neighbours. An interface cell without one
/// belongs to a droplet, film or spray of interface cells only, which the mass exchange between
/// liquid cells alone cannot move (see gas_outflow in stream_collide.cpp).
template <class T>
bool has_fluid_neighbour(const LatticeState<T>& state, std::int64_t cell) {
    for (int i = 1; i < d3q19::q; ++i)
        if ((state.flags[cell + state.offset(i)] & cell_type_mask) == cell_fluid) return true;
    return false;
}

}  // namespace lbmtrace::lbm
