// The OpenCL port's gas regions (gpu/cl/cl_gas_regions.h) against the reference's bubble model
// (reference/lbm/bubbles.h) on synthetic flag fields: random gas spheres that drift, so bubbles
// split and merge between calls, with walls, periodic axes and an atmosphere face. Labels,
// volumes, amounts and densities must be equal bit for bit: the two implement one
// specification with the same order of sums, by different algorithms (union-find against a
// flood fill). No OpenCL device is needed.
#include <algorithm>
#include <array>
#include <cstdio>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "common/cell_flags.h"
#include "common/grid.h"
#include "common/periodic_ghosts.h"
#include "gpu/cl/cl_gas_regions.h"
#include "reference/lbm/bubbles.h"
#include "reference/lbm/lattice_state.h"

namespace lbmtrace {
namespace {

struct Sphere {
    double c[3], v[3], r;
};

/// A random lattice of drifting gas spheres among liquid and scattered walls.
class SyntheticField {
  public:
    SyntheticField(unsigned seed, GridShape shape, std::array<bool, 3> periodic)
        : random_(seed), shape_(shape), periodic_(periodic) {
        const int n[3] = {shape.nx, shape.ny, shape.nz};
        std::uniform_real_distribution<double> unit(0.0, 1.0);
        const int spheres = 3 + int(random_() % 5);
        for (int k = 0; k < spheres; ++k) {
            Sphere s{};
            for (int a = 0; a < 3; ++a) {
                s.c[a] = unit(random_) * n[a];
                s.v[a] = (unit(random_) - 0.5) * 1.6;
            }
            s.r = 1.2 + unit(random_) * 2.8;
            spheres_.push_back(s);
        }
        walls_.assign(std::size_t(shape.interior_cells()), false);
        for (auto&& wall : walls_) wall = unit(random_) < 0.06;
    }

    /// Flags, fill and rho of the current positions (storage layout), then one drift.
    void next(std::vector<std::uint8_t>& flags, std::vector<float>& fill, std::vector<float>& rho) {
        const GridShape& s = shape_;
        const int n[3] = {s.nx, s.ny, s.nz};
        std::uniform_real_distribution<double> unit(0.0, 1.0);
        flags.assign(std::size_t(s.storage_cells()), lbm::cell_wall);
        fill.assign(flags.size(), 0.0f);
        rho.assign(flags.size(), 1.0f);
        std::int64_t k = 0;
        for (int z = 0; z < s.nz; ++z)
            for (int y = 0; y < s.ny; ++y)
                for (int x = 0; x < s.nx; ++x, ++k) {
                    const int c[3] = {x, y, z};
                    bool gas = unit(random_) < 0.015;  // stray single cells: small, new regions
                    for (const Sphere& sphere : spheres_) {
                        double d2 = 0;
                        for (int a = 0; a < 3; ++a) {
                            double d = c[a] + 0.5 - sphere.c[a];
                            if (periodic_[std::size_t(a)]) d -= n[a] * std::round(d / n[a]);
                            d2 += d * d;
                        }
                        gas = gas || d2 < sphere.r * sphere.r;
                    }
                    const auto cell = std::size_t(s.index(x, y, z));
                    flags[cell] = walls_[std::size_t(k)] ? lbm::cell_wall
                                  : gas                  ? lbm::cell_gas
                                                         : lbm::cell_fluid;
                }
        lbm::copy_periodic_ghosts(s, periodic_, flags.data());
        // Liquid next to gas is interface, and a few cells elsewhere too (no region near them).
        std::vector<std::uint8_t> out = flags;
        for (int z = 0; z < s.nz; ++z)
            for (int y = 0; y < s.ny; ++y)
                for (int x = 0; x < s.nx; ++x) {
                    const std::int64_t cell = s.index(x, y, z);
                    if (flags[std::size_t(cell)] != lbm::cell_fluid) continue;
                    bool next_to_gas = unit(random_) < 0.03;
                    for (int i = 1; i < d3q19::q; ++i)
                        next_to_gas =
                            next_to_gas ||
                            flags[std::size_t(cell + s.offset(d3q19::e[i][0], d3q19::e[i][1],
                                                              d3q19::e[i][2]))] == lbm::cell_gas;
                    if (next_to_gas) out[std::size_t(cell)] = lbm::cell_interface;
                    if (unit(random_) < 0.2) out[std::size_t(cell)] |= lbm::near_wall;
                }
        lbm::copy_periodic_ghosts(s, periodic_, out.data());
        flags = std::move(out);
        for (std::size_t cell = 0; cell < flags.size(); ++cell) {
            const std::uint8_t type = flags[cell] & lbm::cell_type_mask;
            fill[cell] = type == lbm::cell_fluid       ? 1.0f
                         : type == lbm::cell_interface ? float(unit(random_))
                                                       : 0.0f;
            rho[cell] = float(1.0 + 0.04 * (unit(random_) - 0.5));
        }
        for (Sphere& sphere : spheres_)
            for (int a = 0; a < 3; ++a) sphere.c[a] += sphere.v[a];
    }

