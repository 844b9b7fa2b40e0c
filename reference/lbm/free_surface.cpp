#include "reference/lbm/free_surface.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>

#include "common/cell_flags.h"
#include "common/periodic_ghosts.h"
#include "reference/lbm/gas_exchange.h"

namespace lbmtrace::lbm {

namespace {

enum Conversion : std::uint8_t {
    convert_none = 0,
    convert_to_fluid = 1,
    convert_to_gas = 2,
};

std::uint8_t type_of(std::uint8_t flags) {
    return flags & cell_type_mask;
}

/// A cell's conversion mark lives in bits 5 and 6 of its next flags (free of the type and
/// near_wall bits) from mark_conversions to finish_conversion, which clears it; a byte a cell
/// less than a field of its own.
constexpr int mark_shift = 5;
constexpr std::uint8_t mark_bits = std::uint8_t(3u << mark_shift);
std::uint8_t mark_in(std::uint8_t next_flags) {
    return std::uint8_t((next_flags & mark_bits) >> mark_shift);
}
std::uint8_t with_mark(std::uint8_t flags, std::uint8_t mark) {
    return std::uint8_t((flags & ~mark_bits) | (mark << mark_shift));
}

/// The next flags of cell (x, y, z), any cell a neighbour lookup gives (a ghost cell's are its
/// flags, as are a row's that is not open: neither changes in the step; NextFlags), read while
/// other tasks may write theirs: in convert_cells each task rewrites its own cells' next flags
/// (their type) while its neighbours read their marks from the same bytes. Relaxed atomics:
/// plain byte loads and stores on x86, and no race. The flags read through a row that is not
/// open are not written in the step's conversion sweeps (finish_conversion writes only the
/// open rows').
std::uint8_t load_next_flags(const std::uint8_t& flags) {
    return std::atomic_ref<std::uint8_t>(const_cast<std::uint8_t&>(flags))
        .load(std::memory_order_relaxed);
}
template <class T>
std::uint8_t next_flags_at(const LatticeState<T>& state, int x, int y, int z) {
    return load_next_flags(state.next_flags.storage_row(y, z)[x + 1]);
}
/// The same for the neighbour of (x, y, z) in direction i, wrapped across periodic faces.
template <class T>
std::uint8_t neighbour_next_flags(const LatticeState<T>& state, int x, int y, int z, int i) {
    const auto c = neighbour_coords(state, x, y, z, i);
    return next_flags_at(state, c[0], c[1], c[2]);
}
/// Sets the next flags of the open row's cell x.
void set_next_flags(std::uint8_t* row, int x, std::uint8_t flags) {
    std::atomic_ref<std::uint8_t>(row[x]).store(flags, std::memory_order_relaxed);
}

/// Runs body(y, z, base) over the active rows (base: the storage index of x = 0), in parallel.
template <class T, class Body>
void for_active_rows(const LatticeState<T>& state, Body&& body) {
    const GridShape& s = state.shape;
    const int rows = s.ny * s.nz;
    tbb::parallel_for(tbb::blocked_range<int>(0, rows, 16), [&](const tbb::blocked_range<int>& r) {
        for (int row = r.begin(); row != r.end(); ++row) {
            if (!state.active_rows[row]) continue;
            const int y = row % s.ny, z = row / s.ny;
            body(y, z, s.index(0, y, z));
        }
    });
}

/// Runs body(x, y, z, cell) over the cells of the active rows, in parallel over rows.
template <class T, class Body>
void for_active_cells(const LatticeState<T>& state, Body&& body) {
    for_active_rows(state, [&](int y, int z, std::int64_t base) {
        for (int x = 0; x < state.shape.nx; ++x) body(x, y, z, base + x);
    });
}

/// near[x] = 1 where cell x of the row at `base` has an interface cell among its 18
/// neighbours, else 0. By storage offsets, through the ghost layer: a periodic axis' ghost
/// cells hold copies of the flags they wrap to (copied at the start and after every step), a
/// wall face's are walls. A whole row a direction at a time, so that it vectorises.
template <class T>
void interface_neighbours(const LatticeState<T>& state, const std::array<std::int64_t, 19>& offsets,
                          std::int64_t base, std::vector<std::uint8_t>& near) {
    const int nx = state.shape.nx;
    near.assign(std::size_t(nx), 0);
    std::uint8_t* out = near.data();
    for (int i = 1; i < d3q19::q; ++i) {
        const std::uint8_t* flags = state.flags.data() + base + offsets[i];
        for (int x = 0; x < nx; ++x)
            out[x] |= std::uint8_t((flags[x] & cell_type_mask) == cell_interface);
    }
}

/// Outward surface normal from the fill levels (central differences), pointing into the gas.
template <class T>
void surface_normal(const LatticeState<T>& state, int x, int y, int z, T (&n)[3]) {
    for (int a = 0; a < 3; ++a) {
        const int up = 2 * a + 1, down = 2 * a + 2;  // directions +axis and -axis
        n[a] = T(0.5) * (state.fill[wrapped_neighbour(state, x, y, z, down)] -
                         state.fill[wrapped_neighbour(state, x, y, z, up)]);
    }
}

/// Weight with which a cell holding `excess` hands it to its neighbour in direction i:
/// evenly, or along the normal (towards the gas when filling, towards the liquid when emptying).
template <class T>
T excess_share(ExcessMassModel model, const T (&normal)[3], T excess, int i) {
    if (model == ExcessMassModel::even) return T(1);
    const auto& e = d3q19::e[i];
    const T en = T(e[0]) * normal[0] + T(e[1]) * normal[1] + T(e[2]) * normal[2];
    return std::max(T(0), excess > 0 ? en : -en);
}

/// Sweep 4a: interface cells that filled (m > (1 + kappa) rho) or emptied (m < -kappa rho), and
/// interface cells left without a gas neighbour, which become fluid whatever their mass
/// (Thuerey 2007): nothing else would ever convert them, and a row of such cells under the
/// liquid would hold a front back. (The mirror rule, no fluid neighbour -> gas, is not applied:
/// it would delete every detached droplet in the step it detaches.) A thin cell of spray, under
/// a tenth full and touching neither a fluid cell nor an interface cell at least half full,
/// empties: it holds too little liquid to hand any to the gas it flows into (gas_outflow), so
/// it could not move, only speed up under gravity until the run is unstable.
template <class T>
void mark_conversions(LatticeState<T>& state, T kappa) {
    const std::array<std::int64_t, 19> offsets = state.offsets();
    for_active_cells(state, [&](int x, int y, int z, std::int64_t cell) {
        std::uint8_t mark = convert_none;
        if (type_of(state.flags[cell]) == cell_interface) {
            const T m = state.mass[cell], rho = state.rho.at(x, y, z);
            bool gas_neighbour = false, attached = false;
            // Flags and fill through the ghost layer (interface_neighbours).
            for (int i = 1; i < d3q19::q; ++i) {
                const std::int64_t n = cell + offsets[i];
                const std::uint8_t type = type_of(state.flags[n]);
                gas_neighbour |= type == cell_gas;
                attached |= type == cell_fluid ||
                            (type == cell_interface && state.fill[n] >= T(spray_attached_fill));
            }
            if (m > (T(1) + kappa) * rho || !gas_neighbour)
                mark = convert_to_fluid;
            else if (m < -kappa * rho || (!attached && m < T(spray_fill) * rho))
                mark = convert_to_gas;
        }
        // Every cell of the row: its bytes were opened unset (no other pass reads them in this
        // one).
        state.next_flags.row(y, z)[x] = with_mark(state.flags[cell], mark);
    });
}

template <class T>
bool next_to_mark(const LatticeState<T>& state, int x, int y, int z, std::uint8_t mark) {
    for (int i = 1; i < d3q19::q; ++i)
        if (mark_in(neighbour_next_flags(state, x, y, z, i)) == mark) return true;
    return false;
}

/// An emptied cell really becomes gas unless a neighbour fills: filling wins the conflict.
template <class T>
bool really_empties(const LatticeState<T>& state, int x, int y, int z) {
    return mark_in(next_flags_at(state, x, y, z)) == convert_to_gas &&
           !next_to_mark(state, x, y, z, convert_to_fluid);
}

/// Liquid that the gas cell (x, y, z) receives in this step from its interface neighbours with
/// no fluid neighbour (gas_outflow): each sender's share, computed as the sender computed it
/// in the interface pass from its post-collision state of the step before. The senders are the
/// cells that pass kept (state.droplets: interface cells whose flags said no fluid neighbour,
/// and the flags have not changed since).
template <class T>
T liquid_from_droplets(const LatticeState<T>& state, const CollisionParams<T>& p, bool forced,
                       int x, int y, int z) {
    T received = 0;
    if (state.droplets.empty()) return received;
    for (int i = 1; i < d3q19::q; ++i) {
        // The sender at cell + e_i sees this cell as its neighbour cell - e_i: direction i.
        const std::int64_t sender = wrapped_neighbour(state, x, y, z, i);
        // Droplets are interface cells, and the flags have not changed since the pass: most
        // neighbours are ruled out here, without the search (16% of a drop_splash 128^3 run).
        if (type_of(state.flags[sender]) != cell_interface) continue;
        const auto at = std::lower_bound(
            state.droplets.begin(), state.droplets.end(), sender,
            [](const auto& droplet, std::int64_t cell) { return droplet.first < cell; });
        if (at == state.droplets.end() || at->first != sender) continue;
        PostCollision<T> post;
        post_collision_from(at->second.data(), p, forced, post);
        const T rebuilt = rebuilt_from_gas(post, i, gas_density(state, sender - state.offset(i)));
        received += gas_outflow(post, i, rebuilt, state.fill[sender], p.gas_outflow_threshold);
    }
    return received;
}

/// Sweep 4b: every cell learns its type after the step. Filled cells become fluid and emptied
/// ones gas, each holding its excess mass; gas next to a filled cell, or receiving liquid from
/// a droplet, becomes interface at the equilibrium of its liquid neighbours' mean density and
/// velocity, with the liquid it received; fluid next to a cell that really empties becomes
/// interface, keeping its mass.
template <class T>
void convert_cells(LatticeState<T>& state, const CollisionParams<T>& p, bool forced) {
    const T shift = forced ? T(0.5) : T(0);
    const auto cell_moments = [&](const std::array<int, 3>& c, T& rho, T& jx, T& jy, T& jz) {
        T f[19];
        for (int j = 0; j < d3q19::q; ++j) f[j] = post_collision_f(state, j, c[0], c[1], c[2]);
        moments(f, rho, jx, jy, jz);
    };
    const std::array<std::int64_t, 19> offsets = state.offsets();
    const auto convert = [&](std::uint8_t* next_row, int x, int y, int z, std::int64_t cell,
                             bool near_interface) {
        // The flags with the mark, which the neighbours read until finish_conversion.
        std::uint8_t next = load_next_flags(next_row[x]);
        const std::uint8_t type = type_of(next);
        const auto set_type = [&](std::uint8_t t) { next = (next & ~cell_type_mask) | t; };
        const std::uint8_t mark = mark_in(next);
        // Gas or fluid with no interface neighbour is next to no mark (only interface cells
        // are marked), and gas then receives nothing: it stays as it is, without the scans
        // below.
        if ((type == cell_gas || type == cell_fluid) && !near_interface) return;
        const T received =
            type == cell_gas ? liquid_from_droplets(state, p, forced, x, y, z) : T(0);
        if (mark == convert_to_fluid) {
            set_type(cell_fluid);
            const T rho = state.rho.at(x, y, z);
            state.excess.add(x, y, z, state.mass[cell] - rho);
            state.mass[cell] = rho;
        } else if (mark == convert_to_gas && really_empties(state, x, y, z)) {
            set_type(cell_gas);
            state.excess.add(x, y, z, state.mass[cell]);
            state.mass[cell] = 0;
        } else if (type == cell_gas &&
                   (received > 0 || next_to_mark(state, x, y, z, convert_to_fluid))) {
            T rho_sum = 0, ux = 0, uy = 0, uz = 0;
            int count = 0;
            for (int i = 1; i < d3q19::q; ++i) {
                const auto c = neighbour_coords(state, x, y, z, i);
                const std::uint8_t nt = type_of(state.flags[state.shape.index(c[0], c[1], c[2])]);
                if (nt != cell_fluid && nt != cell_interface) continue;
                T rho, jx, jy, jz;
                cell_moments(c, rho, jx, jy, jz);
                rho_sum += rho;
                ux += jx / rho - shift * p.gx;
                uy += jy / rho - shift * p.gy;
                uz += jz / rho - shift * p.gz;
                ++count;
            }
            const T inv = T(1) / T(count);
            const T rho = rho_sum * inv;
            const T eq_ux = ux * inv + shift * p.gx, eq_uy = uy * inv + shift * p.gy,
                    eq_uz = uz * inv + shift * p.gz;
            for (int j = 0; j < d3q19::q; ++j)
                set_post_collision_f(state, j, x, y, z,
                                     equilibrium_deviation(j, rho, eq_ux, eq_uy, eq_uz));
            state.mass[cell] = received;
            state.rho.set(x, y, z, rho);
            set_type(cell_interface);
        } else if (type == cell_fluid) {
            bool next_to_new_gas = false;
            for (int i = 1; i < d3q19::q && !next_to_new_gas; ++i) {
                const auto c = neighbour_coords(state, x, y, z, i);
                next_to_new_gas =
                    state.shape.inside(c[0], c[1], c[2]) && really_empties(state, c[0], c[1], c[2]);
            }
            if (next_to_new_gas) {
                T rho, jx, jy, jz;
                cell_moments({x, y, z}, rho, jx, jy, jz);
                state.mass[cell] = rho;
                state.rho.set(x, y, z, rho);
                set_type(cell_interface);
            }
        }
        set_next_flags(next_row, x, next);
    };
    for_active_rows(state, [&](int y, int z, std::int64_t base) {
        thread_local std::vector<std::uint8_t> near;
        interface_neighbours(state, offsets, base, near);
        std::uint8_t* next_row = state.next_flags.row(y, z);
        for (int x = 0; x < state.shape.nx; ++x) convert(next_row, x, y, z, base + x, near[x] != 0);
    });
}

/// The interface neighbours of the cell (x, y, z) by the new flags: those that take a share of
/// its excess. excess_weight is 0 exactly where there are none (every share is >= 0, and with
/// none > 0 the count is taken).
template <class T>
int excess_takers(const LatticeState<T>& state, int x, int y, int z) {
    int takers = 0;
    for (int i = 1; i < d3q19::q; ++i)
        takers += type_of(neighbour_next_flags(state, x, y, z, i)) == cell_interface;
    return takers;
}

/// The total weight with which the holder of `excess` at (x, y, z) hands it to its interface
/// neighbours (by the new flags): the sum of their shares or, where the normal points away from
/// every taker, minus their count (even shares); 0 when it has no taker. Computed where it is
/// needed, not stored: it depends only on the new flags and the fill levels, which do not
/// change between the conversion and the end of the gather (4 B a cell less).
template <class T>
T excess_weight(const LatticeState<T>& state, ExcessMassModel model, const T (&normal)[3], T excess,
                int x, int y, int z) {
    T total = 0;
    for (int i = 1; i < d3q19::q; ++i) {
        if (type_of(neighbour_next_flags(state, x, y, z, i)) == cell_interface)
            total += excess_share(model, normal, excess, i);
    }
    // A count of at most 18, so -count is exactly the sum of 18 times -1.
    if (total == 0 && model == ExcessMassModel::normal) total = -T(excess_takers(state, x, y, z));
    return total;
}

/// Whether `holds(y', z')` is true for row (y, z) or one of its 8 neighbour rows (wrapped
/// across periodic faces; beyond a wall face there is no row).
template <class T, class Holds>
bool any_row_around(const LatticeState<T>& state, int y, int z, Holds&& holds) {
    const GridShape& s = state.shape;
    for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy) {
            int ny = y + dy, nz = z + dz;
            if (state.periodic[1]) ny = (ny + s.ny) % s.ny;
            if (state.periodic[2]) nz = (nz + s.nz) % s.nz;
            if (ny < 0 || nz < 0 || ny >= s.ny || nz >= s.nz) continue;
            if (holds(ny, nz)) return true;
        }
    return false;
}

/// Sweep 5b: interface cells gather their shares of the neighbours' excess mass.
template <class T>
void gather_excess(LatticeState<T>& state, ExcessMassModel model) {
    for_active_rows(state, [&](int y, int z, std::int64_t base) {
        // Most rows have no excess near them: their interface cells gain 0 (still added, so
        // that every mass is written as in the general case, -0 included).
        const bool near = any_row_around(
            state, y, z, [&](int ny, int nz) { return state.excess.row_holds_any(ny, nz); });
        const std::uint8_t* next_row = state.next_flags.row(y, z);
        for (int x = 0; x < state.shape.nx; ++x) {
            const std::int64_t cell = base + x;
            if (type_of(next_row[x]) != cell_interface) continue;
            T gained = 0;
            for (int i = 1; i < d3q19::q && near; ++i) {
                const auto c = neighbour_coords(state, x, y, z, i);
                const T excess = state.excess.at_any(c[0], c[1], c[2]);
                if (excess == 0) continue;
                T normal[3] = {0, 0, 0};
                if (model == ExcessMassModel::normal)
                    surface_normal(state, c[0], c[1], c[2], normal);
                const T total = excess_weight(state, model, normal, excess, c[0], c[1], c[2]);
                if (total == 0) continue;
                // The neighbour hands its excess on along the opposite direction.
                const T share = model == ExcessMassModel::normal && total > 0
                                    ? excess_share(model, normal, excess, d3q19::opposite[i])
                                    : T(1);
                gained += excess * share / std::abs(total);
            }
            state.mass[cell] += gained;
        }
    });
}

/// Sweep 6, after the gather (which reads the neighbours' fill for their normals, so it cannot
/// write the fill itself): every cell of the active rows gets its fill level (m / rho clamped to
/// [0, 1] for interface cells), cells that handed their excess on hold none, and the new flags
/// become the flags. One pass, cell by cell; it also counts the cells whose type changed.
template <class T>
ConversionCounts finish_conversion(LatticeState<T>& state) {
    tbb::combinable<ConversionCounts> counted;
    for_active_rows(state, [&](int y, int z, std::int64_t base) {
        ConversionCounts& counts = counted.local();
        const std::uint8_t* next_row = state.next_flags.row(y, z);
        for (std::int64_t cell = base; cell < base + state.shape.nx; ++cell) {
            const std::uint8_t next = next_row[cell - base];
            const std::uint8_t before = type_of(state.flags[cell]);
            const std::uint8_t after = type_of(next);
            if (before != after) {
                counts.to_fluid += after == cell_fluid;
                counts.to_gas += after == cell_gas;
                counts.new_interface += after == cell_interface;
            }
            state.fill[cell] =
                after == cell_fluid ? T(1)
                : after == cell_interface
                    ? std::clamp(state.mass[cell] / state.rho.at(int(cell - base), y, z), T(0),
                                 T(1))
                    : T(0);
            state.flags[cell] = with_mark(next, convert_none);
        }
        // Cells that handed their excess on (excess_takers reads the next flags, not written in
        // this sweep), and every 0; the density stays with the interface cells alone.
        state.excess.drop_if(y, z, [&](int x, T amount) {
            return amount == T(0) || excess_takers(state, x, y, z) > 0;
        });
        state.rho.drop_if(
            y, z, [&](int x, T) { return type_of(state.flags[base + x]) != cell_interface; });
    });
    // Integer counts: the sum is the same in any order.
    ConversionCounts total;
    counted.combine_each([&](const ConversionCounts& c) {
        total.to_fluid += c.to_fluid;
        total.to_gas += c.to_gas;
        total.new_interface += c.new_interface;
    });
    return total;
}

/// update_active_rows; with `after_conversion`, only the rows that were active are scanned. A
/// row holds interface cells or excess mass only where the conversion sweeps ran (the active
/// rows): elsewhere the flags and the excess have not changed since they were found to hold
/// neither.
template <class T>
void mark_active_rows(LatticeState<T>& state, bool after_conversion) {
    const GridShape& s = state.shape;
    const int rows = s.ny * s.nz;
    std::vector<std::uint8_t> busy(rows, 0);
    tbb::parallel_for(0, rows, [&](int row) {
        if (after_conversion && !state.active_rows[row]) return;
        const int y = row % s.ny, z = row / s.ny;
        const std::int64_t base = s.index(0, y, z);
        const std::uint8_t* flags = state.flags.data() + base;
        unsigned any = 0;  // the whole row without a branch: most rows have neither
        for (int x = 0; x < s.nx; ++x) any |= unsigned(type_of(flags[x]) == cell_interface);
        busy[row] = std::uint8_t(any | unsigned(state.excess.row_holds_any(y, z)));
    });
    state.active_rows.assign(rows, 0);
    tbb::parallel_for(0, rows, [&](int row) {
        const int y = row % s.ny, z = row / s.ny;
        state.active_rows[row] = std::uint8_t(
            any_row_around(state, y, z, [&](int ny, int nz) { return busy[ny + s.ny * nz] != 0; }));
    });
}

}  // namespace

template <class T>
void update_active_rows(LatticeState<T>& state) {
    mark_active_rows(state, false);
}

template <class T>
ConversionCounts convert_and_redistribute(LatticeState<T>& state, const Physics& physics,
                                          const CollisionParams<T>& params, bool forced) {
    state.next_flags.open(state.shape, state.active_rows, state.flags);
    mark_conversions(state, T(physics.kappa));
    convert_cells(state, params, forced);
    gather_excess(state, physics.excess_mass);

    const ConversionCounts counts = finish_conversion(state);
    state.next_flags.close();
    const GridShape& s = state.shape;
    copy_periodic_ghosts(s, state.periodic, state.flags.data());
    copy_periodic_ghosts(s, state.periodic, state.fill.data());
    mark_active_rows(state, true);
    return counts;
}

template ConversionCounts convert_and_redistribute(LatticeState<float>&, const Physics&,
                                                   const CollisionParams<float>&, bool);
template ConversionCounts convert_and_redistribute(LatticeState<double>&, const Physics&,
                                                   const CollisionParams<double>&, bool);
template void update_active_rows(LatticeState<float>&);
template void update_active_rows(LatticeState<double>&);

}  // namespace lbmtrace::lbm
