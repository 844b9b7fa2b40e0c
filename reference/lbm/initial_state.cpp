#include "reference/lbm/initial_state.h"

#include <algorithm>
#include <cmath>

#include <tbb/parallel_for.h>

#include "reference/lbm/boundaries.h"
#include "reference/lbm/bubbles.h"
#include "reference/lbm/cell_flags.h"
#include "reference/lbm/collision.h"

namespace lbmtrace::lbm {

namespace {

/// The signed distance to the liquid, each shape's in units of its fill ramp, so that
/// clamp(0.5 - d, 0, 1) is the fill level and d = 0 still lies on every shape's surface.
double ramp_distance(const Scene& scene, const glm::dvec3& p) {
    double d = 1e30;
    for (const Shape& s : scene.liquid) d = std::min(d, s.signed_distance(p) / s.ramp);
    for (const Shape& s : scene.gas) d = std::max(d, -s.signed_distance(p) / s.ramp);
    return d;
}

bool inside_obstacle(const Scene& scene, const glm::dvec3& p) {
    for (const Shape& s : scene.obstacles)
        if (s.signed_distance(p) < 0) return true;
    return false;
}

/// Flags of one ghost cell: a wall if it lies beyond a non-periodic face, with the face's
/// index + 1 in `wall_face` when that face is a moving wall and the only one it lies beyond.
template <class T>
void classify_ghost(LatticeState<T>& state, const Scene& scene, int x, int y, int z) {
    const GridShape& s = state.shape;
    const int c[3] = {x, y, z};
    const int n[3] = {s.nx, s.ny, s.nz};
    int faces_beyond = 0, face = -1;
    for (int a = 0; a < 3; ++a) {
        if (state.periodic[a] || (c[a] >= 0 && c[a] < n[a])) continue;
        ++faces_beyond;
        face = 2 * a + (c[a] < 0 ? 0 : 1);
    }
    const std::int64_t cell = s.index(x, y, z);
    if (faces_beyond == 0) return;  // periodic ghost: filled by copy_periodic_ghosts
    state.flags[cell] = cell_wall;
    if (faces_beyond == 1 && scene.faces[face].type == BoundaryType::moving_wall)
        state.wall_face[cell] = std::uint8_t(face + 1);
}

}  // namespace

template <class T>
void set_equilibrium(LatticeState<T>& state, int buffer, std::int64_t cell, T rho, T ux, T uy,
                     T uz) {
    for (int i = 0; i < d3q19::q; ++i)
        state.f(buffer, i)[cell] = equilibrium_deviation(i, rho, ux, uy, uz);
}

template <class T>
DomainFacts initialise(LatticeState<T>& state, const Scene& scene) {
    GridShape& s = state.shape;
    s = GridShape{scene.cells.x, scene.cells.y, scene.cells.z};
    for (int a = 0; a < 3; ++a) state.periodic[a] = scene.periodic(a);
    state.atmosphere_face = atmosphere_face(scene);
    for (int face = 0; face < 6; ++face) {
        const FaceBoundary& b = scene.faces[face];
        if (b.type == BoundaryType::moving_wall)
            state.wall_velocity[face] = {T(b.velocity.x), T(b.velocity.y), T(b.velocity.z)};
    }
    const std::int64_t cells = s.storage_cells();
    state.flags.assign(cells, cell_gas);
    state.wall_face.assign(cells, 0);
    std::vector<T> fill(cells, T(0));

    // Ghost layer, then walls, liquid and gas of the interior from the analytic shapes.
    for (int z = -1; z <= s.nz; ++z)
        for (int y = -1; y <= s.ny; ++y)
            for (int x = -1; x <= s.nx; ++x)
                if (!s.inside(x, y, z)) classify_ghost(state, scene, x, y, z);
    tbb::parallel_for(0, s.nz, [&](int z) {
        for (int y = 0; y < s.ny; ++y)
            for (int x = 0; x < s.nx; ++x) {
                const std::int64_t cell = s.index(x, y, z);
                const glm::dvec3 centre(x + 0.5, y + 0.5, z + 0.5);
                if (inside_obstacle(scene, centre)) {
                    state.flags[cell] = cell_wall;
                    continue;
                }
                const double level = std::clamp(0.5 - ramp_distance(scene, centre), 0.0, 1.0);
                fill[cell] = T(level);
                state.flags[cell] = level >= 1.0   ? cell_fluid
                                    : level <= 0.0 ? cell_gas
                                                   : cell_interface;
            }
    });
    copy_periodic_ghosts(s, state.periodic, state.flags.data());

    // A fluid cell may not touch gas: such cells become interface cells (fill 1).
    std::vector<std::uint8_t> fixed = state.flags;
    bool any_gas = false, any_liquid = false;
    for (int z = 0; z < s.nz; ++z)
        for (int y = 0; y < s.ny; ++y)
            for (int x = 0; x < s.nx; ++x) {
                const std::int64_t cell = s.index(x, y, z);
                const std::uint8_t type = state.flags[cell];
                any_gas |= type == cell_gas || type == cell_interface;
                any_liquid |= type == cell_fluid || type == cell_interface;
                if (type == cell_wall) continue;
                bool wall_neighbour = false, gas_neighbour = false;
                for (int i = 1; i < d3q19::q; ++i) {
                    const std::uint8_t n = state.flags[cell + state.offset(i)];
                    wall_neighbour |= n == cell_wall;
                    gas_neighbour |= n == cell_gas;
                }
                std::uint8_t out = type;
                if (type == cell_fluid && gas_neighbour) out = cell_interface;
                if (wall_neighbour) out |= near_wall;
                fixed[cell] = out;
            }
    state.flags = std::move(fixed);
    copy_periodic_ghosts(s, state.periodic, state.flags.data());
    const bool free_surface = any_gas && any_liquid;
    // Gas regions: an enclosed one (a bubble) does not interrupt the liquid's pressure column.
    const int regions = free_surface ? label_gas_regions(state, state.bubble) : 0;
    std::vector<bool> atmosphere = atmosphere_regions(state, state.bubble, regions);
    if (scene.physics.atmosphere == atmosphere_auto &&
        std::none_of(atmosphere.begin(), atmosphere.end(), [](bool open) { return open; })) {
        // No gas at the top at the start (a full box): there is no atmosphere at all.
        state.atmosphere_face = atmosphere_none;
    }
    DomainFacts facts{any_gas, any_liquid};
    for (int r = 0; r < regions; ++r) facts.enclosed_gas = facts.enclosed_gas || !atmosphere[r];

    // Hydrostatic density along the dominant gravity axis: rho = exp(3 |g| depth). At rest the
    // gas pressure acts half a link above the topmost liquid cell of a column, whatever its
    // fill, so that cell's centre lies 0.5 deep and each cell below one more. The depth starts
    // again below walls and the atmosphere, not below an enclosed bubble.
    std::vector<T> density(cells, T(1));
    const glm::dvec3 g = scene.physics.gravity;
    if (scene.has_gravity() && any_liquid) {
        int axis = 0;
        for (int a = 1; a < 3; ++a)
            if (std::abs(g[a]) > std::abs(g[axis])) axis = a;
        const double strength = std::abs(g[axis]);
        const int down = g[axis] < 0 ? -1 : 1;
        const int n[3] = {s.nx, s.ny, s.nz};
        const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
        for (int j = 0; j < n[a2]; ++j)
            for (int i = 0; i < n[a1]; ++i) {
                int above = 0;
                for (int k = 0; k < n[axis]; ++k) {
                    int c[3];
                    c[axis] = down < 0 ? n[axis] - 1 - k : k;
                    c[a1] = i, c[a2] = j;
                    const std::int64_t cell = s.index(c[0], c[1], c[2]);
                    const std::uint8_t type = state.flags[cell] & cell_type_mask;
                    if (type == cell_gas && !atmosphere[state.bubble[cell]]) {
                        ++above;  // inside a bubble: the column above still presses down
                        continue;
                    }
                    if (type == cell_wall || type == cell_gas) {
                        above = 0;
                        continue;
                    }
                    density[cell] = T(std::exp(3.0 * strength * (above + 0.5)));
                    ++above;
                }
            }
    }

    // Distributions: equilibrium at rest (post-collision momentum rho g / 2, Guo).
    for (auto& buffer : state.distributions) buffer.assign(std::size_t(cells) * d3q19::q, T(0));
    // (0 is the rest state at rho = 1: the lattice stores f_i - w_i.)
    const T hx = T(0.5 * g.x), hy = T(0.5 * g.y), hz = T(0.5 * g.z);
    tbb::parallel_for(std::int64_t(0), cells, [&](std::int64_t cell) {
        const std::uint8_t type = state.flags[cell] & cell_type_mask;
        if (type == cell_fluid || type == cell_interface)
            set_equilibrium(state, 0, cell, density[cell], hx, hy, hz);
    });
    state.current = 0;

    if (free_surface) {
        state.mass.assign(cells, T(0));
        state.rho = density;
        state.fill.assign(cells, T(0));
        state.excess.assign(cells, T(0));
        state.excess_weight.assign(cells, T(0));
        state.conversion.assign(cells, 0);
        state.next_flags = state.flags;
        for (std::int64_t cell = 0; cell < cells; ++cell) {
            const std::uint8_t type = state.flags[cell] & cell_type_mask;
            if (type == cell_fluid) {
                state.mass[cell] = density[cell];
                state.fill[cell] = T(1);
            } else if (type == cell_interface) {
                state.mass[cell] = fill[cell] * density[cell];
                state.fill[cell] = fill[cell];
            }
        }
        copy_periodic_ghosts(s, state.periodic, state.fill.data());
    }
    return facts;
}

template DomainFacts initialise(LatticeState<float>&, const Scene&);
template DomainFacts initialise(LatticeState<double>&, const Scene&);
template void set_equilibrium(LatticeState<float>&, int, std::int64_t, float, float, float, float);
template void set_equilibrium(LatticeState<double>&, int, std::int64_t, double, double, double,
                              double);

}  // namespace lbmtrace::lbm
