#pragma once
// Cell types and per-cell flag bits of the free-surface lattice: a contract of both backends
// (the snapshots' flags grid, the OpenCL kernels' CELL_* defines).
#include <cstdint>

namespace lbmtrace::lbm {

/// Cell type codes; also the codes written into the snapshots' `flags` grid.
enum CellType : std::uint8_t {
    cell_fluid = 1,
    cell_interface = 2,
    cell_gas = 4,
    cell_wall = 8,
};
inline constexpr std::uint8_t cell_type_mask = 0x0f;
/// A liquid cell with at least one wall among its 18 neighbours (takes the general stream path).
inline constexpr std::uint8_t near_wall = 0x10;

/// Fluid or interface: a cell that streams, collides and holds liquid.
inline bool is_liquid(std::uint8_t flags) {
    const std::uint8_t type = flags & cell_type_mask;
    return type == cell_fluid || type == cell_interface;
}

inline const char* cell_type_name(std::uint8_t flags) {
    switch (flags & cell_type_mask) {
        case cell_fluid:
            return "fluid";
        case cell_interface:
            return "interface";
        case cell_gas:
            return "gas";
        case cell_wall:
            return "wall";
        default:
            return "unknown";
    }
}

}  // namespace lbmtrace::lbm
