#include "common/initial_state.h"

#include <algorithm>
#include <cmath>

#include <tbb/parallel_for.h>

#include "common/cell_flags.h"
#include "common/gas_regions.h"
#include "common/lattice.h"
#include "common/periodic_ghosts.h"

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
void classify_ghost(InitialState& state, const Scene& scene, int x, int y, int z) {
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

/// Hydrostatic density along the dominant gravity axis: rho = exp(3 |g| depth). At rest the
/// gas pressure acts half a link above the topmost liquid cell of a column, whatever its fill,
/// so that cell's centre lies 0.5 deep and each cell below one more. The depth starts again
/// below walls and the atmosphere, not below an enclosed bubble.
void hydrostatic_density(InitialState& state, const glm::dvec3& g,
                         const std::vector<bool>& atmosphere) {
    const GridShape& s = state.shape;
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
                if (type == cell_gas && !state.gas_region.empty() &&
                    !atmosphere[std::size_t(state.gas_region[cell])]) {
                    ++above;  // inside a bubble: the column above still presses down
                    continue;
                }
                if (type == cell_wall || type == cell_gas) {
                    above = 0;
                    continue;
                }
                state.density[cell] = std::exp(3.0 * strength * (above + 0.5));
                ++above;
            }
        }
}

}  // namespace

InitialState rasterise_initial_state(const Scene& scene, bool full_pipeline) {
    InitialState state;
    state.full_pipeline = full_pipeline;
    GridShape& s = state.shape;
    s = GridShape{scene.cells.x, scene.cells.y, scene.cells.z};
    for (int a = 0; a < 3; ++a) state.periodic[a] = scene.periodic(a);
    state.atmosphere_face = atmosphere_face(scene);
    for (int face = 0; face < 6; ++face) {
        const FaceBoundary& b = scene.faces[face];
        if (b.type == BoundaryType::moving_wall) state.wall_velocity[face] = b.velocity;
    }
    const std::int64_t cells = s.storage_cells();
    state.flags.assign(cells, cell_gas);
    state.wall_face.assign(cells, 0);
    std::vector<double> level(cells, 0.0);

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
                const double f = std::clamp(0.5 - ramp_distance(scene, centre), 0.0, 1.0);
                level[cell] = f;
                state.flags[cell] = f >= 1.0 ? cell_fluid : f <= 0.0 ? cell_gas : cell_interface;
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
                    const std::uint8_t n =
                        state
                            .flags[cell + s.offset(d3q19::e[i][0], d3q19::e[i][1], d3q19::e[i][2])];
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
    state.facts = DomainFacts{any_gas, any_liquid};

    // Gas regions: an enclosed one (a bubble) does not interrupt the liquid's pressure column.
    if (state.free_surface())
        state.gas_regions = label_gas_regions(s, state.periodic, state.flags, state.gas_region);
    const std::vector<bool> atmosphere =
        atmosphere_regions(s, state.atmosphere_face, state.gas_region, state.gas_regions);
    if (scene.physics.atmosphere == atmosphere_auto &&
        std::none_of(atmosphere.begin(), atmosphere.end(), [](bool open) { return open; }))
        state.atmosphere_face = atmosphere_none;  // no gas at the top at the start: no atmosphere
    for (int r = 0; r < state.gas_regions; ++r)
        state.facts.enclosed_gas = state.facts.enclosed_gas || !atmosphere[std::size_t(r)];

    state.density.assign(cells, 1.0);
    if (any_liquid && hydrostatic_start(scene, full_pipeline).run)
        hydrostatic_density(state, scene.physics.gravity, atmosphere);

    state.fill.assign(cells, 0.0);
    for (std::int64_t cell = 0; cell < cells; ++cell) {
        const std::uint8_t type = state.flags[cell] & cell_type_mask;
        if (type == cell_fluid) state.fill[cell] = 1.0;
        if (type == cell_interface) state.fill[cell] = level[cell];
    }
    copy_periodic_ghosts(s, state.periodic, state.fill.data());
    return state;
}

}  // namespace lbmtrace::lbm
