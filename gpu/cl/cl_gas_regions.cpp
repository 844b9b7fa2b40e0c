#include "gpu/cl/cl_gas_regions.h"

#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include "common/cell_flags.h"
#include "common/lattice.h"

namespace lbmtrace::gpu {

namespace {

/// Gas regions below this volume (cells) keep their density instead of following their volume:
/// one interface cell's fill moves a small region's volume by several percent a step.
constexpr double small_region_volume = 16.0;

bool is_gas(std::uint8_t flags) {
    return (flags & lbm::cell_type_mask) == lbm::cell_gas;
}
bool is_interface(std::uint8_t flags) {
    return (flags & lbm::cell_type_mask) == lbm::cell_interface;
}

void check_sizes(const GridShape& shape, std::size_t flags, std::size_t field, const char* what) {
    const auto cells = std::size_t(shape.storage_cells());
    if (flags != cells || field != cells)
        throw std::invalid_argument(std::string("gas regions: flags and ") + what +
                                    " must hold the grid's storage cells");
}

/// Disjoint sets over the interior cells (x fastest); a set's root is its lowest cell, so the
/// roots come in index order. 32-bit: the port's grids have fewer than 2^31 cells.
class CellSets {
  public:
    explicit CellSets(std::size_t cells) : parent_(cells) {
        std::iota(parent_.begin(), parent_.end(), std::int32_t(0));
    }
    std::int32_t root(std::int32_t cell) {
        while (parent_[std::size_t(cell)] != cell) {
            // Path halving: every other cell on the way points to its grandparent.
            parent_[std::size_t(cell)] = parent_[std::size_t(parent_[std::size_t(cell)])];
            cell = parent_[std::size_t(cell)];
        }
        return cell;
    }
    void join(std::int32_t a, std::int32_t b) {
        a = root(a), b = root(b);
        if (a == b) return;
        if (a < b)
            parent_[std::size_t(b)] = a;
        else
            parent_[std::size_t(a)] = b;
    }

