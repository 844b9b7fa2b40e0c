#include "reference/lbm/bubbles.h"

#include <algorithm>
#include <map>
#include <utility>

#include "common/cell_flags.h"
#include "reference/lbm/free_surface.h"

namespace lbmtrace::lbm {

namespace {

/// Gas regions below this volume (cells) keep their density instead of following their volume.
constexpr double small_bubble_volume = 16.0;

}  // namespace

template <class T>
int label_gas_regions(const LatticeState<T>& state, std::vector<std::int32_t>& labels) {
    return label_gas_regions(state.shape, state.periodic, state.flags, labels);
}

template <class T>
std::vector<bool> atmosphere_regions(const LatticeState<T>& state,
                                     const std::vector<std::int32_t>& labels, int regions) {
    return atmosphere_regions(state.shape, state.atmosphere_face, labels, regions);
}

namespace {

/// Gas volume of each region: its gas cells, plus the empty share (1 - fill) of the interface
/// cells around it (each to the lowest-numbered region it touches). Counting gas cells alone,
/// the volume jumps by whole cells whenever a surface cell converts, and the bubble's pressure
/// with it, enough to make a small bubble unstable.
template <class T>
std::vector<double> region_volumes(const LatticeState<T>& state, int regions) {
    std::vector<double> volume(regions, 0.0);
    const GridShape& s = state.shape;
    for (int z = 0; z < s.nz; ++z)
        for (int y = 0; y < s.ny; ++y)
            for (int x = 0; x < s.nx; ++x) {
                const std::int64_t cell = s.index(x, y, z);
                const std::int32_t label = state.bubble[cell];
                if (label >= 0) {
                    volume[label] += 1.0;
                    continue;
                }
                if ((state.flags[cell] & cell_type_mask) != cell_interface) continue;
                std::int32_t touched = -1;
                for (int i = 1; i < d3q19::q; ++i) {
                    const std::int32_t n = state.bubble[wrapped_neighbour(state, x, y, z, i)];
                    if (n >= 0 && (touched < 0 || n < touched)) touched = n;
                }
                if (touched >= 0) volume[touched] += 1.0 - double(state.fill[cell]);
            }
    return volume;
}

template <class T>
void set_densities(LatticeState<T>& state) {
    state.bubble_rho.resize(state.bubble_amount.size());
    for (std::size_t r = 0; r < state.bubble_amount.size(); ++r)
        state.bubble_rho[r] = T(state.bubble_amount[r] / state.bubble_volume[r]);
}

}  // namespace

template <class T>
void initialise_bubbles(LatticeState<T>& state) {
    const GridShape& s = state.shape;
    int regions = 0;
    for (const std::int32_t label : state.bubble) regions = std::max(regions, label + 1);
    const std::vector<bool> atmosphere = atmosphere_regions(state, state.bubble, regions);
    // Mean density of the liquid (interface) cells touching each region.
    std::vector<double> rho_sum(regions, 0.0), touching(regions, 0.0);
    for (int z = 0; z < s.nz; ++z)
        for (int y = 0; y < s.ny; ++y)
            for (int x = 0; x < s.nx; ++x) {
                const std::int64_t cell = s.index(x, y, z);
                if ((state.flags[cell] & cell_type_mask) != cell_interface) continue;
                for (int i = 1; i < d3q19::q; ++i) {
                    const std::int32_t label = state.bubble[wrapped_neighbour(state, x, y, z, i)];
                    if (label < 0) continue;
                    rho_sum[label] += double(state.rho.at(x, y, z));
                    touching[label] += 1.0;
                }
            }
    state.bubble_volume = region_volumes(state, regions);
    state.bubble_amount.assign(regions, 0.0);
    for (int r = 0; r < regions; ++r) {
        const double rho = (atmosphere[r] || touching[r] == 0) ? 1.0 : rho_sum[r] / touching[r];
        state.bubble_amount[r] = rho * state.bubble_volume[r];
    }
    set_densities(state);
    state.bubble_pressure = true;
}

template <class T>
void update_bubbles(LatticeState<T>& state) {
    std::vector<std::int32_t> labels;
    const int regions = label_gas_regions(state, labels);
    // Old cells each new region kept, per (old region, new region) pair.
    std::map<std::pair<int, int>, double> kept;
    const GridShape& s = state.shape;
    for (int z = 0; z < s.nz; ++z)
        for (int y = 0; y < s.ny; ++y) {
            const std::int64_t base = s.index(0, y, z);
            int last_old = -1, last_new = -1;
            double run = 0;  // cells of the current (old, new) pair along the row
            const auto flush = [&] {
                if (run > 0) kept[{last_old, last_new}] += run;
                run = 0;
            };
            for (int x = 0; x < s.nx; ++x) {
                const std::int32_t before = state.bubble[base + x], after = labels[base + x];
                if (before < 0 || after < 0) continue;
                if (before != last_old || after != last_new) {
                    flush();
                    last_old = before, last_new = after;
                }
                run += 1.0;
            }
            flush();
        }
    state.bubble = std::move(labels);
    state.bubble_volume = region_volumes(state, regions);
    // Each old region's gas goes to the new regions that kept its cells, in proportion to the
    // part of their volume it makes up: a bubble that splits keeps its density in every part,
    // two that merge add their gas.
    std::vector<double> kept_of_new(regions, 0.0);
    for (const auto& [pair, cells] : kept) kept_of_new[pair.second] += cells;
    std::vector<double> weight_of_old(state.bubble_amount.size(), 0.0);
    const auto weight = [&](const std::pair<int, int>& pair, double cells) {
        return state.bubble_volume[pair.second] * cells / kept_of_new[pair.second];
    };
    for (const auto& [pair, cells] : kept) weight_of_old[pair.first] += weight(pair, cells);
    std::vector<double> amount(regions, 0.0);
    std::vector<bool> inherited(regions, false);
    // The density each new region had in its old regions, weighted by what it took from them.
    std::vector<double> rho_taken(regions, 0.0), weight_taken(regions, 0.0);
    for (const auto& [pair, cells] : kept) {
        const double w = weight(pair, cells);
        amount[pair.second] += state.bubble_amount[pair.first] * w / weight_of_old[pair.first];
        rho_taken[pair.second] += double(state.bubble_rho[pair.first]) * w;
        weight_taken[pair.second] += w;
        inherited[pair.second] = true;
    }
    const std::vector<bool> atmosphere = atmosphere_regions(state, state.bubble, regions);
    for (int r = 0; r < regions; ++r) {
        if (!inherited[r] || atmosphere[r]) {
            amount[r] = state.bubble_volume[r];  // a new region, or the atmosphere: rho_G = 1
        } else if (state.bubble_volume[r] < small_bubble_volume && weight_taken[r] > 0) {
            // Too small to be an ideal gas on the lattice: one interface cell's fill moves its
            // volume by several percent a step, and its pressure with it. It keeps its density.
            amount[r] = rho_taken[r] / weight_taken[r] * state.bubble_volume[r];
        }
    }
    state.bubble_amount = std::move(amount);
    set_densities(state);
}

template int label_gas_regions(const LatticeState<float>&, std::vector<std::int32_t>&);
template int label_gas_regions(const LatticeState<double>&, std::vector<std::int32_t>&);
template std::vector<bool> atmosphere_regions(const LatticeState<float>&,
                                              const std::vector<std::int32_t>&, int);
template std::vector<bool> atmosphere_regions(const LatticeState<double>&,
                                              const std::vector<std::int32_t>&, int);
template void initialise_bubbles(LatticeState<float>&);
template void initialise_bubbles(LatticeState<double>&);
template void update_bubbles(LatticeState<float>&);
template void update_bubbles(LatticeState<double>&);

}  // namespace lbmtrace::lbm
