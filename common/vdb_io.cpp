#include "common/vdb_io.h"

#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <mutex>
#include <new>
#include <set>
#include <stdexcept>
#include <system_error>

#include <fmt/format.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/Dense.h>
#include <openvdb/tools/Prune.h>

#include "common/atomic_file.h"
#include "common/child_process.h"
#include "common/errors.h"

namespace lbmtrace {

namespace fs = std::filesystem;

namespace {

// Names of the file metadata a snapshot carries; `extra` keys may not reuse them.
constexpr const char* meta_format = "lbmtrace_snapshot";  // format version, int32
constexpr const char* meta_cells = "cells";
constexpr const char* meta_step = "step";
constexpr const char* meta_scene = "scene";
constexpr const char* meta_precision = "precision";
constexpr const char* meta_tau = "tau";
constexpr const char* meta_gravity = "gravity";
constexpr int snapshot_format_version = 1;

// A dense copy larger than this is refused rather than risking the machine's memory (4 GiB of
// floats); lattices that large do not fit the rest of the pipeline either.
constexpr std::int64_t max_dense_voxels = std::int64_t(1) << 30;

void initialize_openvdb() {
    static std::once_flag once;
    std::call_once(once, [] { openvdb::initialize(); });
}

/// Voxel (i, j, k)'s centre at world (i + 0.5, j + 0.5, k + 0.5): index space is voxel centres.
openvdb::math::Transform::Ptr cell_centred_transform() {
    auto transform = openvdb::math::Transform::createLinearTransform(1.0);
    transform->postTranslate(openvdb::Vec3d(0.5, 0.5, 0.5));
    return transform;
}

openvdb::CoordBBox cell_box(int nx, int ny, int nz) {
    return openvdb::CoordBBox(openvdb::Coord(0, 0, 0), openvdb::Coord(nx - 1, ny - 1, nz - 1));
}

std::string format_coord(const openvdb::Coord& c) {
    return fmt::format("({}, {}, {})", c.x(), c.y(), c.z());
}

std::string format_box(const openvdb::CoordBBox& box) {
    return fmt::format("{}..{}", format_coord(box.min()), format_coord(box.max()));
}

template <typename GridT, typename ValueT>
typename GridT::Ptr sparse_grid(const std::string& name, const openvdb::CoordBBox& box,
                                const ValueT* values, const ValueT& background) {
    auto grid = GridT::create(background);
    grid->setName(name);
    grid->setTransform(cell_centred_transform());
    // Dense only reads through this pointer; its constructor wants a mutable one.
    openvdb::tools::Dense<ValueT, openvdb::tools::LayoutXYZ> dense(box,
                                                                   const_cast<ValueT*>(values));
    // Tolerance 0: exactly the background values stay inactive.
    openvdb::tools::copyFromDense(dense, *grid, openvdb::zeroVal<ValueT>());
    openvdb::tools::prune(grid->tree());
    return grid;
}

void check_size(const char* field, std::size_t size, std::int64_t cells) {
    if (std::int64_t(size) != cells) {
        throw std::invalid_argument(
            fmt::format("write_snapshot: field '{}' holds {} values, expected nx * ny * nz = {}",
                        field, size, cells));
    }
}

/// Cell coordinates of dense index n over a box of nx * ny cells per slice.
openvdb::Coord coord_of(std::int64_t n, int nx, int ny, const openvdb::Coord& min) {
    const auto x = int(n % nx), y = int(n / nx % ny), z = int(n / (std::int64_t(nx) * ny));
    return min + openvdb::Coord(x, y, z);
}

[[noreturn]] void input_error(const fs::path& path, const std::string& what) {
    throw InputError(fmt::format("{}: {}", path.string(), what));
}

// ---------------------------------------------------------------------------------------------
// File layout. OpenVDB trusts the lengths and offsets it reads: a cut or garbled file made it
// allocate gigabytes for one grid name, walk billions of grids, or read past the end unnoticed
// (a snapshot one byte short rendered). Before OpenVDB opens a file, its header, metadata and
// grid descriptors are walked here, every length and offset checked against the file's size.

/// Reads the file's fixed-layout parts; every read first checks that the file holds it.
class LayoutReader {
  public:
    explicit LayoutReader(const fs::path& path) : path_(path), in_(path, std::ios::binary) {
        std::error_code error;
        size_ = fs::file_size(path, error);
        if (error || !in_) input_error(path, fmt::format("cannot be read ({})", error.message()));
    }

    std::uint64_t size() const { return size_; }
    std::uint64_t offset() const { return offset_; }

    template <typename T>
    T value(const char* what) {
        need(sizeof(T), what);
        T v{};
        in_.read(reinterpret_cast<char*>(&v), sizeof v);
        check_stream(what);
        offset_ += sizeof v;
        return v;
    }
    std::string text(const char* what) {
        const auto length = value<std::uint32_t>(what);
        need(length, what);
        std::string t(length, '\0');
        in_.read(t.data(), std::streamsize(length));
        check_stream(what);
        offset_ += length;
        return t;
    }
    void skip(std::uint64_t bytes, const char* what) {
        need(bytes, what);
        seek(offset_ + bytes);
    }
    void seek(std::uint64_t to) {
        in_.seekg(std::streamoff(to));
        offset_ = to;
    }

  private:
    void need(std::uint64_t bytes, const char* what) const {
        if (bytes <= size_ - offset_) return;
        input_error(path_, fmt::format("is truncated or corrupt: {} needs {} bytes at byte {}, but "
                                       "the file ends at byte {}",
                                       what, bytes, offset_, size_));
    }
    void check_stream(const char* what) {
        if (!in_) input_error(path_, fmt::format("cannot read {} at byte {}", what, offset_));
    }