  private:
    std::mt19937 random_;
    GridShape shape_;
    std::array<bool, 3> periodic_;
    std::vector<Sphere> spheres_;
    std::vector<bool> walls_;
};

/// What the cases exercised, to print.
struct Coverage {
    int cases = 0, calls = 0;
    long regions = 0, atmosphere = 0, small_kept = 0, splits = 0, merges = 0, born = 0,
         vanished = 0;
};

/// Index of the first difference, or -1.
template <class T>
long first_difference(const std::vector<T>& a, const std::vector<T>& b) {
    if (a.size() != b.size()) return long(std::min(a.size(), b.size()));
    for (std::size_t i = 0; i < a.size(); ++i)
        if (!(a[i] == b[i])) return long(i);
    return -1;
}

/// Compares the port with the reference state; returns an empty string when equal.
std::string compare(const gpu::ClGasRegions& port, const lbm::LatticeState<float>& reference) {
    std::ostringstream out;
    out.precision(17);
    if (const long i = first_difference(port.label, reference.bubble); i >= 0)
        out << "label differs at storage cell " << i << " (of " << port.label.size() << "/"
            << reference.bubble.size() << "): port "
            << (std::size_t(i) < port.label.size() ? port.label[std::size_t(i)] : -2)
            << ", reference "
            << (std::size_t(i) < reference.bubble.size() ? reference.bubble[std::size_t(i)] : -2)
            << "; ";
    const auto per_region = [&](const char* what, const auto& a, const auto& b) {
        if (const long r = first_difference(a, b); r >= 0) {
            out << what << " differs at region " << r << " (of " << a.size() << "/" << b.size()
                << ")";
            if (std::size_t(r) < a.size() && std::size_t(r) < b.size())
                out << ": port " << a[std::size_t(r)] << ", reference " << b[std::size_t(r)];
            out << "; ";
        }
    };
    per_region("volume", port.volume, reference.bubble_volume);
    per_region("amount", port.amount, reference.bubble_amount);
    per_region("rho", port.rho, reference.bubble_rho);
    return out.str();
}

/// Counts splits, merges, births and losses between two labellings of the port.
void count_changes(const GridShape& s, const gpu::ClGasRegions& before,
                   const gpu::ClGasRegions& after, const std::vector<bool>& open,
                   Coverage& coverage) {
    std::map<int, std::set<int>> to, from;
    for (int z = 0; z < s.nz; ++z)
        for (int y = 0; y < s.ny; ++y)
            for (int x = 0; x < s.nx; ++x) {
                const auto cell = std::size_t(s.index(x, y, z));
                const int o = before.label[cell], n = after.label[cell];
                if (o >= 0 && n >= 0) to[o].insert(n), from[n].insert(o);
            }
    for (const auto& [o, news] : to) coverage.splits += news.size() > 1;
    for (const auto& [n, olds] : from) coverage.merges += olds.size() > 1;
    coverage.born += after.regions() - long(from.size());
    coverage.vanished += before.regions() - long(to.size());
    coverage.regions += after.regions();
    for (int r = 0; r < after.regions(); ++r) {
        coverage.atmosphere += open[std::size_t(r)];
        coverage.small_kept +=
            from.count(r) && !open[std::size_t(r)] && after.volume[std::size_t(r)] < 16.0;
    }
}

/// One case: a start and `updates` drifts, port against reference after each.
void run_case(unsigned seed, Coverage& coverage) {
    std::mt19937 pick(seed * 7919u + 13u);
    const GridShape shape{4 + int(pick() % 13), 4 + int(pick() % 13), 3 + int(pick() % 12)};
    const std::array<bool, 3> periodic = {(seed & 1) != 0, (seed & 2) != 0, (seed & 4) != 0};
    const int atmosphere_face = int(seed % 7) - 1;  // -1 (none) and every face
    SCOPED_TRACE(testing::Message() << "seed " << seed << ", " << shape.nx << "x" << shape.ny << "x"
                                    << shape.nz << ", periodic " << periodic[0] << periodic[1]
                                    << periodic[2] << ", atmosphere face " << atmosphere_face);
    SyntheticField field(seed, shape, periodic);
    lbm::LatticeState<float> reference;
    reference.shape = shape;
    reference.periodic = periodic;
    reference.atmosphere_face = atmosphere_face;
    // The reference holds the interface cells' density alone (lbm::RowValues).
    std::vector<float> rho;
    const auto next_field = [&] {
        field.next(reference.flags, reference.fill, rho);
        lbm::assign_interface_density(reference, rho);
    };
    next_field();

    lbm::label_gas_regions(reference, reference.bubble);
    lbm::initialise_bubbles(reference);
    gpu::ClGasRegions port = gpu::start_gas_regions(shape, reference.flags, reference.fill,
                                                    periodic, atmosphere_face, rho);
    ASSERT_EQ(compare(port, reference), "") << "at the start";
    ++coverage.cases;
    coverage.regions += port.regions();

    constexpr int updates = 8;
    for (int call = 1; call <= updates; ++call) {
        next_field();
        const gpu::ClGasRegions before = port;
        lbm::update_bubbles(reference);
        gpu::update_gas_regions(port, shape, reference.flags, reference.fill, periodic,
                                atmosphere_face);
        ASSERT_EQ(compare(port, reference), "") << "after update " << call;
        ++coverage.calls;
        count_changes(shape, before, port,
                      lbm::atmosphere_regions(reference, reference.bubble, port.regions()),
                      coverage);
    }
}

TEST(ClGasRegions, MatchTheReferenceOnSyntheticFields) {
    Coverage coverage;
    constexpr unsigned cases = 56;  // every periodic mask with every atmosphere face
    for (unsigned seed = 0; seed < cases; ++seed) {
        run_case(seed, coverage);
        if (HasFatalFailure()) return;
    }
    std::printf(
        "gas regions, port vs reference: %d cases, %d updates, %ld regions (%ld of the "
        "atmosphere), %ld splits, %ld merges, %ld new regions, %ld vanished, %ld small regions "
        "keeping their density: all labels, volumes, amounts and densities equal\n",
        coverage.cases, coverage.calls, coverage.regions, coverage.atmosphere, coverage.splits,
        coverage.merges, coverage.born, coverage.vanished, coverage.small_kept);
    // The cases must exercise what the hand-over distinguishes.
    EXPECT_GT(coverage.splits, 10);
    EXPECT_GT(coverage.merges, 10);
    EXPECT_GT(coverage.born, 10);
    EXPECT_GT(coverage.atmosphere, 10);
    EXPECT_GT(coverage.small_kept, 10);
}

/// The specification on its own: a bubble cut in two shares its gas by the cells each part
/// kept (so both parts have one density, the cut cells' gas pressed into them), and the parts
/// joined again add their gas.
TEST(ClGasRegions, SplitSharesGasAndMergeAddsIt) {
    const GridShape s{12, 6, 6};
    std::vector<std::uint8_t> flags(std::size_t(s.storage_cells()), lbm::cell_wall);
    std::vector<float> fill(flags.size(), 1.0f), rho(flags.size(), 1.1f);
    const auto set_box = [&](bool cut) {
        for (int z = 0; z < s.nz; ++z)
            for (int y = 0; y < s.ny; ++y)
                for (int x = 0; x < s.nx; ++x) {
                    const auto cell = std::size_t(s.index(x, y, z));
                    const bool inner = x >= 1 && x < 11 && y >= 1 && y < 5 && z >= 1 && z < 5;
                    // Liquid is full interface (no empty share): the volumes are whole cells.
                    flags[cell] = inner && !(cut && x == 6) ? lbm::cell_gas : lbm::cell_interface;
                    fill[cell] = flags[cell] == lbm::cell_gas ? 0.0f : 1.0f;
                }
    };
    set_box(false);
    gpu::ClGasRegions gas = gpu::start_gas_regions(s, flags, fill, {}, -1, rho);
    ASSERT_EQ(gas.regions(), 1);
    EXPECT_EQ(gas.volume[0], 160.0);
    EXPECT_EQ(gas.rho[0], 1.1f);  // the mean of the liquid around it
    const double start = gas.amount[0];
    set_box(true);
    gpu::update_gas_regions(gas, s, flags, fill, {}, -1);
    ASSERT_EQ(gas.regions(), 2);
    EXPECT_EQ(gas.volume[0], 80.0);
    EXPECT_EQ(gas.volume[1], 64.0);
    EXPECT_DOUBLE_EQ(gas.amount[0] + gas.amount[1], start);
    EXPECT_FLOAT_EQ(gas.rho[0], float(start / 144.0));
    EXPECT_FLOAT_EQ(gas.rho[1], float(start / 144.0));
    const double total = gas.amount[0] + gas.amount[1];
    std::printf("split: %.6f gas in 160 cells -> 80 + 64 cells at rho %.6f and %.6f\n", start,
                double(gas.rho[0]), double(gas.rho[1]));
    set_box(false);
    gpu::update_gas_regions(gas, s, flags, fill, {}, -1);
    ASSERT_EQ(gas.regions(), 1);
    EXPECT_DOUBLE_EQ(gas.amount[0], total);
    EXPECT_FLOAT_EQ(gas.rho[0], float(total / 160.0));
    std::printf("merged again: amount %.6f (the parts' sum %.6f) in 160 cells, rho %.6f\n",
                gas.amount[0], total, double(gas.rho[0]));
}

}  // namespace
}  // namespace lbmtrace
