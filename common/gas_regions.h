#pragma once
// Connected gas regions of a lattice's flags: what the rasterised initial state needs (the
// hydrostatic column passes through an enclosed bubble, an atmosphere with no gas at the top
// does not exist) and what the reference's bubble model relabels each step. The OpenCL port
// labels its regions with its own code (gpu/cl) and is checked against this.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "common/grid.h"

namespace lbmtrace::lbm {

/// Labels the connected gas cells of `flags` (storage layout of `shape`; 6-neighbourhood,
/// across periodic faces), numbering the regions in the index order of their first cell, so
/// the labels do not depend on how the work is split; returns how many there are. Non-gas
/// cells get -1; the ghost layer of periodic faces mirrors the interior.
int label_gas_regions(const GridShape& shape, const std::array<bool, 3>& periodic,
                      std::span<const std::uint8_t> flags, std::vector<std::int32_t>& labels);

/// Per region: whether it is the atmosphere, i.e. holds a cell of the interior layer next to
/// `atmosphere_face` (0..5; none is for any other value).
std::vector<bool> atmosphere_regions(const GridShape& shape, int atmosphere_face,
                                     std::span<const std::int32_t> labels, int regions);

}  // namespace lbmtrace::lbm
