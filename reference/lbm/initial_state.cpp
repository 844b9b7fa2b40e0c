#include "reference/lbm/initial_state.h"

#include <cmath>

#include <tbb/parallel_for.h>

#include "common/cell_flags.h"
#include "common/initial_state.h"
#include "reference/lbm/collision.h"

namespace lbmtrace::lbm {

template <class T>
void set_equilibrium(LatticeState<T>& state, int buffer, std::int64_t cell, T rho, T ux, T uy,
                     T uz) {
    for (int i = 0; i < d3q19::q; ++i)
        state.f(buffer, i)[cell] = equilibrium_deviation(i, rho, ux, uy, uz);
}

template <class T>
DomainFacts initialise(LatticeState<T>& state, const Scene& scene, bool full_pipeline,
                       bool two_buffers) {
    const InitialState init = rasterise_initial_state(scene, full_pipeline);
    const GridShape& s = init.shape;
    state.shape = s;
    state.periodic = init.periodic;
    state.atmosphere_face = init.atmosphere_face;
    for (int face = 0; face < 6; ++face)
        for (int a = 0; a < 3; ++a) state.wall_velocity[face][a] = T(init.wall_velocity[face][a]);
    state.flags = init.flags;
    state.moving_walls = scene.moving_walls();
    if (state.moving_walls) state.wall_face = init.wall_face;  // 1 B a cell only where read
    state.bubble = init.gas_region;
    const std::int64_t cells = s.storage_cells();
    std::vector<T> density(cells);
    for (std::int64_t cell = 0; cell < cells; ++cell) density[cell] = T(init.density[cell]);

    // Distributions: equilibrium at rest (post-collision momentum rho g / 2, Guo).
    state.in_place = !two_buffers;
    state.streamed = false;
    state.distributions[0].assign(std::size_t(cells) * d3q19::q, T(0));
    if (state.in_place)
        state.distributions[1] = {};
    else
        state.distributions[1].assign(std::size_t(cells) * d3q19::q, T(0));
    // (0 is the rest state at rho = 1: the lattice stores f_i - w_i.)
    const glm::dvec3 g = scene.physics.gravity;
    const T hx = T(0.5 * g.x), hy = T(0.5 * g.y), hz = T(0.5 * g.z);
    tbb::parallel_for(std::int64_t(0), cells, [&](std::int64_t cell) {
        const std::uint8_t type = state.flags[cell] & cell_type_mask;
        if (type == cell_fluid || type == cell_interface)
            set_equilibrium(state, 0, cell, density[cell], hx, hy, hz);
    });
    state.current = 0;

    if (init.free_surface()) {
        state.mass.assign(cells, T(0));
        assign_interface_density(state, density);
        state.fill.assign(cells, T(0));
        state.excess.reset(s);
        state.next_flags = NextFlags{};  // no row open
        for (std::int64_t cell = 0; cell < cells; ++cell) {
            const std::uint8_t type = state.flags[cell] & cell_type_mask;
            state.fill[cell] = T(init.fill[cell]);
            if (type == cell_fluid) state.mass[cell] = density[cell];
        }
        // Tracked mass of the interior's interface cells (ghost cells carry none).
        for (int z = 0; z < s.nz; ++z)
            for (int y = 0; y < s.ny; ++y)
                for (int x = 0; x < s.nx; ++x) {
                    const std::int64_t cell = s.index(x, y, z);
                    if ((state.flags[cell] & cell_type_mask) == cell_interface)
                        state.mass[cell] = state.fill[cell] * density[cell];
                }
    }
    return init.facts;
}

template DomainFacts initialise(LatticeState<float>&, const Scene&, bool, bool);
template DomainFacts initialise(LatticeState<double>&, const Scene&, bool, bool);
template void set_equilibrium(LatticeState<float>&, int, std::int64_t, float, float, float, float);
template void set_equilibrium(LatticeState<double>&, int, std::int64_t, double, double, double,
                              double);

}  // namespace lbmtrace::lbm
