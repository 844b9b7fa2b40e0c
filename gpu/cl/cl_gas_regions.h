#pragma once
// The OpenCL port's gas regions for the bubble pressure model (Thuerey 2007's bubble model in
// its simplest form): connected gas cells form a region, each an ideal gas at constant
// temperature, rho_G = amount / volume. Labelled on the host from the device's flags after
// each step. Written from the model's specification (the contract in reference/lbm/bubbles.h's
// comments), not from the reference's code, so the tests compare two implementations.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "common/grid.h"

namespace lbmtrace::gpu {

/// Gas regions of one lattice: per-cell labels and per-region gas.
struct ClGasRegions {
    std::vector<std::int32_t> label;  ///< storage layout with ghosts; -1 where not gas
    std::vector<double> amount;       ///< gas per region (density times volume)
    std::vector<double> volume;       ///< gas cells plus the empty share of interface cells
    std::vector<float> rho;           ///< amount / volume, as the kernels read it

    int regions() const { return int(amount.size()); }
};

/// Labels the connected gas regions (6-neighbourhood, across the periodic faces) of `flags`
/// (storage layout). Regions are numbered in the order of their first cell in index order
/// (x fastest), so labels do not depend on how they were found; the ghost layer of periodic
/// faces repeats the opposite interior layer, every other cell outside gas is -1. Returns the
/// number of regions.
int label_gas_cells(const GridShape& shape, std::span<const std::uint8_t> flags,
                    std::array<bool, 3> periodic, std::vector<std::int32_t>& label);

/// Start of a run: labels, then the starting densities: regions touching the interior layer
/// next to `atmosphere_face` (0..5; -1 for none) at rho_G = 1, every enclosed region at the
/// mean density `rho` of the interface cells around it (per link between them).
ClGasRegions start_gas_regions(const GridShape& shape, std::span<const std::uint8_t> flags,
                               std::span<const float> fill, std::array<bool, 3> periodic,
                               int atmosphere_face, std::span<const float> rho);

/// After a step's conversions: labels the new flags and hands each old region's gas to the new
/// regions in proportion to the old cells each kept (a bubble that splits shares its gas, two
/// that merge add theirs). A region without old cells, and the atmosphere, is at rho_G = 1; a
/// region smaller than 16 cells keeps the density it had.
void update_gas_regions(ClGasRegions& gas, const GridShape& shape,
                        std::span<const std::uint8_t> flags, std::span<const float> fill,
                        std::array<bool, 3> periodic, int atmosphere_face);

}  // namespace lbmtrace::gpu
