#include "tools/lbmtrace/user_grid.h"

#include <cmath>

#include <fmt/format.h>

#include "common/errors.h"
#include "common/vdb_io.h"

namespace lbmtrace::cli {

UserGridField read_user_grid(const Scene& scene, const std::string& file, const std::string& grid,
                             double iso) {
    if (!std::isfinite(iso)) throw InputError(fmt::format("--iso {}: must be finite", iso));
    const DenseFloatGrid dense = read_float_grid(file, grid);
    if (!dense.linear_transform) {
        throw InputError(
            fmt::format("{}: grid '{}' has a non-linear (frustum) transform; only "
                        "index-aligned grids can be placed on the scene's cells",
                        file, grid));
    }
    UserGridField out;
    out.grid_class = dense.grid_class;
    out.inside_below = dense.grid_class == "level set";
    const double sign = out.inside_below ? -1.0 : 1.0;
    const auto field = [&](double value) { return float(0.5 + sign * (value - iso)); };

    const int nx = scene.cells.x, ny = scene.cells.y, nz = scene.cells.z;
    out.values.assign(std::size_t(nx) * ny * nz, field(dense.background));
    std::int64_t inside_domain = 0;
    for (int z = 0; z < dense.nz; ++z) {
        for (int y = 0; y < dense.ny; ++y) {
            for (int x = 0; x < dense.nx; ++x) {
                const int i = dense.index_min[0] + x, j = dense.index_min[1] + y,
                          k = dense.index_min[2] + z;
                const float value = dense.values[std::size_t(dense.index(x, y, z))];
                const bool in_domain = i >= 0 && i < nx && j >= 0 && j < ny && k >= 0 && k < nz;
                if (!in_domain) {
                    if (value != dense.background) ++out.voxels_outside;
                    continue;
                }
                ++inside_domain;
                out.values[std::size_t(i + std::int64_t(nx) * (j + std::int64_t(ny) * k))] =
                    field(value);
            }
        }
    }
    if (inside_domain == 0) {
        throw InputError(fmt::format(
            "{}: grid '{}' covers index box [{}, {}, {}] .. [{}, {}, {}], which does not meet the "
            "scene's domain [0, 0, 0] .. [{}, {}, {}] (voxel (i, j, k) is cell (i, j, k); set "
            "domain.cells to cover the grid)",
            file, grid, dense.index_min[0], dense.index_min[1], dense.index_min[2],
            dense.index_min[0] + dense.nx - 1, dense.index_min[1] + dense.ny - 1,
            dense.index_min[2] + dense.nz - 1, nx - 1, ny - 1, nz - 1));
    }
    return out;
}

}  // namespace lbmtrace::cli
