#pragma once
// Snapshots for the tests of what lbmtrace refuses to read: a small valid one, and one voxel of
// a VDB file altered as another tool would alter it (write_snapshot never writes NaN, infinity
// or fill outside [0, 1] itself).
#include <cstddef>
#include <filesystem>
#include <string>

#include <openvdb/openvdb.h>

#include "common/vdb_io.h"

namespace lbmtrace::test {

/// A snapshot of `cells`^3 cells: gas, but for a liquid cube in the middle with a half-full
/// interface layer, and a little motion.
inline Snapshot cube_snapshot(int cells) {
    Snapshot s;
    s.nx = s.ny = s.nz = cells;
    const auto count = std::size_t(s.cells());
    s.fill.assign(count, 0.0f);
    s.density.assign(count, 0.0f);
    s.velocity.assign(count, {0.0f, 0.0f, 0.0f});
    s.flags.assign(count, 2);
    s.flags_background = 2;
    for (int z = cells / 4; z < 3 * cells / 4; ++z) {
        for (int y = cells / 4; y < 3 * cells / 4; ++y) {
            for (int x = cells / 4; x < 3 * cells / 4; ++x) {
                const auto i = s.index(x, y, z);
                const bool surface = x == cells / 4 || y == cells / 4 || z == cells / 4;
                s.fill[i] = surface ? 0.5f : 1.0f;
                s.density[i] = 1.0f + 1e-3f * float(x);
                s.velocity[i] = {0.01f, -0.001f * float(y), 0.0f};
                s.flags[i] = surface ? 1 : 0;
            }
        }
    }
    s.scene = "drop";
    s.precision = "double";
    s.tau = 0.6;
    return s;
}

/// Sets one voxel of grid `name` in the file at `path` to `value`.
template <typename GridT>
void set_voxel(const std::filesystem::path& path, const std::string& name,
               const openvdb::Coord& voxel, const typename GridT::ValueType& value) {
    openvdb::initialize();
    openvdb::io::File in(path.string());
    in.open(/*delayLoad=*/false);  // read it all: the same path is written next
    const openvdb::GridPtrVecPtr grids = in.getGrids();
    const openvdb::MetaMap::Ptr meta = in.getMetadata();
    in.close();
    for (const openvdb::GridBase::Ptr& grid : *grids) {
        if (grid->getName() == name)
            openvdb::gridPtrCast<GridT>(grid)->tree().setValue(voxel, value);
    }
    openvdb::io::File(path.string()).write(*grids, *meta);
}

}  // namespace lbmtrace::test
