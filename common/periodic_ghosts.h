#pragma once
// Domain faces: ghost cells of periodic axes mirror the opposite interior layer; ghost cells of
// wall faces are wall cells (halfway bounce-back), moving walls carry their face's velocity.
#include <array>
#include <cstdint>

#include "common/grid.h"
#include "common/lattice.h"

namespace lbmtrace::lbm {

/// Copies the interior layers of every periodic axis into the opposite ghost layers of one
/// array; edges and corners come out right because the axes are done in order x, y, z.
/// `sides` says per axis which ghost layers to fill (bit 1: low, bit 2: high); a distribution
/// that moves up an axis is only ever pulled from the low ghost layer.
/// With `fold`, the other way: the ghost layers' values go to the opposite interior layers,
/// axes in the order z, y, x (a value pushed into an edge ghost reaches its interior cell).
template <class V>
void copy_periodic_ghosts(const GridShape& s, const std::array<bool, 3>& periodic, V* data,
                          const std::array<int, 3>& sides = {3, 3, 3}, bool fold = false) {
    const auto copy = [&](int axis, int lo_ghost, int hi_ghost, auto index) {
        // index(layer, a, b) walks the face's cells; layer is the coordinate along `axis`.
        const int n = axis == 0 ? s.nx : axis == 1 ? s.ny : s.nz;
        const int na = axis == 0 ? s.ny : s.nx + 2;
        const int nb = axis == 2 ? s.ny + 2 : s.nz;
        for (int b = 0; b < nb; ++b)
            for (int a = 0; a < na; ++a) {
                if (fold) {
                    if (lo_ghost) data[index(n - 1, a, b)] = data[index(-1, a, b)];
                    if (hi_ghost) data[index(0, a, b)] = data[index(n, a, b)];
                } else {
                    if (lo_ghost) data[index(-1, a, b)] = data[index(n - 1, a, b)];
                    if (hi_ghost) data[index(n, a, b)] = data[index(0, a, b)];
                }
            }
    };
    for (int k = 0; k < 3; ++k) {
        const int axis = fold ? 2 - k : k;
        if (!periodic[axis] || sides[axis] == 0) continue;
        const int lo = sides[axis] & 1, hi = sides[axis] & 2;
        if (axis == 0)
            copy(0, lo, hi, [&](int l, int a, int b) { return s.index(l, a, b); });
        else if (axis == 1)
            copy(1, lo, hi, [&](int l, int a, int b) { return s.index(a - 1, l, b); });
        else
            copy(2, lo, hi, [&](int l, int a, int b) { return s.index(a - 1, b - 1, l); });
    }
}

/// After in-place streaming pushed values across periodic faces into the ghost layers `sides`:
/// moves them to the interior cells they belong to.
template <class V>
void fold_periodic_ghosts(const GridShape& s, const std::array<bool, 3>& periodic, V* data,
                          const std::array<int, 3>& sides) {
    copy_periodic_ghosts(s, periodic, data, sides, true);
}

/// Ghost sides that direction i pulls from, for copy_periodic_ghosts.
inline std::array<int, 3> pulled_sides(int i) {
    std::array<int, 3> sides{};
    for (int a = 0; a < 3; ++a) {
        const int e = d3q19::e[i][a];
        sides[a] = e > 0 ? 1 : e < 0 ? 2 : 0;
    }
    return sides;
}

}  // namespace lbmtrace::lbm
