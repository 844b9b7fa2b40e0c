#pragma once
// Gas regions as bubbles: connected gas cells are labelled, and with the bubble pressure model
// each region is an ideal gas at constant temperature, rho_G = amount / volume (Thuerey 2007's
// bubble model in its simplest form). An enclosed bubble then keeps the pressure of the liquid
// around it instead of the surface's, so it rises rather than collapses.
#include <cstdint>
#include <vector>

#include "common/gas_regions.h"
#include "reference/lbm/lattice_state.h"

namespace lbmtrace::lbm {

/// The state's gas regions (common/gas_regions.h, on its flags and periodic axes).
template <class T>
int label_gas_regions(const LatticeState<T>& state, std::vector<std::int32_t>& labels);

/// Per region: whether it is the atmosphere (common/gas_regions.h, state.atmosphere_face).
template <class T>
std::vector<bool> atmosphere_regions(const LatticeState<T>& state,
                                     const std::vector<std::int32_t>& labels, int regions);

/// Starting pressures: regions of the atmosphere at rho_G = 1, every enclosed region at the
/// mean density of the liquid cells that touch it. Needs state.bubble labelled.
template <class T>
void initialise_bubbles(LatticeState<T>& state);

/// After the conversion sweeps: labels the regions again and hands each old region's amount of
/// gas to the new regions in proportion to the old cells each kept (a bubble that splits shares
/// its gas, two that merge add theirs); a region with no old cells starts at rho_G = 1, and a
/// region of the atmosphere stays at rho_G = 1.
template <class T>
void update_bubbles(LatticeState<T>& state);

}  // namespace lbmtrace::lbm