    fs::path path_;
    std::ifstream in_;
    std::uint64_t size_ = 0, offset_ = 0;
};

/// Bytes of a metadata value of `type` as OpenVDB 10's TypedMetadata<T>::readValue reads it,
/// sizeof(T) whatever the entry's size field says; 0 for the types that read their size field
/// (string, __delayedload) and for types OpenVDB does not know (it skips their size field).
std::uint64_t fixed_metadata_size(const std::string& type) {
    for (const auto& [name, size] : {std::pair<const char*, std::uint64_t>{"bool", 1},
                                     {"int32", 4},
                                     {"int64", 8},
                                     {"float", 4},
                                     {"double", 8},
                                     {"vec2i", 8},
                                     {"vec2s", 8},
                                     {"vec2d", 16},
                                     {"vec3i", 12},
                                     {"vec3s", 12},
                                     {"vec3d", 24},
                                     {"vec4i", 16},
                                     {"vec4s", 16},
                                     {"vec4d", 32},
                                     {"mat4s", 64},
                                     {"mat4d", 128}}) {
        if (type == name) return size;
    }
    return 0;
}

/// A metadata entry whose size field is not its fixed type's size: OpenVDB reads the type's
/// bytes and goes on out of step with the file. Found by the vdb fuzz target: a grid's
/// 'file_voxel_count' retyped from int64 to vec3s (12 bytes, its size field 8) made the reader
/// take the next entry's bytes as a string length, 9.5 GB and 35 s before its error.
void check_metadata_size(const fs::path& path, const std::string& where, const std::string& entry,
                         const std::string& type, std::uint64_t size) {
    const std::uint64_t fixed = fixed_metadata_size(type);
    if (fixed != 0 && size != fixed) {
        input_error(path, fmt::format("{} is corrupt: metadata '{}' ({}) has a size of {} bytes, "
                                      "but a {} value takes {}",
                                      where, entry, type, size, type, fixed));
    }
}

/// Walks grid `name`'s compression flags and metadata (OpenVDB's MetaMap::readMeta: a count,
/// then per entry a name, a type name, a size and the value), which lie between its start and
/// its data block. OpenVDB allocates what each size claims, and the delayed-load entry's leaf
/// count (io::DelayedLoadMetadata::readValue): a 10 KB file claiming 1.5 billion leaves took
/// 1.55 GB and 14 s to refuse. Every size must fit before the data block, and the leaf count
/// within the data block (each leaf's buffer takes a byte at least).
void check_grid_metadata(LayoutReader& in, const fs::path& path, const std::string& name,
                         std::uint64_t block_start, std::uint64_t grid_end) {
    auto left = [&] { return block_start - std::min(in.offset(), block_start); };
    auto refuse = [&](const std::string& field, std::uint64_t value, std::uint64_t room) {
        input_error(path, fmt::format("grid '{}' is corrupt: {} is {}, but {} bytes are left "
                                      "before its data block at byte {}",
                                      name, field, value, room, block_start));
    };
    in.value<std::uint32_t>("a grid's compression flags");
    // Each entry holds two string lengths and a size at least: 12 bytes.
    const auto entries = in.value<std::uint32_t>("a grid's metadata count");
    if (in.offset() > block_start || entries > left() / 12) {
        refuse("its metadata count", entries, left());
    }
    for (std::uint32_t n = 0; n < entries; ++n) {
        const std::string entry = in.text("a grid metadata name");
        const std::string type = in.text("a grid metadata type");
        const auto size = in.value<std::uint32_t>("a grid metadata size");
        if (in.offset() > block_start || size > left()) {
            refuse(fmt::format("the size of metadata '{}' ({})", entry, type), size, left());
        }
        check_metadata_size(path, fmt::format("grid '{}'", name), entry, type, size);
        const std::uint64_t value_end = in.offset() + size;
        if (type == "__delayedload" && size > 0) {
            // count, then per-leaf masks (int8) and compressed sizes (int64), each block either
            // raw (size field 0) or compressed (its byte count first).
            auto value_left = [&] { return value_end - std::min(in.offset(), value_end); };
            const std::string field = fmt::format("metadata '{}' ({})", entry, type);
            if (size < 8) refuse(field + "'s size", size, left());
            const auto leaves = in.value<std::uint32_t>("a delayed-load leaf count");
            if (leaves > grid_end - block_start) {
                input_error(path, fmt::format("grid '{}' is corrupt: {} claims {} leaves, more "
                                              "than its {}-byte data block can hold",
                                              name, field, leaves, grid_end - block_start));
            }
            for (const std::uint64_t bytes_per_leaf : {1, 8}) {
                if (value_left() < 4) break;  // the compressed sizes are optional
                const auto stored = in.value<std::uint32_t>("a delayed-load block size");
                if (bytes_per_leaf == 8 && stored == std::numeric_limits<std::uint32_t>::max()) {
                    break;
                }
                const std::uint64_t bytes = stored > 0 ? stored : leaves * bytes_per_leaf;
                if (bytes > value_left()) {
                    refuse(field + fmt::format("'s {} block size",
                                               bytes_per_leaf == 1 ? "mask" : "compressed-size"),
                           bytes, value_left());
                }
                in.skip(bytes, "a delayed-load block");
            }
        }
        in.seek(value_end);
    }
}

/// Bytes of a tree's value type, from the grid type ("Tree_float_5_4_3"), as a metadata value of
/// that type takes; 0 for types the topology walk leaves to OpenVDB.
std::uint64_t tree_value_size(const std::string& grid_type) {
    const std::string prefix = "Tree_";
    if (grid_type.rfind(prefix, 0) != 0) return 0;
    const std::string value =
        grid_type.substr(prefix.size(), grid_type.find('_', prefix.size()) - prefix.size());
    for (const char* known : {"float", "double", "int32", "int64", "vec3s", "vec3d", "vec3i"}) {
        if (value == known) return fixed_metadata_size(value);
    }
    return 0;
}

/// Walks grid `name`'s transform and its root node's tiles. RootNode::readTopology reads each
/// tile's active flag straight into a bool: a root claiming millions of tiles (found by the vdb
/// fuzz target) made it read past the data and load garbage as a bool (undefined behaviour),
/// and so would a flag byte other than 0 or 1. Stops, leaving the rest to OpenVDB, at a map
/// type or value type whose size it does not know.
void check_root_tiles(LayoutReader& in, const fs::path& path, const std::string& name,
                      const std::string& grid_type, std::uint64_t block_start) {
    const std::uint64_t value_size = tree_value_size(grid_type);
    if (value_size == 0) return;
    // Bytes of each map's fields (math/Maps.h, read()): Mat4d, or Vec3d each.
    const std::string map = in.text("a grid's transform type");
    std::uint64_t map_size = 0;
    for (const auto& [type, size] : {std::pair<const char*, std::uint64_t>{"AffineMap", 128},
                                     {"UnitaryMap", 128},
                                     {"ScaleMap", 5 * 24},
                                     {"UniformScaleMap", 5 * 24},
                                     {"TranslationMap", 24},
                                     {"ScaleTranslateMap", 6 * 24},
                                     {"UniformScaleTranslateMap", 6 * 24}}) {
        if (map == type) map_size = size;
    }
    if (map_size == 0) return;
    in.skip(map_size, "a grid's transform");
    in.skip(4 + value_size, "a grid's buffer count and background");
    const auto tiles = in.value<std::uint32_t>("a root tile count");
    in.value<std::uint32_t>("a root child count");
    const std::uint64_t tile_size = 12 + value_size + 1;
    if (in.offset() > block_start || tiles > (block_start - in.offset()) / tile_size) {
        input_error(path,
                    fmt::format("grid '{}' is corrupt: its root claims {} tiles, more than "
                                "the {} bytes before its data block can hold",
                                name, tiles, block_start - std::min(in.offset(), block_start)));
    }
    for (std::uint32_t n = 0; n < tiles; ++n) {
        in.skip(12 + value_size, "a root tile");
        const auto active = in.value<std::uint8_t>("a root tile's active flag");
        if (active > 1) {
            input_error(path, fmt::format("grid '{}' is corrupt: root tile {}'s active flag is {}, "
                                          "expected 0 or 1",
                                          name, n, active));
        }
    }
}

/// Walks the header, the file metadata and the grid descriptors of `path` (format 222 and
/// later, with grid offsets, as every OpenVDB since 3.0 writes); other layouts are left to
/// OpenVDB alone. InputError for anything that cannot fit the file.
void check_layout(const fs::path& path) {
    LayoutReader in(path);
    if (in.size() == 0) input_error(path, "cannot be read as an OpenVDB file: it is empty");
    if (in.size() < 8 || in.value<std::int64_t>("the magic number") != openvdb::OPENVDB_MAGIC) {
        input_error(path,
                    "cannot be read as an OpenVDB file: it does not start with OpenVDB's "
                    "magic number");
    }
    const auto version = in.value<std::uint32_t>("the file format version");
    if (version < openvdb::OPENVDB_FILE_VERSION_NODE_MASK_COMPRESSION ||
        version > openvdb::OPENVDB_FILE_VERSION) {
        return;
    }
    in.skip(8, "the library version");
    const bool grid_offsets = in.value<char>("the grid offsets flag") != 0;
    in.skip(36, "the file's UUID");
    if (!grid_offsets) return;

    // Each metadata entry holds at least two string lengths and a size: 12 bytes.
    const auto entries = in.value<std::int32_t>("the file metadata count");
    if (entries < 0 || std::uint64_t(entries) > (in.size() - in.offset()) / 12) {
        input_error(path, fmt::format("is corrupt: it claims {} file metadata entries, more than "
                                      "its {} bytes can hold",
                                      entries, in.size()));
    }
    for (std::int32_t n = 0; n < entries; ++n) {
        const std::string entry = in.text("a file metadata name");
        const std::string type = in.text("a file metadata type");
        const auto size = in.value<std::uint32_t>("a file metadata size");
        check_metadata_size(path, "its file metadata", entry, type, size);
        in.skip(size, "a file metadata value");
    }

    // A descriptor holds three string lengths and three offsets: 36 bytes at least.
    const auto grids = in.value<std::int32_t>("the grid count");
    if (grids < 0 || std::uint64_t(grids) > (in.size() - in.offset()) / 36) {
        input_error(path, fmt::format("is corrupt: it claims {} grids, more than its {} bytes can "
                                      "hold",
                                      grids, in.size()));
    }
    for (std::int32_t n = 0; n < grids; ++n) {
        std::string name = in.text("a grid name");
        name = name.substr(0, name.find('\x1e'));  // OpenVDB's suffix for repeated names
        const std::string grid_type = in.text("a grid type");
        const std::string parent = in.text("a grid's instance parent");
        const auto grid_start = in.value<std::int64_t>("a grid offset");
        const auto block_start = in.value<std::int64_t>("a grid offset");
        const auto grid_end = in.value<std::int64_t>("a grid offset");
        if (!(std::uint64_t(grid_start) >= in.offset() && block_start >= grid_start &&
              grid_end >= block_start)) {
            input_error(path, fmt::format("grid '{}' is corrupt: its offsets {}, {}, {} are out of "
                                          "order (its descriptor ends at byte {})",
                                          name, grid_start, block_start, grid_end, in.offset()));
        }
        if (std::uint64_t(grid_end) > in.size()) {
            input_error(path,
                        fmt::format("grid '{}' is cut short: it ends at byte {}, but the file "
                                    "has {} bytes (truncated?)",
                                    name, grid_end, in.size()));
        }
        in.seek(std::uint64_t(grid_start));
        check_grid_metadata(in, path, name, std::uint64_t(block_start), std::uint64_t(grid_end));
        // Since grid instancing the transform precedes the topology; instances have none.
        if (version >= openvdb::OPENVDB_FILE_VERSION_GRID_INSTANCING && parent.empty()) {
            check_root_tiles(in, path, name, grid_type.substr(0, grid_type.find("_HalfFloat")),
                             std::uint64_t(block_start));
        }
        in.seek(std::uint64_t(grid_end));
    }
}

/// Opens a VDB file, turning OpenVDB's exceptions into InputError naming the file.
std::unique_ptr<openvdb::io::File> open_vdb(const fs::path& path, ChildStage& stage) {
    initialize_openvdb();
    std::error_code error;
    if (!fs::exists(path, error)) input_error(path, "no such file");
    if (fs::is_directory(path, error)) input_error(path, "is a directory, not an OpenVDB file");
    stage.set("its header and metadata");
    check_layout(path);
    auto file = std::make_unique<openvdb::io::File>(path.string());
    try {
        file->open(/*delayLoad=*/false);
    } catch (const std::exception& e) {
        input_error(path, fmt::format("cannot be read as an OpenVDB file ({})", e.what()));
    }
    return file;
}

std::string grid_list(openvdb::io::File& file) {
    std::string list;
    for (auto name = file.beginName(); name != file.endName(); ++name) {
        if (!list.empty()) list += ", ";
        list += name.gridName();
    }
    return list.empty() ? "none" : list;
}

/// Reads grid `name`, which must hold `GridT`.
template <typename GridT>
typename GridT::Ptr read_typed_grid(openvdb::io::File& file, const fs::path& path,
                                    const std::string& name, ChildStage& stage) {
    if (!file.hasGrid(name)) {
        input_error(path,
                    fmt::format("no grid '{}' (grids in the file: {})", name, grid_list(file)));
    }
    stage.set(fmt::format("grid '{}'", name));
    openvdb::GridBase::Ptr base;
    try {
        base = file.readGrid(name);
    } catch (const std::exception& e) {
        input_error(path, fmt::format("grid '{}' cannot be read ({})", name, e.what()));
    }
    auto grid = openvdb::gridPtrCast<GridT>(base);
    if (!grid) {
        input_error(path,
                    fmt::format("grid '{}' holds {} values, expected {}", name, base->valueType(),
                                openvdb::typeNameAsString<typename GridT::ValueType>()));
    }
    return grid;
}

/// Serial: the readers run in a forked child, where TBB's worker threads do not exist.
template <typename GridT, typename ValueT>
void copy_dense(const GridT& grid, const openvdb::CoordBBox& box, ValueT* values) {
    openvdb::tools::Dense<ValueT, openvdb::tools::LayoutXYZ> dense(box, values);
    openvdb::tools::copyToDense(grid, dense, /*serial=*/true);
}

/// A snapshot grid's active voxels must lie inside the cells the file records.
void check_inside(const openvdb::GridBase& grid, const fs::path& path,
                  const openvdb::CoordBBox& cells) {
    const openvdb::CoordBBox active = grid.evalActiveVoxelBoundingBox();
    if (!active.empty() && !cells.isInside(active)) {
        input_error(path, fmt::format("grid '{}' has active voxels over {}, outside the cells {} "
                                      "that the 'cells' metadata records",
                                      grid.getName(), format_box(active), format_box(cells)));
    }
    const auto expected = cell_centred_transform();
    if (grid.transform() != *expected) {
        input_error(path, fmt::format("grid '{}' has a transform other than voxel size 1 with "
                                      "voxel (0, 0, 0) centred at (0.5, 0.5, 0.5)",
                                      grid.getName()));
    }
}

void check_finite(const float* values, std::int64_t count, const fs::path& path,
                  const std::string& grid, int nx, int ny, const openvdb::Coord& min) {
    for (std::int64_t n = 0; n < count; ++n) {
        if (!std::isfinite(values[n])) {
            input_error(path, fmt::format("grid '{}' holds {} at voxel {}", grid, values[n],
                                          format_coord(coord_of(n, nx, ny, min))));
        }
    }
}

/// A fill level is a fraction of the cell: anything outside [0, 1] is not one.
void check_fill_range(const float* values, std::int64_t count, const fs::path& path, int nx,
                      int ny) {
    for (std::int64_t n = 0; n < count; ++n) {
        if (!(values[n] >= 0.0f && values[n] <= 1.0f)) {
            input_error(
                path, fmt::format("grid 'fill' holds {} at voxel {}, outside [0, 1] "
                                  "(a fill level is a fraction of the cell)",
                                  values[n], format_coord(coord_of(n, nx, ny, openvdb::Coord(0)))));
        }
    }
}

// OpenVDB 10.0.1, the version Debian 12 ships, reads a value chunk that its size field marks as
// stored uncompressed into a buffer sized for the values it expects *before* it compares the
// two sizes (io::bloscFromStream; upstream checks first since 11.0). A corrupted size field
// thus overruns the heap, and the process dies later, often while the exception OpenVDB throws
// next unwinds. No check on our side can run between the two, so every read of a file runs in
// a child process: a reader that dies there is reported as a corrupt file naming the grid it
// was reading.
std::string read_in_child(const fs::path& path,
                          const std::function<void(ChildOutput&, ChildStage&)>& read) {
    initialize_openvdb();  // once, here: the child inherits the registered types
    // A reader that loops on a corrupt file must not hang the run: 60 s, plus 1 s per 20 MiB
    // (a disk or cache that delivers less than 20 MiB/s is not one we run on).
    std::error_code size_error;
    const std::uintmax_t bytes = fs::file_size(path, size_error);
    const auto limit = default_child_time_limit +
                       std::chrono::milliseconds(size_error ? 0 : bytes / (20 << 20) * 1000);
    // A corrupt size can make OpenVDB ask for more memory than there is, or for an impossible
    // container: in the child that is this file's fault, refused as its other corruptions are
    // (exit 2), not an internal error.
    const auto guarded = [&](ChildOutput& out, ChildStage& stage) {
        try {
            read(out, stage);
        } catch (const std::bad_alloc&) {
            input_error(path,
                        "cannot be read: the OpenVDB reader ran out of memory on it; the "
                        "file is corrupt");
        } catch (const std::length_error& e) {
            input_error(path, fmt::format("cannot be read: the OpenVDB reader asked for an "
                                          "impossible size ({}); the file is corrupt",
                                          e.what()));
        }
    };
    try {
        return run_in_child_process(guarded, limit);
    } catch (const ChildProcessDied& e) {
        input_error(path, fmt::format("{} cannot be read: the OpenVDB reader {}; the file is "
                                      "corrupt",
                                      e.stage.empty() ? "it" : e.stage, e.how));
    }
}

template <typename MetaT>
auto required_metadata(const openvdb::MetaMap& meta, const fs::path& path, const char* name) {
    const auto value = meta.getMetadata<MetaT>(name);
    if (!value) {
        const auto any = meta[name];
        if (any) {
            input_error(path, fmt::format("metadata '{}' is of type {}, expected {}", name,
                                          any->typeName(), MetaT::staticTypeName()));
        }
        input_error(path, fmt::format("no metadata '{}'", name));
    }
    return value->value();  // by value: auto drops the reference
}

bool reserved_name(const std::string& name) {
    static const std::set<std::string> reserved = {
        meta_format, meta_cells, meta_step, meta_scene, meta_precision, meta_tau, meta_gravity};
    return reserved.count(name) > 0;
}

std::string grid_class_name(openvdb::GridClass grid_class) {
    switch (grid_class) {
        case openvdb::GRID_LEVEL_SET:
            return "level set";
        case openvdb::GRID_FOG_VOLUME:
            return "fog volume";
        case openvdb::GRID_STAGGERED:
            return "staggered";
        default:
            return "unknown";
    }
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Snapshots

void write_snapshot(const fs::path& path, const Snapshot& s) {
    initialize_openvdb();
    if (s.nx <= 0 || s.ny <= 0 || s.nz <= 0) {
        throw std::invalid_argument(fmt::format(
            "write_snapshot: cell counts {} x {} x {} are not positive", s.nx, s.ny, s.nz));
    }
    const std::int64_t cells = s.cells();
    check_size("fill", s.fill.size(), cells);
    check_size("density", s.density.size(), cells);
    check_size("velocity", s.velocity.size(), cells);
    check_size("flags", s.flags.size(), cells);
    for (const auto& [key, value] : s.extra) {
        if (reserved_name(key)) {
            throw std::invalid_argument(
                fmt::format("write_snapshot: extra metadata '{}' reuses a reserved name", key));
        }
    }

    // A snapshot never carries NaN: an unstable run must have stopped before it got here.
    const openvdb::Coord origin(0, 0, 0);
    auto refuse = [&](const char* field, std::int64_t n, float value) {
        throw InstabilityError(
            fmt::format("step {}: {} is {} at cell {}; refusing to write it to {}", s.step, field,
                        value, format_coord(coord_of(n, s.nx, s.ny, origin)), path.string()));
    };
    std::vector<openvdb::Vec3s> velocity(static_cast<std::size_t>(cells));
    for (std::int64_t n = 0; n < cells; ++n) {
        if (!std::isfinite(s.fill[n])) refuse("fill", n, s.fill[n]);
        if (!std::isfinite(s.density[n])) refuse("density", n, s.density[n]);
        const auto& u = s.velocity[n];
        for (float component : u) {
            if (!std::isfinite(component)) refuse("velocity", n, component);
        }
        velocity[n] = openvdb::Vec3s(u[0], u[1], u[2]);
    }

    const openvdb::CoordBBox box = cell_box(s.nx, s.ny, s.nz);
    auto fill = sparse_grid<openvdb::FloatGrid>("fill", box, s.fill.data(), 0.0f);
    fill->setGridClass(openvdb::GRID_FOG_VOLUME);
    auto density = sparse_grid<openvdb::FloatGrid>("density", box, s.density.data(), 0.0f);
    density->setGridClass(openvdb::GRID_FOG_VOLUME);
    auto vel =
        sparse_grid<openvdb::Vec3SGrid>("velocity", box, velocity.data(), openvdb::Vec3s(0.0f));
    // A velocity transforms like a displacement: linear part only.
    vel->setVectorType(openvdb::VEC_CONTRAVARIANT_RELATIVE);
    auto flags = sparse_grid<openvdb::Int32Grid>("flags", box, s.flags.data(), s.flags_background);
    for (openvdb::GridBase* grid :
         std::array<openvdb::GridBase*, 4>{fill.get(), density.get(), vel.get(), flags.get()}) {
        grid->setCreator("lbmtrace");
        grid->setSaveFloatAsHalf(false);
    }

    openvdb::MetaMap meta;
    meta.insertMeta(meta_format, openvdb::Int32Metadata(snapshot_format_version));
    meta.insertMeta(meta_cells, openvdb::Vec3IMetadata(openvdb::Vec3i(s.nx, s.ny, s.nz)));
    meta.insertMeta(meta_step, openvdb::Int64Metadata(s.step));
    meta.insertMeta(meta_scene, openvdb::StringMetadata(s.scene));
    meta.insertMeta(meta_precision, openvdb::StringMetadata(s.precision));
    meta.insertMeta(meta_tau, openvdb::DoubleMetadata(s.tau));
    meta.insertMeta(meta_gravity, openvdb::Vec3DMetadata(
                                      openvdb::Vec3d(s.gravity[0], s.gravity[1], s.gravity[2])));
    for (const auto& [key, value] : s.extra) meta.insertMeta(key, openvdb::StringMetadata(value));

    const openvdb::GridCPtrVec grids = {
        openvdb::GridBase::ConstPtr(fill), openvdb::GridBase::ConstPtr(density),
        openvdb::GridBase::ConstPtr(vel), openvdb::GridBase::ConstPtr(flags)};
    write_atomically(path, [&](const fs::path& temporary) {
        try {
            openvdb::io::File file(temporary.string());
            file.write(grids, meta);
            file.close();
        } catch (const openvdb::Exception& e) {
            throw InputError(fmt::format("cannot write {}: {}", path.string(), e.what()));
        }
    });
}

void write_float_grid(const fs::path& path, const std::string& grid_name,
                      const DenseFloatGrid& grid) {
    initialize_openvdb();
    const std::int64_t voxels = std::int64_t(grid.nx) * grid.ny * grid.nz;
    check_size("values", grid.values.size(), voxels);
    for (std::int64_t n = 0; n < voxels; ++n) {
        if (!std::isfinite(grid.values[std::size_t(n)])) {
            throw std::invalid_argument(fmt::format("write_float_grid: value {} at voxel {}",
                                                    grid.values[std::size_t(n)], n));
        }
    }
    const openvdb::Coord min(grid.index_min[0], grid.index_min[1], grid.index_min[2]);
    const openvdb::CoordBBox box(min, min + openvdb::Coord(grid.nx - 1, grid.ny - 1, grid.nz - 1));
    auto out = sparse_grid<openvdb::FloatGrid>(grid_name, box, grid.values.data(), grid.background);
    out->setGridClass(grid.grid_class == "level set" ? openvdb::GRID_LEVEL_SET
                                                     : openvdb::GRID_FOG_VOLUME);
    out->setCreator("lbmtrace");
    out->setSaveFloatAsHalf(false);
    const openvdb::GridCPtrVec grids = {openvdb::GridBase::ConstPtr(out)};
    write_atomically(path, [&](const fs::path& temporary) {
        try {
            openvdb::io::File file(temporary.string());
            file.write(grids);
            file.close();
        } catch (const openvdb::Exception& e) {
            throw InputError(fmt::format("cannot write {}: {}", path.string(), e.what()));
        }
    });
}

namespace {

/// read_snapshot's work, in the child process.
Snapshot read_snapshot_here(const fs::path& path, ChildStage& stage,
                            const std::array<int, 3>* expected_cells) {
    auto file = open_vdb(path, stage);
    const openvdb::MetaMap::Ptr meta = file->getMetadata();
    if (!(*meta)[meta_cells]) {
        input_error(path,
                    "is not an lbmtrace snapshot (no 'cells' metadata); a single grid "
                    "can be read with read_float_grid");
    }
    Snapshot s;
    const openvdb::Vec3i cells = required_metadata<openvdb::Vec3IMetadata>(*meta, path, meta_cells);
    if (cells.x() <= 0 || cells.y() <= 0 || cells.z() <= 0) {
        input_error(path, fmt::format("metadata 'cells' is ({}, {}, {}), expected positive counts",
                                      cells.x(), cells.y(), cells.z()));
    }
    if (expected_cells && (cells.x() != (*expected_cells)[0] || cells.y() != (*expected_cells)[1] ||
                           cells.z() != (*expected_cells)[2])) {
        input_error(path, fmt::format("holds {}x{}x{} cells (metadata 'cells'), but the scene has "
                                      "{}x{}x{}",
                                      cells.x(), cells.y(), cells.z(), (*expected_cells)[0],
                                      (*expected_cells)[1], (*expected_cells)[2]));
    }
    if (std::int64_t(cells.x()) * cells.y() * cells.z() > max_dense_voxels) {
        input_error(path, fmt::format("metadata 'cells' is ({}, {}, {}): more than {} cells",
                                      cells.x(), cells.y(), cells.z(), max_dense_voxels));
    }
    s.nx = cells.x();
    s.ny = cells.y();
    s.nz = cells.z();
    s.step = required_metadata<openvdb::Int64Metadata>(*meta, path, meta_step);
    s.scene = required_metadata<openvdb::StringMetadata>(*meta, path, meta_scene);
    s.precision = required_metadata<openvdb::StringMetadata>(*meta, path, meta_precision);
    s.tau = required_metadata<openvdb::DoubleMetadata>(*meta, path, meta_tau);
    const openvdb::Vec3d g = required_metadata<openvdb::Vec3DMetadata>(*meta, path, meta_gravity);
    s.gravity = {g.x(), g.y(), g.z()};
    for (auto it = meta->beginMeta(); it != meta->endMeta(); ++it) {
        if (reserved_name(it->first)) continue;
        if (const auto text = meta->getMetadata<openvdb::StringMetadata>(it->first)) {
            s.extra[it->first] = text->value();
        }
    }

    const openvdb::CoordBBox box = cell_box(s.nx, s.ny, s.nz);
    const std::int64_t count = s.cells();
    const openvdb::Coord origin(0, 0, 0);

    auto fill = read_typed_grid<openvdb::FloatGrid>(*file, path, "fill", stage);
    check_inside(*fill, path, box);
    s.fill.resize(std::size_t(count));
    copy_dense(*fill, box, s.fill.data());
    check_finite(s.fill.data(), count, path, "fill", s.nx, s.ny, origin);
    check_fill_range(s.fill.data(), count, path, s.nx, s.ny);

    auto density = read_typed_grid<openvdb::FloatGrid>(*file, path, "density", stage);
    check_inside(*density, path, box);
    s.density.resize(std::size_t(count));
    copy_dense(*density, box, s.density.data());
    check_finite(s.density.data(), count, path, "density", s.nx, s.ny, origin);

    auto velocity = read_typed_grid<openvdb::Vec3SGrid>(*file, path, "velocity", stage);
    check_inside(*velocity, path, box);
    {
        std::vector<openvdb::Vec3s> dense(static_cast<std::size_t>(count));
        copy_dense(*velocity, box, dense.data());
        for (std::int64_t n = 0; n < count; ++n) {
            for (int c = 0; c < 3; ++c) {
                if (!std::isfinite(dense[n][c])) {
                    input_error(path,
                                fmt::format("grid 'velocity' holds {} at voxel {}", dense[n][c],
                                            format_coord(coord_of(n, s.nx, s.ny, origin))));
                }
            }
        }
        s.velocity.resize(std::size_t(count));
        for (std::int64_t n = 0; n < count; ++n) {
            s.velocity[n] = {dense[n].x(), dense[n].y(), dense[n].z()};
        }
    }

    auto flags = read_typed_grid<openvdb::Int32Grid>(*file, path, "flags", stage);
    check_inside(*flags, path, box);
    s.flags_background = flags->background();
    s.flags.resize(std::size_t(count));
    copy_dense(*flags, box, s.flags.data());
    return s;
}

void write_snapshot_bytes(ChildOutput& out, const Snapshot& s) {
    out.value(s.nx);
    out.value(s.ny);
    out.value(s.nz);
    out.values(s.fill);
    out.values(s.density);
    out.values(s.velocity);
    out.values(s.flags);
    out.value(s.flags_background);
    out.value(s.step);
    out.text(s.scene);
    out.text(s.precision);
    out.value(s.tau);
    out.value(s.gravity);
    out.value(std::uint64_t(s.extra.size()));
    for (const auto& [key, value] : s.extra) {
        out.text(key);
        out.text(value);
    }
}

Snapshot snapshot_from_bytes(ChildInput& in) {
    Snapshot s;
    s.nx = in.value<int>();
    s.ny = in.value<int>();
    s.nz = in.value<int>();
    s.fill = in.values<float>();
    s.density = in.values<float>();
    s.velocity = in.values<std::array<float, 3>>();
    s.flags = in.values<std::int32_t>();
    s.flags_background = in.value<std::int32_t>();
    s.step = in.value<std::int64_t>();
    s.scene = in.text();
    s.precision = in.text();
    s.tau = in.value<double>();
    s.gravity = in.value<std::array<double, 3>>();
    const auto extra = in.value<std::uint64_t>();
    for (std::uint64_t n = 0; n < extra; ++n) {
        std::string key = in.text();
        s.extra[key] = in.text();
    }
    return s;
}

}  // namespace

Snapshot read_snapshot(const fs::path& path) {
    const std::string bytes = read_in_child(path, [&](ChildOutput& out, ChildStage& stage) {
        write_snapshot_bytes(out, read_snapshot_here(path, stage, nullptr));
    });
    ChildInput in(bytes);
    return snapshot_from_bytes(in);
}

Snapshot read_snapshot(const fs::path& path, const std::array<int, 3>& expected_cells) {
    const std::string bytes = read_in_child(path, [&](ChildOutput& out, ChildStage& stage) {
        write_snapshot_bytes(out, read_snapshot_here(path, stage, &expected_cells));
    });
    ChildInput in(bytes);
    return snapshot_from_bytes(in);
}

// ---------------------------------------------------------------------------------------------
// Any float grid

namespace {

template <typename GridT>
DenseFloatGrid dense_float_grid(const GridT& grid, const fs::path& path) {
    const std::string& name = grid.getName();
    const openvdb::CoordBBox box = grid.evalActiveVoxelBoundingBox();
    if (box.empty()) input_error(path, fmt::format("grid '{}' has no active voxels", name));
    const openvdb::Coord dim = box.dim();
    const std::int64_t count = std::int64_t(dim.x()) * dim.y() * dim.z();
    if (count > max_dense_voxels) {
        input_error(path, fmt::format("grid '{}' spans {} voxels ({}), more than the {} this "
                                      "reader accepts",
                                      name, count, format_box(box), max_dense_voxels));
    }
    const double background = double(grid.background());
    if (!std::isfinite(background)) {
        input_error(path, fmt::format("grid '{}' has background {}", name, background));
    }

    DenseFloatGrid out;
    out.nx = dim.x();
    out.ny = dim.y();
    out.nz = dim.z();
    out.index_min = {box.min().x(), box.min().y(), box.min().z()};
    out.background = float(background);
    out.grid_class = grid_class_name(grid.getGridClass());
    const openvdb::Vec3d voxel = grid.voxelSize();
    out.voxel_size = {voxel.x(), voxel.y(), voxel.z()};
    const openvdb::Vec3d world = grid.indexToWorld(box.min());
    out.world_of_index_min = {world.x(), world.y(), world.z()};
    out.linear_transform = grid.transform().isLinear();

    using ValueT = typename GridT::ValueType;
    std::vector<ValueT> values(static_cast<std::size_t>(count));
    copy_dense(grid, box, values.data());
    out.values.resize(std::size_t(count));
    for (std::int64_t n = 0; n < count; ++n) {
        const ValueT v = values[n];
        if (!std::isfinite(v)) {
            input_error(path, fmt::format("grid '{}' holds {} at voxel {}", name, double(v),
                                          format_coord(coord_of(n, out.nx, out.ny, box.min()))));
        }
        out.values[n] = float(v);
    }
    return out;
}

/// read_float_grid's work, in the child process.
DenseFloatGrid read_float_grid_here(const fs::path& path, const std::string& grid_name,
                                    ChildStage& stage) {
    auto file = open_vdb(path, stage);
    if (!file->hasGrid(grid_name)) {
        input_error(
            path, fmt::format("no grid '{}' (grids in the file: {})", grid_name, grid_list(*file)));
    }
    stage.set(fmt::format("grid '{}'", grid_name));
    openvdb::GridBase::Ptr base;
    try {
        base = file->readGrid(grid_name);
    } catch (const std::exception& e) {
        input_error(path, fmt::format("grid '{}' cannot be read ({})", grid_name, e.what()));
    }
    if (auto grid = openvdb::gridPtrCast<openvdb::FloatGrid>(base)) {
        return dense_float_grid(*grid, path);
    }
    if (auto grid = openvdb::gridPtrCast<openvdb::DoubleGrid>(base)) {
        return dense_float_grid(*grid, path);
    }
    input_error(path, fmt::format("grid '{}' holds {} values, expected a scalar float or double "
                                  "grid",
                                  grid_name, base->valueType()));
}

}  // namespace

DenseFloatGrid read_float_grid(const fs::path& path, const std::string& grid_name) {
    const std::string bytes = read_in_child(path, [&](ChildOutput& out, ChildStage& stage) {
        const DenseFloatGrid grid = read_float_grid_here(path, grid_name, stage);
        out.value(grid.nx);
        out.value(grid.ny);
        out.value(grid.nz);
        out.value(grid.index_min);
        out.values(grid.values);
        out.value(grid.background);
        out.text(grid.grid_class);
        out.value(grid.voxel_size);
        out.value(grid.world_of_index_min);
        out.value(grid.linear_transform);
    });
    ChildInput in(bytes);
    DenseFloatGrid grid;
    grid.nx = in.value<int>();
    grid.ny = in.value<int>();
    grid.nz = in.value<int>();
    grid.index_min = in.value<std::array<int, 3>>();
    grid.values = in.values<float>();
    grid.background = in.value<float>();
    grid.grid_class = in.text();
    grid.voxel_size = in.value<std::array<double, 3>>();
    grid.world_of_index_min = in.value<std::array<double, 3>>();
    grid.linear_transform = in.value<bool>();
    return grid;
}

namespace {

/// list_grids's work, in the child process.
std::vector<GridSummary> list_grids_here(const fs::path& path, ChildStage& stage) {
    auto file = open_vdb(path, stage);
    stage.set("its grid metadata");
    openvdb::GridPtrVecPtr grids;
    try {
        grids = file->readAllGridMetadata();
    } catch (const std::exception& e) {
        input_error(path, fmt::format("grid metadata cannot be read ({})", e.what()));
    }
    std::vector<GridSummary> out;
    for (const auto& grid : *grids) {
        GridSummary summary;
        summary.name = grid->getName();
        summary.value_type = grid->valueType();
        summary.grid_class = grid_class_name(grid->getGridClass());
        if (const auto voxels = grid->getMetadata<openvdb::Int64Metadata>(
                openvdb::GridBase::META_FILE_VOXEL_COUNT)) {
            summary.active_voxels = voxels->value();
        }
        out.push_back(std::move(summary));
    }
    return out;
}

}  // namespace

std::vector<GridSummary> list_grids(const fs::path& path) {
    const std::string bytes = read_in_child(path, [&](ChildOutput& out, ChildStage& stage) {
        const std::vector<GridSummary> grids = list_grids_here(path, stage);
        out.value(std::uint64_t(grids.size()));
        for (const GridSummary& grid : grids) {
            out.text(grid.name);
            out.text(grid.value_type);
            out.text(grid.grid_class);
            out.value(grid.active_voxels);
        }
    });
    ChildInput in(bytes);
    std::vector<GridSummary> grids(in.value<std::uint64_t>());
    for (GridSummary& grid : grids) {
        grid.name = in.text();
        grid.value_type = in.text();
        grid.grid_class = in.text();
        grid.active_voxels = in.value<std::int64_t>();
    }
    return grids;
}

std::string openvdb_version() {
    return fmt::format("{} (ABI {})", openvdb::getLibraryVersionString(),
                       OPENVDB_ABI_VERSION_NUMBER);
}

}  // namespace lbmtrace