  private:
    std::vector<std::int32_t> parent_;
};

/// Storage offsets of the 18 neighbours; the labels' ghost layer holds the wrapped labels, so
/// an offset reaches the neighbour across a periodic face too.
std::array<std::int64_t, d3q19::q> neighbour_offsets(const GridShape& s) {
    std::array<std::int64_t, d3q19::q> offsets{};
    for (int i = 0; i < d3q19::q; ++i)
        offsets[std::size_t(i)] = s.offset(d3q19::e[i][0], d3q19::e[i][1], d3q19::e[i][2]);
    return offsets;
}

/// Labels of the ghost layer: a ghost beyond periodic faces only takes the label of the
/// interior cell it wraps to; one beyond any other face is not gas.
void label_ghosts(const GridShape& s, const std::array<bool, 3>& periodic,
                  std::vector<std::int32_t>& label) {
    const int n[3] = {s.nx, s.ny, s.nz};
    for (int z = -1; z <= s.nz; ++z)
        for (int y = -1; y <= s.ny; ++y)
            for (int x = -1; x <= s.nx; ++x) {
                if (s.inside(x, y, z)) continue;
                int c[3] = {x, y, z};
                bool wraps = true;
                for (int a = 0; a < 3 && wraps; ++a) {
                    if (c[a] >= 0 && c[a] < n[a]) continue;
                    wraps = periodic[std::size_t(a)];
                    c[a] = (c[a] + n[a]) % n[a];
                }
                label[std::size_t(s.index(x, y, z))] =
                    wraps ? label[std::size_t(s.index(c[0], c[1], c[2]))] : -1;
            }
}

/// Per region: whether a cell of it lies in the interior layer next to the atmosphere face.
std::vector<bool> open_to_atmosphere(const GridShape& s, const std::vector<std::int32_t>& label,
                                     int regions, int atmosphere_face) {
    std::vector<bool> open(std::size_t(regions), false);
    if (atmosphere_face < 0) return open;
    const int axis = atmosphere_face / 2;
    const int n[3] = {s.nx, s.ny, s.nz};
    const int layer = atmosphere_face % 2 == 1 ? n[axis] - 1 : 0;
    for (int z = 0; z < s.nz; ++z)
        for (int y = 0; y < s.ny; ++y)
            for (int x = 0; x < s.nx; ++x) {
                const int c[3] = {x, y, z};
                if (c[axis] != layer) continue;
                const std::int32_t r = label[std::size_t(s.index(x, y, z))];
                if (r >= 0) open[std::size_t(r)] = true;
            }
    return open;
}

/// Gas volume per region: a gas cell counts whole; an interface cell adds its empty share
/// (1 - fill) to the lowest-numbered region among its 18 neighbours, so the volume moves
/// smoothly as the surface does instead of by whole cells at each conversion. Summed in index
/// order (the order fixes the rounding).
std::vector<double> gas_volumes(const GridShape& s, std::span<const std::uint8_t> flags,
                                std::span<const float> fill, const std::vector<std::int32_t>& label,
                                int regions) {
    std::vector<double> volume(std::size_t(regions), 0.0);
    const auto offsets = neighbour_offsets(s);
    for (int z = 0; z < s.nz; ++z)
        for (int y = 0; y < s.ny; ++y)
            for (int x = 0; x < s.nx; ++x) {
                const std::int64_t cell = s.index(x, y, z);
                const std::int32_t own = label[std::size_t(cell)];
                if (own >= 0) {
                    volume[std::size_t(own)] += 1.0;
                } else if (is_interface(flags[std::size_t(cell)])) {
                    std::int32_t lowest = regions;
                    for (int i = 1; i < d3q19::q; ++i) {
                        const std::int32_t r = label[std::size_t(cell + offsets[std::size_t(i)])];
                        if (r >= 0) lowest = std::min(lowest, r);
                    }
                    if (lowest < regions)
                        volume[std::size_t(lowest)] += 1.0 - double(fill[std::size_t(cell)]);
                }
            }
    return volume;
}

void set_rho(ClGasRegions& gas) {
    gas.rho.resize(gas.amount.size());
    for (std::size_t r = 0; r < gas.amount.size(); ++r)
        gas.rho[r] = float(gas.amount[r] / gas.volume[r]);
}

}  // namespace

int label_gas_cells(const GridShape& s, std::span<const std::uint8_t> flags,
                    std::array<bool, 3> periodic, std::vector<std::int32_t>& label) {
    if (flags.size() != std::size_t(s.storage_cells()))
        throw std::invalid_argument("gas regions: flags must hold the grid's storage cells");
    if (s.interior_cells() >= std::int64_t(1) << 31)
        throw std::invalid_argument("gas regions: more than 2^31 cells");
    // Scanline union-find: each gas cell joins its gas neighbours at -x, -y and -z (wrapping on
    // periodic axes), which covers every face between two cells once.
    const std::int32_t nx = s.nx, nxy = s.nx * s.ny;
    CellSets sets(std::size_t(s.interior_cells()));
    const auto gas_at = [&](int x, int y, int z) {
        return is_gas(flags[std::size_t(s.index(x, y, z))]);
    };
    for (int z = 0; z < s.nz; ++z)
        for (int y = 0; y < s.ny; ++y)
            for (int x = 0; x < s.nx; ++x) {
                if (!gas_at(x, y, z)) continue;
                const std::int32_t k = x + nx * y + nxy * z;
                if (x > 0 ? gas_at(x - 1, y, z) : periodic[0] && gas_at(s.nx - 1, y, z))
                    sets.join(k, x > 0 ? k - 1 : k + nx - 1);
                if (y > 0 ? gas_at(x, y - 1, z) : periodic[1] && gas_at(x, s.ny - 1, z))
                    sets.join(k, y > 0 ? k - nx : k + nxy - nx);
                if (z > 0 ? gas_at(x, y, z - 1) : periodic[2] && gas_at(x, y, s.nz - 1))
                    sets.join(k, z > 0 ? k - nxy : k + nxy * (s.nz - 1));
            }
    // Numbering: a root is its set's lowest cell, met (and numbered) before the rest of its set.
    label.assign(std::size_t(s.storage_cells()), -1);
    int regions = 0;
    for (int z = 0; z < s.nz; ++z)
        for (int y = 0; y < s.ny; ++y)
            for (int x = 0; x < s.nx; ++x) {
                if (!gas_at(x, y, z)) continue;
                const std::int32_t k = x + nx * y + nxy * z;
                const std::int32_t root = sets.root(k);
                label[std::size_t(s.index(x, y, z))] =
                    root == k
                        ? regions++
                        : label[std::size_t(s.index(root % nx, root / nx % s.ny, root / nxy))];
            }
    label_ghosts(s, periodic, label);
    return regions;
}

ClGasRegions start_gas_regions(const GridShape& s, std::span<const std::uint8_t> flags,
                               std::span<const float> fill, std::array<bool, 3> periodic,
                               int atmosphere_face, std::span<const float> rho) {
    check_sizes(s, flags.size(), fill.size(), "fill levels");
    check_sizes(s, flags.size(), rho.size(), "densities");
    ClGasRegions gas;
    const int regions = label_gas_cells(s, flags, periodic, gas.label);
    const std::vector<bool> atmosphere = open_to_atmosphere(s, gas.label, regions, atmosphere_face);
    // Liquid density around each region, one term per link from an interface cell to it.
    std::vector<double> rho_sum(std::size_t(regions), 0.0);
    std::vector<std::int64_t> links(std::size_t(regions), 0);
    const auto offsets = neighbour_offsets(s);
    for (int z = 0; z < s.nz; ++z)
        for (int y = 0; y < s.ny; ++y)
            for (int x = 0; x < s.nx; ++x) {
                const std::int64_t cell = s.index(x, y, z);
                if (!is_interface(flags[std::size_t(cell)])) continue;
                const double cell_rho = double(rho[std::size_t(cell)]);
                for (int i = 1; i < d3q19::q; ++i) {
                    const std::int32_t r = gas.label[std::size_t(cell + offsets[std::size_t(i)])];
                    if (r < 0) continue;
                    rho_sum[std::size_t(r)] += cell_rho;
                    ++links[std::size_t(r)];
                }
            }
    gas.volume = gas_volumes(s, flags, fill, gas.label, regions);
    gas.amount.resize(std::size_t(regions));
    for (std::size_t r = 0; r < std::size_t(regions); ++r) {
        const bool enclosed = !atmosphere[r] && links[r] > 0;
        const double start_rho = enclosed ? rho_sum[r] / double(links[r]) : 1.0;
        gas.amount[r] = start_rho * gas.volume[r];
    }
    set_rho(gas);
    return gas;
}

void update_gas_regions(ClGasRegions& gas, const GridShape& s, std::span<const std::uint8_t> flags,
                        std::span<const float> fill, std::array<bool, 3> periodic,
                        int atmosphere_face) {
    check_sizes(s, flags.size(), fill.size(), "fill levels");
    if (gas.label.size() != std::size_t(s.storage_cells()) || gas.rho.size() != gas.amount.size())
        throw std::invalid_argument("gas regions: the previous labels do not fit the grid");
    std::vector<std::int32_t> label;
    const int regions = label_gas_cells(s, flags, periodic, label);
    const int old_regions = gas.regions();

    // Cells that stayed gas, per (old region, new region): the overlap of the two labellings.
    // Neighbouring cells mostly share their pair, so the last pair's count is kept at hand.
    std::unordered_map<std::int64_t, std::int64_t> overlap;
    std::int64_t last_key = -1, *last_count = nullptr;
    for (int z = 0; z < s.nz; ++z)
        for (int y = 0; y < s.ny; ++y)
            for (int x = 0; x < s.nx; ++x) {
                const auto cell = std::size_t(s.index(x, y, z));
                const std::int32_t before = gas.label[cell], after = label[cell];
                if (before < 0 || after < 0) continue;
                const std::int64_t key = std::int64_t(before) * regions + after;
                if (key != last_key) last_key = key, last_count = &overlap[key];
                ++*last_count;
            }
    struct Share {
        std::int32_t before, after;
        double cells;
        double weight = 0;  ///< the new region's volume times the part of its kept cells
    };
    std::vector<Share> shares;
    shares.reserve(overlap.size());
    for (const auto& [key, cells] : overlap)
        shares.push_back({std::int32_t(key / regions), std::int32_t(key % regions), double(cells)});
    // By old region, then new: the order of the sums below (it fixes their rounding).
    std::sort(shares.begin(), shares.end(), [](const Share& a, const Share& b) {
        return a.before != b.before ? a.before < b.before : a.after < b.after;
    });

    std::vector<double> volume = gas_volumes(s, flags, fill, label, regions);
    std::vector<double> kept(std::size_t(regions), 0.0);
    for (const Share& share : shares) kept[std::size_t(share.after)] += share.cells;
    // Weights: a new region takes gas from each old one in proportion to the part of its volume
    // made of that old region's cells, so a bubble that splits keeps its density in every part.
    std::vector<double> weight_out(std::size_t(old_regions), 0.0);
    for (Share& share : shares) {
        share.weight =
            volume[std::size_t(share.after)] * share.cells / kept[std::size_t(share.after)];
        weight_out[std::size_t(share.before)] += share.weight;
    }
    std::vector<double> amount(std::size_t(regions), 0.0), rho_in(std::size_t(regions), 0.0),
        weight_in(std::size_t(regions), 0.0);
    for (const Share& share : shares) {
        const auto from = std::size_t(share.before), to = std::size_t(share.after);
        amount[to] += gas.amount[from] * share.weight / weight_out[from];
        rho_in[to] += double(gas.rho[from]) * share.weight;
        weight_in[to] += share.weight;
    }

    const std::vector<bool> atmosphere = open_to_atmosphere(s, label, regions, atmosphere_face);
    for (std::size_t r = 0; r < std::size_t(regions); ++r) {
        const bool inherits = weight_in[r] > 0;
        if (!inherits || atmosphere[r])
            amount[r] = volume[r];  // new gas, or the open air: rho_G = 1
        else if (volume[r] < small_region_volume)
            amount[r] = rho_in[r] / weight_in[r] * volume[r];  // too small for an ideal gas
    }
    gas.label = std::move(label);
    gas.volume = std::move(volume);
    gas.amount = std::move(amount);
    set_rho(gas);
}

}  // namespace lbmtrace::gpu
