#include "common/gas_regions.h"

#include "common/cell_flags.h"
#include "common/lattice.h"
#include "common/periodic_ghosts.h"

namespace lbmtrace::lbm {

int label_gas_regions(const GridShape& s, const std::array<bool, 3>& periodic,
                      std::span<const std::uint8_t> flags, std::vector<std::int32_t>& labels) {
    labels.assign(std::size_t(s.storage_cells()), -1);
    const int size[3] = {s.nx, s.ny, s.nz};
    const auto is_gas = [&](std::int64_t cell) {
        return (flags[std::size_t(cell)] & cell_type_mask) == cell_gas;
    };
    std::vector<std::array<int, 3>> stack;
    int regions = 0;
    for (int z = 0; z < s.nz; ++z)
        for (int y = 0; y < s.ny; ++y)
            for (int x = 0; x < s.nx; ++x) {
                const std::int64_t start = s.index(x, y, z);
                if (!is_gas(start) || labels[std::size_t(start)] >= 0) continue;
                labels[std::size_t(start)] = regions;
                stack.assign(1, {x, y, z});
                while (!stack.empty()) {
                    const auto c = stack.back();
                    stack.pop_back();
                    for (int i = 1; i <= 6; ++i) {  // the axis directions
                        std::array<int, 3> n{c[0] + d3q19::e[i][0], c[1] + d3q19::e[i][1],
                                             c[2] + d3q19::e[i][2]};
                        for (int a = 0; a < 3; ++a)  // across a periodic face: the other side
                            if (periodic[a]) n[a] = (n[a] + size[a]) % size[a];
                        const std::int64_t cell = s.index(n[0], n[1], n[2]);
                        if (!is_gas(cell) || labels[std::size_t(cell)] >= 0) continue;
                        labels[std::size_t(cell)] = regions;
                        stack.push_back(n);
                    }
                }
                ++regions;
            }
    copy_periodic_ghosts(s, periodic, labels.data());
    return regions;
}

std::vector<bool> atmosphere_regions(const GridShape& s, int face,
                                     std::span<const std::int32_t> labels, int regions) {
    std::vector<bool> open(std::size_t(regions), false);
    if (face < 0 || face > 5 || regions == 0) return open;
    const int axis = face / 2;
    const int n[3] = {s.nx, s.ny, s.nz};
    const int layer = face % 2 ? n[axis] - 1 : 0;
    const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
    for (int j = 0; j < n[a2]; ++j)
        for (int i = 0; i < n[a1]; ++i) {
            int c[3];
            c[axis] = layer, c[a1] = i, c[a2] = j;
            const std::int32_t label = labels[std::size_t(s.index(c[0], c[1], c[2]))];
            if (label >= 0) open[std::size_t(label)] = true;
        }
    return open;
}

}  // namespace lbmtrace::lbm
