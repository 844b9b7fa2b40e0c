#pragma once
// `render --grid NAME --iso V`: any scalar OpenVDB grid a user brings (a density or a level set
// exported from another simulator) as the liquid, its V level as the surface.
//
// Voxel (i, j, k) of the grid is cell (i, j, k) of the scene's domain (the index space of
// lbmtrace's own snapshots), so the scene's domain.cells and render.volume place it; voxels
// outside the domain are left out (and counted), cells the grid does not cover take its
// background value. The values become the tracer's fill-like field by an exact affine map,
//   fog volume or unknown class (inside where value >= V):  f = 0.5 + (value - V)
//   level set (inside where value <= V, negative inside):   f = 0.5 + (V - value)
// whose 0.5 level is the grid's V level exactly (the trilinear interpolant commutes with it),
// while samples outside the domain (0) stay outside.
#include <cstdint>
#include <string>
#include <vector>

#include "common/scene.h"

namespace lbmtrace::cli {

struct UserGridField {
    std::vector<float> values;  ///< the fill-like field over the scene's cells, Snapshot order
    std::string grid_class;     ///< as read ("fog volume", "level set", ...)
    bool inside_below = false;  ///< level set: inside where value <= V
    std::int64_t voxels_outside = 0;  ///< the grid's active voxels outside the domain
};

/// InputError (exit 2) naming the file and grid for an unreadable file, a missing or
/// non-scalar grid, a NaN, a non-linear transform, an iso value that is not finite, or a grid
/// with no active voxel inside the scene's domain.
UserGridField read_user_grid(const Scene& scene, const std::string& file, const std::string& grid,
                             double iso);

}  // namespace lbmtrace::cli
