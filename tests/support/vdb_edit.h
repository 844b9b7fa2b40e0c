#pragma once
// Alters one voxel of a VDB file as another tool would, for tests of what lbmtrace refuses to
// read: write_snapshot never writes NaN, infinity or fill outside [0, 1] itself.
#include <filesystem>
#include <string>

#include <openvdb/openvdb.h>

namespace lbmtrace::test {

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
