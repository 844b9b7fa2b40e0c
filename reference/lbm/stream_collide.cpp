#include "reference/lbm/stream_collide.h"

#include <algorithm>
#include <array>
#include <utility>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "common/cell_flags.h"
#include "common/periodic_ghosts.h"
#include "reference/lbm/gas_exchange.h"

namespace lbmtrace::lbm {

namespace {

/// How many rows ahead the sweep prefetches (at 128^3 on one thread: none 69, one row 83 MLUPs).
constexpr int prefetch_rows = 1;

/// Plain fluid cells in a row that end a run of the wall-and-interface path (sweep): a shorter
/// stretch goes with the run, a longer one to the plain path, which loads no flags.
constexpr int plain_stretch = 16;

/// Lattice sound speed squared: the instability bound on |u|^2.
template <class T>
constexpr T sound_speed_squared = T(1.0 / 3.0);

/// Bit 1 of a sweep's mask: the update is outside the scene's plausible range.
template <class T>
[[gnu::always_inline]] inline unsigned implausible_bit(const CollisionResult<T>& r,
                                                       const CollisionParams<T>& p) {
    return 2u * (unsigned(r.u2 > p.plausible_u2) | unsigned(r.rho < p.plausible_rho_min) |
                 unsigned(r.rho > p.plausible_rho_max));
}

/// A cell update's bits for the sweep's mask: bit 0 unstable (rho <= 0 or |u|^2 above c_s^2,
/// NaN included), bit 1 implausible.
template <class T>
[[gnu::always_inline]] inline unsigned update_bits(const CollisionResult<T>& r,
                                                   const CollisionParams<T>& p) {
    return unsigned(!(r.rho > T(0))) | unsigned(!(r.u2 <= sound_speed_squared<T>)) |
           implausible_bit(r, p);
}

/// The loop of a vectorised run of cells x0 <= x < x1: load(x, f) the cell's incoming values,
/// collide, store(x, f, r) the results; the cells' mask bits and clamps summed into bad and
/// clamped. Inlined into each run with its lambdas, so that the loop vectorises along x.
template <class T, CollisionModel model, bool with_force, class Load, class Store>
[[gnu::always_inline]] inline void collide_cells(int x0, int x1, const CollisionParams<T>& p,
                                                 unsigned& bad, std::int64_t& clamped, Load&& load,
                                                 Store&& store) {
    unsigned row_bad = 0, row_clamped = 0;
#pragma GCC ivdep
    for (int x = x0; x < x1; ++x) {
        T f[19];
        load(x, f);
        CollisionResult<T> r;
        collide<T, model, with_force>(f, p, r);
        store(x, f, r);
        row_bad |= update_bits(r, p);
        row_clamped += unsigned(r.clamped);
    }
    bad |= row_bad;
    clamped += row_clamped;
}

/// Bulk fluid cells away from walls and interface: pure pull streaming and collision,
/// branch-free so that it vectorises along x.
template <class T, CollisionModel model, bool with_force>
[[gnu::noinline]] void stream_collide_run(T* const (&src)[19], T* const (&dst)[19], int x0, int x1,
                                          const CollisionParams<T>& p, unsigned& bad,
                                          std::int64_t& clamped) {
    collide_cells<T, model, with_force>(
        x0, x1, p, bad, clamped,
        [&](int x, T(&f)[19]) LBMTRACE_UNROLLED {
            static_for<19>([&](auto i) LBMTRACE_UNROLLED { f[i] = src[i][x]; });
        },
        [&](int x, const T(&f)[19], const CollisionResult<T>&) LBMTRACE_UNROLLED {
            static_for<19>([&](auto i) LBMTRACE_UNROLLED { dst[i][x] = f[i]; });
        });
}

/// Whether the row of nx cells from storage index `base` holds a fluid or interface cell.
template <class T>
bool liquid_in_row(const LatticeState<T>& state, std::int64_t base) {
    const std::uint8_t* flags = state.flags.data() + base;
    for (int x = 0; x < state.shape.nx; ++x)
        if (is_liquid(flags[x])) return true;
    return false;
}

/// Which of the three sweeps a pass is: pull streaming between two buffers, or the first or
/// second sweep of an in-place pair (stream_collide.h).
enum class Layout { pull, in_place_first, in_place_second };

/// One row's addresses, indexed by direction i and the row's x: `in` what streams into the cell
/// along e_i, `out` the cell's own post-collision f_opp(i) (what a wall returns as f_i), `dst`
/// where the cell's new f_i goes. With A_j the buffer's block of direction j and x the cell:
///   pull:   in A_i[x - e_i] (source buffer), out A_opp(i)[x], dst A_i[x] (other buffer);
///   first:  in A_i[x - e_i], out A_opp(i)[x], dst A_opp(i)[x + e_i];
///   second: in A_opp(i)[x], out A_i[x - e_i], dst A_i[x].
/// After the first sweep A_opp(i)[x + e_i] holds f*_i of x: the second's in is what streamed
/// in along e_i, its out the cell's own f*_opp(i) sent to a wall (it sits in the wall's slot).
/// Before the sweep, in and out hold the previous step's post-collision values: in[i][x] is f*_i
/// of x - e_i, out[i][x] f*_opp(i) of x, in every layout. An `in` slot that streams from a gas
/// cell belongs to x alone, so the interface pass may put the rebuilt value there.
template <class T>
struct Rows {
    T* in[19];
    const T* out[19];
    T* dst[19];
};

template <class T>
Rows<T> row_addresses(LatticeState<T>& state, Layout layout, std::int64_t base) {
    Rows<T> r;
    const int src = state.current, dst = 1 - src;
    for (int i = 0; i < d3q19::q; ++i) {
        const int o = d3q19::opposite[i];
        const std::int64_t off = state.offset(i);
        switch (layout) {
            case Layout::pull:
                r.in[i] = state.f(src, i) + base - off;
                r.out[i] = state.f(src, o) + base;
                r.dst[i] = state.f(dst, i) + base;
                break;
            case Layout::in_place_first:
                r.in[i] = state.f(0, i) + base - off;
                r.out[i] = state.f(0, o) + base;
                r.dst[i] = state.f(0, o) + base + off;
                break;
            case Layout::in_place_second:
                r.in[i] = state.f(0, o) + base;
                r.out[i] = state.f(0, i) + base - off;
                r.dst[i] = state.f(0, i) + base;
                break;
        }
    }
    return r;
}

/// Sweeps 1-2 of the interface cells, run over them before the streaming sweep while the
/// buffer still holds the previous step's post-collision state (Rows): the mass exchange
/// dm_i = s_i (f_in - f_out), s = 1 against fluid, the upwind fill against interface, 0 against
/// walls; each distribution arriving from gas rebuilt from the gas pressure (rho_G the density
/// of the gas it comes from: 1, or its bubble's) and written into the slot the sweep streams it
/// in from; a cell with no fluid neighbour also hands liquid to the gas cells it flows into
/// (gas_outflow), and is kept in state.droplets with its post-collision values for the
/// receivers (free_surface.cpp). Each cell writes only its own mass and slots, so rows run in
/// parallel; the arithmetic and its order are those of the cell's own update, so the result
/// does not depend on the layout or the thread count.
template <class T>
void exchange_interface_mass(LatticeState<T>& state, const CollisionParams<T>& p, Layout layout,
                             bool forced) {
    const GridShape& s = state.shape;
    const int rows = s.ny * s.nz;
    using Droplet = std::pair<std::int64_t, std::array<T, 19>>;
    tbb::enumerable_thread_specific<std::vector<Droplet>> found;
    const std::array<std::int64_t, 19> offsets = state.offsets();
    tbb::parallel_for(tbb::blocked_range<int>(0, rows, 8), [&](const tbb::blocked_range<int>& r) {
        for (int row = r.begin(); row != r.end(); ++row) {
            if (!state.active_rows[row]) continue;
            const int y = row % s.ny, z = row / s.ny;
            const std::int64_t base = s.index(0, y, z);
            const Rows<T> rows_at = row_addresses(state, layout, base);
            for (int x = 0; x < s.nx; ++x) {
                const std::int64_t cell = base + x;
                if ((state.flags[cell] & cell_type_mask) != cell_interface) continue;
                std::uint32_t from_gas = 0;
                bool fluid_neighbour = false;
                T dm = 0;
                for (int i = 1; i < d3q19::q; ++i) {
                    const std::int64_t n = cell - offsets[i];
                    const std::uint8_t type = state.flags[n] & cell_type_mask;
                    if (type == cell_wall) continue;
                    if (type == cell_gas) {
                        from_gas |= 1u << i;
                        continue;
                    }
                    fluid_neighbour |= type == cell_fluid;
                    // Against interface, the fill of the cell the net flow leaves (donor-cell
                    // upwinding, the same s on both sides of the link).
                    const T flow = rows_at.in[i][x] - rows_at.out[i][x];
                    const T s_i = type == cell_fluid ? T(1)
                                  : flow > 0         ? state.fill[n]
                                                     : state.fill[cell];
                    dm += s_i * flow;
                }
                if (from_gas || !fluid_neighbour) {
                    std::array<T, 19> f;
                    for (int j = 0; j < d3q19::q; ++j) f[j] = rows_at.out[d3q19::opposite[j]][x];
                    PostCollision<T> post;
                    post_collision_from(f.data(), p, forced, post);
                    const T fill = state.fill[cell];
                    for (int i = 1; i < d3q19::q; ++i) {
                        if (!(from_gas & (1u << i))) continue;
                        const T rebuilt =
                            rebuilt_from_gas(post, i, gas_density(state, cell - offsets[i]));
                        rows_at.in[i][x] = rebuilt;
                        if (!fluid_neighbour)
                            dm -= gas_outflow(post, i, rebuilt, fill, p.gas_outflow_threshold);
                    }
                    if (!fluid_neighbour) found.local().emplace_back(cell, f);
                }
                state.mass[cell] += dm;
            }
        }
    });
    state.droplets.clear();
    for (const auto& part : found)
        state.droplets.insert(state.droplets.end(), part.begin(), part.end());
    std::sort(state.droplets.begin(), state.droplets.end(),
              [](const Droplet& a, const Droplet& b) { return a.first < b.first; });
}

/// Any cell next to a wall, and interface cells: pull what streams in (interface cells find the
/// values from gas already rebuilt in their slots, exchange_interface_mass); walls bounce back
/// (halfway, with the moving-wall term 6 w_i rho_0 e_i.u_w); collide (every liquid cell feels
/// the body force, droplets and films included). With a free surface the density goes to
/// rho[x], the row's scratch (interface cells keep theirs: keep_interface_density).
template <class T, CollisionModel model, bool with_force, bool free_surface>
inline void stream_collide_cell(LatticeState<T>& state, const CollisionParams<T>& p,
                                const Rows<T>& rows, const std::array<std::int64_t, 19>& offsets,
                                int x, std::int64_t cell, T* rho, unsigned& bad,
                                std::int64_t& clamped) {
    const std::uint8_t type = state.flags[cell] & cell_type_mask;
    if (type != cell_fluid && (!free_surface || type != cell_interface)) return;
    T f[19];
    f[0] = rows.in[0][x];
    for (int i = 1; i < d3q19::q; ++i) {
        const std::int64_t n = cell - offsets[i];
        if ((state.flags[n] & cell_type_mask) != cell_wall) {
            f[i] = rows.in[i][x];
            continue;
        }
        T back = rows.out[i][x];
        if (const int face = state.moving_walls ? state.wall_face[n] : 0) {
            const auto& u = state.wall_velocity[face - 1];
            const auto& e = d3q19::e[i];
            back += T(6 * d3q19::w[i]) * (T(e[0]) * u[0] + T(e[1]) * u[1] + T(e[2]) * u[2]);
        }
        f[i] = back;
    }
    CollisionResult<T> r;
    collide<T, model, with_force>(f, p, r);
    for (int i = 0; i < d3q19::q; ++i) rows.dst[i][x] = f[i];
    if constexpr (free_surface) rho[x] = r.rho;
    bad |= update_bits(r, p);
    clamped += r.clamped;
}

/// A run of liquid cells next to walls or interface, with no gas or wall cell among them and no
/// moving wall in the scene: stream_collide_cell's update, branch-free so that it vectorises
/// along x. Each direction takes the wall's bounce-back or what streams in by a select on the
/// neighbour's flags (all contiguous along x); with a free surface each cell's density goes to
/// rho[x], the row's scratch. The same arithmetic in the same order as the per-cell path, so the
/// same bits. The bounce-back slot out[i][x] may be one that cell x - e_i of this run writes; it is
/// read only where x - e_i is a wall, which is not in the run.
template <class T, CollisionModel model, bool with_force, bool free_surface>
[[gnu::noinline]] void stream_collide_liquid_run(const Rows<T>& rows,
                                                 const std::uint8_t* const (&from)[19], T* rho,
                                                 int x0, int x1, const CollisionParams<T>& p,
                                                 unsigned& bad, std::int64_t& clamped) {
    collide_cells<T, model, with_force>(
        x0, x1, p, bad, clamped,
        [&](int x, T(&f)[19]) LBMTRACE_UNROLLED {
            f[0] = rows.in[0][x];
            static_for<18>([&](auto k) LBMTRACE_UNROLLED {
                constexpr int i = k + 1;
                // Both loaded, then selected: a select of loads vectorises, a branch does not.
                const T streamed = rows.in[i][x], back = rows.out[i][x];
                f[i] = (from[i][x] & cell_type_mask) == cell_wall ? back : streamed;
            });
        },
        [&](int x, const T(&f)[19], const CollisionResult<T>& r) LBMTRACE_UNROLLED {
            static_for<19>([&](auto i) LBMTRACE_UNROLLED { rows.dst[i][x] = f[i]; });
            if constexpr (free_surface) rho[x] = r.rho;
        });
}

/// The row's interface cells keep the density of this collision: LatticeState::rho holds
/// exactly them, rebuilt in x order from the sweep's scratch row.
template <class T>
void keep_interface_density(LatticeState<T>& state, const std::uint8_t* flags, int y, int z,
                            const T* rho) {
    auto& held = state.rho.row(y, z);
    held.clear();
    for (int x = 0; x < state.shape.nx; ++x)
        if ((flags[x] & cell_type_mask) == cell_interface) held.push_back({x, rho[x]});
}

template <class T, CollisionModel model, bool with_force, bool free_surface, Layout layout>
SweepReport sweep(LatticeState<T>& state, const CollisionParams<T>& p) {
    const GridShape& s = state.shape;
    const int rows = s.ny * s.nz;
    std::vector<unsigned> row_bad(rows, 0);
    std::vector<std::int64_t> row_clamped(rows, 0);
    const std::array<std::int64_t, 19> offsets = state.offsets();
    const bool moving_walls = state.moving_walls;
    tbb::parallel_for(tbb::blocked_range<int>(0, rows, 8), [&](const tbb::blocked_range<int>& r) {
        for (int row = r.begin(); row != r.end(); ++row) {
            const int y = row % s.ny, z = row / s.ny;
            const std::int64_t base = s.index(0, y, z);
            // A row of gas and walls only has nothing to stream: its lines are not touched (and
            // it holds no interface cell).
            if (!liquid_in_row(state, base)) {
                if constexpr (free_surface) state.rho.row(y, z).clear();
                continue;
            }
            // The density of each cell this row's sweep collides (free surface only).
            thread_local std::vector<T> rho_row;
            if constexpr (free_surface) rho_row.resize(std::size_t(s.nx));
            T* const rho = free_surface ? rho_row.data() : nullptr;
            const Rows<T> addresses = row_addresses(state, layout, base);
            const auto& src_row = addresses.in;
            const auto& dst_row = addresses.dst;
            // 38 streams per row are more than the hardware prefetchers follow: ask for the
            // next row's lines while this one is computed (unless it has nothing to stream).
            const int next = row + prefetch_rows;
            const std::int64_t ahead =
                next < rows ? s.index(0, next % s.ny, next / s.ny) - base : 0;
            if (next < rows && liquid_in_row(state, base + ahead)) {
                for (int i = 0; i < d3q19::q; ++i)
                    for (int x = 0; x < s.nx; x += 64 / int(sizeof(T))) {
                        __builtin_prefetch(src_row[i] + ahead + x, 0, 3);
                        __builtin_prefetch(dst_row[i] + ahead + x, 1, 3);
                    }
            }
            const std::uint8_t* flags = state.flags.data() + base;
            unsigned bad = 0;
            std::int64_t clamped = 0;
            int x = 0;
            while (x < s.nx) {
                // A run of plain fluid cells (no wall, gas or interface work) goes vectorised.
                int end = x;
                while (end < s.nx && flags[end] == cell_fluid) ++end;
                if (end > x) {
                    stream_collide_run<T, model, with_force>(src_row, dst_row, x, end, p, bad,
                                                             clamped);
                    x = end;
                    continue;
                }
                // So does a run of liquid cells next to walls or interface, where no wall moves
                // (the per-cell path adds the moving wall's term). It takes short stretches of
                // plain fluid cells with it and leaves a long one to the plain path above.
                if (!moving_walls && is_liquid(flags[x])) {
                    int plain = 0;
                    while (end < s.nx && is_liquid(flags[end]) && plain < plain_stretch)
                        plain = flags[end++] == cell_fluid ? plain + 1 : 0;
                    if (plain == plain_stretch) end -= plain_stretch;
                    const std::uint8_t* from[19];
                    for (int i = 0; i < d3q19::q; ++i) from[i] = flags - offsets[i];
                    stream_collide_liquid_run<T, model, with_force, free_surface>(
                        addresses, from, rho, x, end, p, bad, clamped);
                    x = end;
                    continue;
                }
                // Runs of gas and wall cells are skipped here, without a call per cell.
                while (x < s.nx && !is_liquid(flags[x])) ++x;
                if (x == s.nx || flags[x] == cell_fluid) continue;
                stream_collide_cell<T, model, with_force, free_surface>(
                    state, p, addresses, offsets, x, base + x, rho, bad, clamped);
                ++x;
            }
            if constexpr (free_surface) keep_interface_density(state, flags, y, z, rho);
            row_bad[row] = bad;
            row_clamped[row] = clamped;
        }
    });
    if constexpr (layout == Layout::pull) state.current = 1 - state.current;
    state.streamed = layout == Layout::in_place_first;
    SweepReport report;
    for (int row = 0; row < rows; ++row) {
        report.unstable |= (row_bad[row] & 1u) != 0;
        report.implausible |= (row_bad[row] & 2u) != 0;
        report.clamped += row_clamped[row];
    }
    return report;
}

template <class T, CollisionModel model, Layout layout>
SweepReport sweep_in(LatticeState<T>& state, const CollisionParams<T>& p, bool with_force,
                     bool free_surface) {
    if (!free_surface)
        return with_force ? sweep<T, model, true, false, layout>(state, p)
                          : sweep<T, model, false, false, layout>(state, p);
    exchange_interface_mass(state, p, layout, with_force);
    return with_force ? sweep<T, model, true, true, layout>(state, p)
                      : sweep<T, model, false, true, layout>(state, p);
}

/// The layout of this sweep.
template <class T>
Layout layout_of(const LatticeState<T>& state) {
    if (!state.in_place) return Layout::pull;
    return state.streamed ? Layout::in_place_second : Layout::in_place_first;
}

template <class T, CollisionModel model>
SweepReport sweep_with(LatticeState<T>& state, const CollisionParams<T>& p, bool with_force,
                       bool free_surface) {
    switch (layout_of(state)) {
        case Layout::pull:
            return sweep_in<T, model, Layout::pull>(state, p, with_force, free_surface);
        case Layout::in_place_first:
            return sweep_in<T, model, Layout::in_place_first>(state, p, with_force, free_surface);
        case Layout::in_place_second:
            break;
    }
    return sweep_in<T, model, Layout::in_place_second>(state, p, with_force, free_surface);
}

}  // namespace

template <class T>
SweepReport stream_collide(LatticeState<T>& state, const CollisionParams<T>& params,
                           CollisionModel model, const SweepStages& stages) {
    // Periodic faces: refresh the ghost copies of exactly the directions pulled across them.
    // The second in-place sweep pulls nothing from neighbours.
    const bool first_in_place = state.in_place && !state.streamed;
    // Each direction is its own block, so the copies run in parallel over the directions (one
    // thread copied them all: 8% of a plain periodic 128^3 step on 2 threads).
    if (stages.periodic_exchange && !(state.in_place && state.streamed))
        tbb::parallel_for(1, d3q19::q, [&](int i) {
            copy_periodic_ghosts(state.shape, state.periodic, state.f(state.current, i),
                                 pulled_sides(i));
        });
    const bool with_force = stages.force, free_surface = stages.free_surface;
    SweepReport report;
    switch (model) {
        case CollisionModel::bgk:
            report = sweep_with<T, CollisionModel::bgk>(state, params, with_force, free_surface);
            break;
        case CollisionModel::trt:
            report = sweep_with<T, CollisionModel::trt>(state, params, with_force, free_surface);
            break;
        case CollisionModel::smagorinsky:
            report =
                sweep_with<T, CollisionModel::smagorinsky>(state, params, with_force, free_surface);
            break;
    }
    // The first in-place sweep pushed across periodic faces into the ghost layers: hand each
    // direction's values to the interior cells they belong to. Block A_j holds f*_opp(j), which
    // moves along -e_j: into the ghost layer A_j is pulled from.
    if (first_in_place && stages.periodic_exchange)
        tbb::parallel_for(1, d3q19::q, [&](int j) {
            fold_periodic_ghosts(state.shape, state.periodic, state.f(0, j), pulled_sides(j));
        });
    return report;
}

template <class T>
void settle_in_place(LatticeState<T>& state) {
    if (!state.in_place || !state.streamed) return;
    // f*_j of x sits in A_opp(j)[x + e_j]: exchange each opposite pair's blocks with the shift.
    const GridShape& s = state.shape;
    std::vector<T> held(std::size_t(state.cells()));
    for (int j = 1; j < d3q19::q; j += 2) {
        const int o = d3q19::opposite[j];
        T* a_j = state.f(0, j);
        T* a_o = state.f(0, o);
        std::copy(a_o, a_o + state.cells(), held.begin());
        const std::int64_t off_j = state.offset(j), off_o = state.offset(o);
        const auto interior = [&](auto&& move) {
            tbb::parallel_for(0, s.nz, [&](int z) {
                for (int y = 0; y < s.ny; ++y) {
                    const std::int64_t base = s.index(0, y, z);
                    for (int x = 0; x < s.nx; ++x) move(base + x);
                }
            });
        };
        interior([&](std::int64_t cell) { a_o[cell] = a_j[cell + off_o]; });
        interior([&](std::int64_t cell) { a_j[cell] = held[std::size_t(cell + off_j)]; });
    }
    state.streamed = false;
}

template SweepReport stream_collide(LatticeState<float>&, const CollisionParams<float>&,
                                    CollisionModel, const SweepStages&);
template SweepReport stream_collide(LatticeState<double>&, const CollisionParams<double>&,
                                    CollisionModel, const SweepStages&);
template void settle_in_place(LatticeState<float>&);
template void settle_in_place(LatticeState<double>&);

}  // namespace lbmtrace::lbm
