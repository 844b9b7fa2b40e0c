#pragma once
// The one OpenVDB adapter: lbmtrace snapshots (grids fill, density, velocity, flags) and any
// user's float grid. No other file includes OpenVDB headers.
#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace lbmtrace {

/// One simulation state on the interior cells, dense, index x + nx * (y + ny * z). In the file,
/// voxel (i, j, k) has its centre at world (i + 0.5, j + 0.5, k + 0.5), voxel size 1.
struct Snapshot {
    int nx = 0, ny = 0, nz = 0;
    std::vector<float> fill;                     ///< fill level eps in [0, 1]
    std::vector<float> density;                  ///< rho
    std::vector<std::array<float, 3>> velocity;  ///< u
    std::vector<std::int32_t> flags;             ///< cell types
    std::int32_t flags_background = 0;           ///< the gas code: flags equal to it are not stored

    std::int64_t step = 0;
    std::string scene;      ///< scene name
    std::string precision;  ///< "float" or "double"
    double tau = 0.0;
    std::array<double, 3> gravity{};
    /// Further file metadata, stored as strings under their own names (which must not be one of
    /// the names above, nor "cells" or "lbmtrace_snapshot").
    std::map<std::string, std::string> extra;

    std::int64_t cells() const { return std::int64_t(nx) * ny * nz; }
    std::int64_t index(int x, int y, int z) const {
        return x + std::int64_t(nx) * (y + std::int64_t(ny) * z);
    }
};

/// Writes `snapshot` to `path` atomically (temporary, then rename). Every field must hold
/// nx * ny * nz values (std::invalid_argument otherwise); a NaN or infinity in fill, density or
/// velocity throws InstabilityError naming the step, the cell and the value. Values equal to the
/// background (0, or flags_background) are not stored; constant blocks become tiles.
void write_snapshot(const std::filesystem::path& path, const Snapshot& snapshot);

/// Reads a file written by write_snapshot back densely. Any problem (missing or unreadable file,
/// not an lbmtrace snapshot, a missing grid or metadata, a wrong type, a voxel outside the
/// recorded cell counts, a NaN) throws InputError naming the file, the grid and the value.
Snapshot read_snapshot(const std::filesystem::path& path);
/// As above, for a file that must hold `expected_cells` (the scene's nx, ny, nz): other cell
/// counts in its metadata are an InputError before any grid is read or any field allocated,
/// so a corrupt header cannot claim gigabytes.
Snapshot read_snapshot(const std::filesystem::path& path, const std::array<int, 3>& expected_cells);

/// A scalar grid of any OpenVDB file, dense over its active voxels' bounding box.
struct DenseFloatGrid {
    int nx = 0, ny = 0, nz = 0;
    std::array<int, 3> index_min{};  ///< index-space coordinate of values[0]
    std::vector<float> values;       ///< index (x - min) + nx * ((y - min) + ny * (z - min))
    float background = 0.0f;         ///< the value outside the active voxels
    std::string grid_class;          ///< "fog volume", "level set", "staggered" or "unknown"
    std::array<double, 3> voxel_size{};
    std::array<double, 3> world_of_index_min{};  ///< world position of voxel index_min's centre
    bool linear_transform = true;  ///< false for frustum or other non-affine transforms

    std::int64_t index(int x, int y, int z) const {
        return x + std::int64_t(nx) * (y + std::int64_t(ny) * z);
    }
};

/// Reads grid `grid_name` (float or double values) of `path`. Errors (missing file, not a VDB,
/// no such grid, a non-scalar grid, no active voxels, a NaN, too many voxels) are InputError
/// naming the file, the grid and the value.
DenseFloatGrid read_float_grid(const std::filesystem::path& path, const std::string& grid_name);

/// Writes `grid` (its values, index_min, background and grid_class, "level set" or otherwise a
/// fog volume; voxel size 1, cell-centred like snapshots) as the one float grid of `path`,
/// atomically. std::invalid_argument for a size mismatch or a non-finite value.
void write_float_grid(const std::filesystem::path& path, const std::string& grid_name,
                      const DenseFloatGrid& grid);

/// Name, value type and size of one grid in a file, read without loading its voxels.
struct GridSummary {
    std::string name;
    std::string value_type;  ///< OpenVDB's name: "float", "double", "vec3s", "int32", ...
    std::string grid_class;
    std::int64_t active_voxels = -1;  ///< -1 when the file does not record it
};

/// The grids stored in `path`; InputError if it cannot be read as an OpenVDB file.
std::vector<GridSummary> list_grids(const std::filesystem::path& path);

/// The OpenVDB library version, e.g. "10.0.1 (ABI 10)".
std::string openvdb_version();

}  // namespace lbmtrace
