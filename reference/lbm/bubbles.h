#pragma once
// Gas regions as bubbles: connected gas cells are labelled, and with the bubble pressure model
// each region is an ideal gas at constant temperature, rho_G = amount / volume (Thuerey 2007's
// bubble model in its simplest form). An enclosed bubble then keeps the pressure of the liquid
// around it instead of the surface's, so it rises rather than collapses.
#include <cstdint>
#include <vector>

#include "reference/lbm/lattice_state.h"

namespace lbmtrace::lbm {

/// Labels the connected gas regions (6-neighbourhood, across periodic faces) in index order, so
/// the labels do not depend on the thread count; returns how many there are. Non-gas cells get
/// -1. Fills the ghost layer of periodic faces.
template <class T>
int label_gas_regions(const LatticeState<T>& state, std::vector<std::int32_t>& labels);

/// Per region: whether it is the atmosphere, i.e. touches the interior layer next to
/// state.atmosphere_face (none is, without such a face).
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
