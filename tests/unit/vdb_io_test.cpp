// Snapshots survive a round trip through OpenVDB (values, metadata, the cell-centred transform),
// and every malformed file is an InputError that names the file and the grid. The foreign and
// corrupt files are made with OpenVDB directly, as another tool would make them.
#include "common/vdb_io.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <string>

#include <gtest/gtest.h>
#include <openvdb/openvdb.h>
#include <tbb/parallel_for.h>

#include "common/errors.h"
#include "tests/support/vdb_edit.h"

namespace fs = std::filesystem;
using lbmtrace::Snapshot;

namespace {

constexpr std::int32_t gas = 2;

class VdbIoTest : public ::testing::Test {
  protected:
    void SetUp() override {
        openvdb::initialize();
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        directory_ = fs::temp_directory_path() / (std::string("lbmtrace_vdb_") + info->name() +
                                                  "_" + std::to_string(::getpid()));
        fs::remove_all(directory_);
        fs::create_directories(directory_);
    }
    void TearDown() override { fs::remove_all(directory_); }

    /// A small state whose sizes are not multiples of OpenVDB's 8^3 leaves: a liquid block at
    /// the bottom (fill 1), an interface layer, gas above.
    static Snapshot make_snapshot() {
        Snapshot s;
        s.nx = 11;
        s.ny = 7;
        s.nz = 5;
        const auto n = std::size_t(s.cells());
        s.fill.resize(n);
        s.density.resize(n);
        s.velocity.resize(n);
        s.flags.resize(n);
        for (int z = 0; z < s.nz; ++z) {
            for (int y = 0; y < s.ny; ++y) {
                for (int x = 0; x < s.nx; ++x) {
                    const auto i = s.index(x, y, z);
                    const bool liquid = y < 3, interface = y == 3;
                    s.fill[i] = liquid ? 1.0f : interface ? 0.1f * float(x % 5) + 0.05f : 0.0f;
                    s.density[i] = liquid || interface ? 1.0f + 1e-4f * float(x + 3 * z) : 0.0f;
                    s.velocity[i] = {liquid ? 0.01f * float(x) : 0.0f, -0.002f * float(y), 0.0f};
                    s.flags[i] = liquid ? 0 : interface ? 1 : gas;
                }
            }
        }
        s.flags_background = gas;
        s.step = 1200;
        s.scene = "drop_splash";
        s.precision = "double";
        s.tau = 0.5123456789;
        s.gravity = {0.0, -1e-5, 0.25};
        s.extra = {{"collision", "trt"}, {"kappa", "0.001"}};
        return s;
    }

    static void write_text(const fs::path& path, const std::string& text) {
        std::ofstream(path) << text;
    }

    static std::string message_of(const std::function<void()>& f) {
        try {
            f();
        } catch (const lbmtrace::InputError& e) {
            std::printf("message: %s\n", e.what());
            return e.what();
        } catch (const std::exception& e) {
            ADD_FAILURE() << "expected InputError, got: " << e.what();
            return "";
        }
        ADD_FAILURE() << "expected InputError, nothing thrown";
        return "";
    }

    /// The error listing the grids of the fuzz corpus's `corrupt` gives, which must come fast:
    /// best of three against the best of three listings of the valid grid_level_set.vdb, both
    /// forking a reader child (the valid one also runs OpenVDB's whole read). Bound: three times
    /// the valid listing (the margin covers a loaded machine's fork), printed beside it.
    static std::string quick_listing_error(const std::string& corrupt_name) {
        const fs::path corpus = fs::path(LBMTRACE_SOURCE_DIR) / "tests" / "fuzz" / "corpus" / "vdb";
        const fs::path valid = corpus / "grid_level_set.vdb", corrupt = corpus / corrupt_name;
        auto seconds_of = [](const std::function<void()>& f) {
            const auto start = std::chrono::steady_clock::now();
            f();
            return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        };
        double valid_seconds = 1e30, corrupt_seconds = 1e30;
        std::string message;
        for (int n = 0; n < 3; ++n) {
            valid_seconds =
                std::min(valid_seconds,
                         seconds_of([&] { EXPECT_EQ(lbmtrace::list_grids(valid).size(), 1u); }));
            corrupt_seconds = std::min(
                corrupt_seconds,
                seconds_of([&] { message = message_of([&] { lbmtrace::list_grids(corrupt); }); }));
        }
        std::printf(
            "refused in %.4f s; bound: 3 x a valid %ju-byte grid's listing (%.4f s) = %.4f s\n",
            corrupt_seconds, std::uintmax_t(fs::file_size(valid)), valid_seconds,
            3 * valid_seconds);
        EXPECT_LT(corrupt_seconds, 3 * valid_seconds);
        EXPECT_TRUE(message.find(corrupt.string()) != std::string::npos) << message;
        return message;
    }

    static bool contains(const std::string& text, const std::string& part) {
        return text.find(part) != std::string::npos;
    }

    fs::path directory_;
};

TEST_F(VdbIoTest, SnapshotRoundTripKeepsValuesAndMetadata) {
    const Snapshot s = make_snapshot();
    const fs::path path = directory_ / "fill_001200.vdb";
    lbmtrace::write_snapshot(path, s);
    const Snapshot r = lbmtrace::read_snapshot(path);

    ASSERT_EQ(r.nx, s.nx);
    ASSERT_EQ(r.ny, s.ny);
    ASSERT_EQ(r.nz, s.nz);
    EXPECT_EQ(r.fill, s.fill);
    EXPECT_EQ(r.density, s.density);
    EXPECT_EQ(r.velocity, s.velocity);
    EXPECT_EQ(r.flags, s.flags);
    EXPECT_EQ(r.flags_background, gas);
    EXPECT_EQ(r.step, s.step);
    EXPECT_EQ(r.scene, s.scene);
    EXPECT_EQ(r.precision, s.precision);
    EXPECT_EQ(r.tau, s.tau);
    EXPECT_EQ(r.gravity, s.gravity);
    EXPECT_EQ(r.extra, s.extra);
    // Written through a temporary: only the target is left.
    int files = 0;
    for ([[maybe_unused]] const auto& entry : fs::directory_iterator(directory_)) ++files;
    EXPECT_EQ(files, 1);
}

TEST_F(VdbIoTest, OnlyNonBackgroundValuesAreStored) {
    const Snapshot s = make_snapshot();
    const fs::path path = directory_ / "s.vdb";
    lbmtrace::write_snapshot(path, s);
    std::int64_t nonzero_fill = 0, non_gas = 0;
    for (float f : s.fill) nonzero_fill += f != 0.0f;
    for (auto f : s.flags) non_gas += f != gas;
    bool saw_fill = false, saw_flags = false;
    for (const auto& grid : lbmtrace::list_grids(path)) {
        std::printf("grid %s: %s, %s, %lld active voxels\n", grid.name.c_str(),
                    grid.value_type.c_str(), grid.grid_class.c_str(),
                    static_cast<long long>(grid.active_voxels));
        if (grid.name == "fill") {
            saw_fill = true;
            EXPECT_EQ(grid.value_type, "float");
            EXPECT_EQ(grid.grid_class, "fog volume");
            EXPECT_EQ(grid.active_voxels, nonzero_fill);
        }
        if (grid.name == "flags") {
            saw_flags = true;
            EXPECT_EQ(grid.value_type, "int32");
            EXPECT_EQ(grid.active_voxels, non_gas);
        }
    }
    EXPECT_TRUE(saw_fill);
    EXPECT_TRUE(saw_flags);
}

TEST_F(VdbIoTest, VoxelCentresSitAtHalfIntegerWorldPositions) {
    Snapshot s = make_snapshot();
    std::fill(s.fill.begin(), s.fill.end(), 0.0f);
    s.fill[s.index(3, 2, 1)] = 0.75f;
    const fs::path path = directory_ / "one_voxel.vdb";
    lbmtrace::write_snapshot(path, s);

    const auto grid = lbmtrace::read_float_grid(path, "fill");
    EXPECT_EQ(grid.nx, 1);
    EXPECT_EQ(grid.ny, 1);
    EXPECT_EQ(grid.nz, 1);
    EXPECT_EQ(grid.index_min, (std::array<int, 3>{3, 2, 1}));
    EXPECT_EQ(grid.values, std::vector<float>{0.75f});
    EXPECT_EQ(grid.world_of_index_min, (std::array<double, 3>{3.5, 2.5, 1.5}));
    EXPECT_EQ(grid.voxel_size, (std::array<double, 3>{1.0, 1.0, 1.0}));
    EXPECT_TRUE(grid.linear_transform);

    // The same through OpenVDB itself, as Blender or Houdini would see it.
    openvdb::io::File file(path.string());
    file.open();
    const auto base = file.readGrid("fill");
    const openvdb::Vec3d world = base->indexToWorld(openvdb::Coord(3, 2, 1));
    EXPECT_EQ(world, openvdb::Vec3d(3.5, 2.5, 1.5));
    EXPECT_EQ(base->indexToWorld(openvdb::Coord(0, 0, 0)), openvdb::Vec3d(0.5, 0.5, 0.5));
}

TEST_F(VdbIoTest, ReadFloatGridIsDenseOverTheActiveBox) {
    const Snapshot s = make_snapshot();
    const fs::path path = directory_ / "s.vdb";
    lbmtrace::write_snapshot(path, s);
    const auto grid = lbmtrace::read_float_grid(path, "fill");
    // Liquid and interface occupy y in [0, 3] over the whole x and z range.
    EXPECT_EQ(grid.index_min, (std::array<int, 3>{0, 0, 0}));
    EXPECT_EQ(grid.nx, s.nx);
    EXPECT_EQ(grid.ny, 4);
    EXPECT_EQ(grid.nz, s.nz);
    for (int z = 0; z < grid.nz; ++z)
        for (int y = 0; y < grid.ny; ++y)
            for (int x = 0; x < grid.nx; ++x)
                ASSERT_EQ(grid.values[grid.index(x, y, z)], s.fill[s.index(x, y, z)]);
}

TEST_F(VdbIoTest, ForeignDoubleGridWithScaledTransform) {
    auto grid = openvdb::DoubleGrid::create(0.0);
    grid->setName("density");
    grid->setTransform(openvdb::math::Transform::createLinearTransform(0.25));
    auto accessor = grid->getAccessor();
    accessor.setValue(openvdb::Coord(-2, 0, 4), 0.5);
    accessor.setValue(openvdb::Coord(1, 1, 4), 2.0);
    const fs::path path = directory_ / "foreign.vdb";
    openvdb::io::File(path.string()).write({grid});

    const auto dense = lbmtrace::read_float_grid(path, "density");
    EXPECT_EQ(dense.index_min, (std::array<int, 3>{-2, 0, 4}));
    EXPECT_EQ(dense.nx, 4);
    EXPECT_EQ(dense.ny, 2);
    EXPECT_EQ(dense.nz, 1);
    EXPECT_EQ(dense.values[dense.index(0, 0, 0)], 0.5f);
    EXPECT_EQ(dense.values[dense.index(3, 1, 0)], 2.0f);
    EXPECT_EQ(dense.values[dense.index(1, 0, 0)], 0.0f);
    EXPECT_EQ(dense.voxel_size, (std::array<double, 3>{0.25, 0.25, 0.25}));
    EXPECT_EQ(dense.world_of_index_min, (std::array<double, 3>{-0.5, 0.0, 1.0}));
}

TEST_F(VdbIoTest, NanInAGridIsAnInputErrorNamingFileGridAndVoxel) {
    auto grid = openvdb::FloatGrid::create(0.0f);
    grid->setName("fill");
    grid->getAccessor().setValue(openvdb::Coord(4, 5, 6), std::numeric_limits<float>::quiet_NaN());
    const fs::path path = directory_ / "nan.vdb";
    openvdb::io::File(path.string()).write({grid});

    const std::string message = message_of([&] { lbmtrace::read_float_grid(path, "fill"); });
    EXPECT_TRUE(contains(message, path.string())) << message;
    EXPECT_TRUE(contains(message, "'fill'")) << message;
    EXPECT_TRUE(contains(message, "nan")) << message;
    EXPECT_TRUE(contains(message, "(4, 5, 6)")) << message;
}

TEST_F(VdbIoTest, NanIsNeverWrittenIntoASnapshot) {
    Snapshot s = make_snapshot();
    s.density[s.index(1, 2, 3)] = std::numeric_limits<float>::quiet_NaN();
    const fs::path path = directory_ / "unstable.vdb";
    try {
        lbmtrace::write_snapshot(path, s);
        FAIL() << "expected InstabilityError";
    } catch (const lbmtrace::InstabilityError& e) {
        const std::string message = e.what();
        std::printf("message: %s\n", message.c_str());
        EXPECT_TRUE(contains(message, "density")) << message;
        EXPECT_TRUE(contains(message, "(1, 2, 3)")) << message;
        EXPECT_TRUE(contains(message, "step 1200")) << message;
    }
    EXPECT_FALSE(fs::exists(path));
    EXPECT_TRUE(fs::is_empty(directory_));
}

TEST_F(VdbIoTest, MissingGridNamesFileGridAndWhatIsThere) {
    const fs::path path = directory_ / "s.vdb";
    lbmtrace::write_snapshot(path, make_snapshot());
    const std::string message = message_of([&] { lbmtrace::read_float_grid(path, "temperature"); });
    EXPECT_TRUE(contains(message, path.string())) << message;
    EXPECT_TRUE(contains(message, "'temperature'")) << message;
    EXPECT_TRUE(contains(message, "fill")) << message;  // lists the grids present
}

TEST_F(VdbIoTest, WrongGridTypeIsAnInputError) {
    const fs::path path = directory_ / "s.vdb";
    lbmtrace::write_snapshot(path, make_snapshot());
    const std::string message = message_of([&] { lbmtrace::read_float_grid(path, "velocity"); });
    EXPECT_TRUE(contains(message, path.string())) << message;
    EXPECT_TRUE(contains(message, "'velocity'")) << message;
    EXPECT_TRUE(contains(message, "vec3s")) << message;
}

TEST_F(VdbIoTest, SnapshotWithWrongGridTypeIsAnInputError) {
    // A file that claims to be a snapshot but stores fill as vectors.
    auto fill = openvdb::Vec3SGrid::create();
    fill->setName("fill");
    openvdb::MetaMap meta;
    meta.insertMeta("cells", openvdb::Vec3IMetadata(openvdb::Vec3i(2, 2, 2)));
    meta.insertMeta("step", openvdb::Int64Metadata(0));
    meta.insertMeta("scene", openvdb::StringMetadata("x"));
    meta.insertMeta("precision", openvdb::StringMetadata("float"));
    meta.insertMeta("tau", openvdb::DoubleMetadata(0.6));
    meta.insertMeta("gravity", openvdb::Vec3DMetadata(openvdb::Vec3d(0.0)));
    const fs::path path = directory_ / "typed.vdb";
    openvdb::io::File(path.string()).write({fill}, meta);
    const std::string message = message_of([&] { lbmtrace::read_snapshot(path); });
    EXPECT_TRUE(contains(message, path.string())) << message;
    EXPECT_TRUE(contains(message, "'fill'")) << message;
    EXPECT_TRUE(contains(message, "vec3s")) << message;
}

TEST_F(VdbIoTest, VoxelsOutsideTheRecordedCellsAreAnInputError) {
    Snapshot s = make_snapshot();
    const fs::path path = directory_ / "s.vdb";
    lbmtrace::write_snapshot(path, s);
    // Rewrite the file with a smaller 'cells' record than its grids cover.
    openvdb::io::File in(path.string());
    in.open();
    auto grids = in.getGrids();
    auto meta = in.getMetadata();
    in.close();
    meta->removeMeta("cells");
    meta->insertMeta("cells", openvdb::Vec3IMetadata(openvdb::Vec3i(4, 4, 4)));
    openvdb::io::File(path.string()).write(*grids, *meta);

    const std::string message = message_of([&] { lbmtrace::read_snapshot(path); });
    EXPECT_TRUE(contains(message, path.string())) << message;
    EXPECT_TRUE(contains(message, "'fill'")) << message;
    EXPECT_TRUE(contains(message, "cells")) << message;
}

TEST_F(VdbIoTest, PlainGridFileIsNotASnapshot) {
    auto grid = openvdb::FloatGrid::create(0.0f);
    grid->setName("fill");
    const fs::path path = directory_ / "plain.vdb";
    openvdb::io::File(path.string()).write({grid});
    const std::string message = message_of([&] { lbmtrace::read_snapshot(path); });
    EXPECT_TRUE(contains(message, path.string())) << message;
    EXPECT_TRUE(contains(message, "cells")) << message;
}

TEST_F(VdbIoTest, MissingAndNonVdbFilesAreInputErrors) {
    const fs::path missing = directory_ / "missing.vdb";
    std::string message = message_of([&] { lbmtrace::read_snapshot(missing); });
    EXPECT_TRUE(contains(message, missing.string())) << message;

    const fs::path text = directory_ / "scene.vdb";
    write_text(text, "{ \"this is\": \"json, not a VDB\" }\n");
    message = message_of([&] { lbmtrace::read_float_grid(text, "fill"); });
    EXPECT_TRUE(contains(message, text.string())) << message;
    message = message_of([&] { lbmtrace::list_grids(text); });
    EXPECT_TRUE(contains(message, text.string())) << message;
}

TEST_F(VdbIoTest, EmptyGridIsAnInputError) {
    auto grid = openvdb::FloatGrid::create(0.0f);
    grid->setName("fill");
    const fs::path path = directory_ / "empty.vdb";
    openvdb::io::File(path.string()).write({grid});
    const std::string message = message_of([&] { lbmtrace::read_float_grid(path, "fill"); });
    EXPECT_TRUE(contains(message, "'fill'")) << message;
    EXPECT_TRUE(contains(message, "no active voxels")) << message;
}

TEST_F(VdbIoTest, WrongFieldSizeIsRejectedBeforeWriting) {
    Snapshot s = make_snapshot();
    s.velocity.pop_back();
    const fs::path path = directory_ / "short.vdb";
    EXPECT_THROW(lbmtrace::write_snapshot(path, s), std::invalid_argument);
    EXPECT_FALSE(fs::exists(path));
}

// OpenVDB 10.0.1 overruns its own buffer on these files (a corrupted chunk size; vdb_io.cpp
// says more): read in a child process, they are an InputError here and this process's heap
// stays whole. TBB's workers run first, as they would after a simulation: the child must not
// wait for them.
TEST_F(VdbIoTest, CorpusFilesThatCrashedTheReaderAreInputErrors) {
    std::atomic<int> sum{0};
    tbb::parallel_for(0, 1000, [&](int i) { sum += i; });
    ASSERT_EQ(sum.load(), 999 * 1000 / 2);
    const fs::path corpus =
        fs::path(LBMTRACE_SOURCE_DIR) / "tests" / "fuzz" / "corpus" / "snapshot";
    for (const char* name : {"snapshot_crash_1.vdb", "snapshot_crash_2.vdb"}) {
        const fs::path path = corpus / name;
        ASSERT_TRUE(fs::exists(path)) << path;
        const std::string message = message_of([&] { lbmtrace::read_snapshot(path); });
        EXPECT_TRUE(contains(message, path.string())) << message;
        EXPECT_TRUE(contains(message, "grid '")) << message;
        EXPECT_TRUE(contains(message, "cannot be read")) << message;
    }
    // Still whole: a valid snapshot reads back after them.
    const fs::path path = directory_ / "after.vdb";
    lbmtrace::write_snapshot(path, make_snapshot());
    EXPECT_EQ(lbmtrace::read_snapshot(path).fill, make_snapshot().fill);
}

// A header's cell counts are checked against the scene's before they are allocated: this
// file claims 1024^3 cells (24 GB of dense fields) for a 4^3 scene.
TEST_F(VdbIoTest, CellCountsOtherThanTheScenesAreRefusedBeforeReadingGrids) {
    const fs::path path = directory_ / "claims_more.vdb";
    lbmtrace::write_snapshot(path, lbmtrace::test::cube_snapshot(4));
    openvdb::initialize();
    {
        openvdb::io::File file(path.string());
        file.open();
        openvdb::GridPtrVecPtr grids = file.getGrids();
        openvdb::MetaMap::Ptr meta = file.getMetadata();
        file.close();
        meta->removeMeta("cells");
        meta->insertMeta("cells", openvdb::Vec3IMetadata(openvdb::Vec3i(1024, 1024, 1024)));
        openvdb::io::File(path.string()).write(*grids, *meta);
    }
    const std::string message = message_of([&] { lbmtrace::read_snapshot(path, {4, 4, 4}); });
    EXPECT_TRUE(contains(message, path.string())) << message;
    EXPECT_TRUE(contains(message,
                         "holds 1024x1024x1024 cells (metadata 'cells'), but the scene "
                         "has 4x4x4"))
        << message;
}

// Found with the vdb fuzz target: grid 'surface''s delayed-load metadata in this mutated
// grid_level_set.vdb claims 1540424961 leaves. OpenVDB's readAllGridMetadata allocated them:
// the reader's child took 14 s and 1.55 GB (over 10 s under ASan) before the InputError. The
// layout walk refuses it before OpenVDB opens the file.
TEST_F(VdbIoTest, DelayedLoadLeafCountPastTheGridsDataIsRefusedBeforeOpenVdbReadsIt) {
    // Bound: three valid listings (quick_listing_error), against 14 s.
    const std::string message = quick_listing_error("vdb_timeout_034fcbcd.vdb");
    EXPECT_TRUE(contains(message, "grid 'surface'")) << message;
    EXPECT_TRUE(contains(message,
                         "metadata 'file_delayed_load' (__delayedload) claims "
                         "1540424961 leaves"))
        << message;
}

// Found by a clean-clone CI's vdb fuzz target (2026-12-25, after 71 executions): in this mutated
// grid_level_set.vdb the type of grid 'surface''s metadata 'file_voxel_count' reads vec3s instead
// of int64, its size field still 8. OpenVDB 10.0.1 reads the 12 bytes of a vec3s whatever the
// size says, takes what follows as the next entry's string lengths, and in the normal build
// took 9.5 GB and 35 s before its error (under ASan: out of memory, a timeout). The layout walk
// refuses a fixed-size type whose size field disagrees.
TEST_F(VdbIoTest, MetadataSizeOtherThanItsTypesIsRefusedBeforeOpenVdbReadsIt) {
    // Bound: three valid listings (quick_listing_error), against 35 s.
    const std::string message = quick_listing_error("vdb_timeout_metadata_size.vdb");
    EXPECT_TRUE(contains(message,
                         "grid 'surface' is corrupt: metadata 'file_voxel_count' (vec3s) has a "
                         "size of 8 bytes, but a vec3s value takes 12"))
        << message;
}

// Found with the vdb fuzz target: grid 'fill''s root node in this mutated snapshot claims
// 4190208 tiles; OpenVDB's RootNode::readTopology read them past the grid's topology and, the
// stream failing, loaded an uninitialized tile's active flag (byte 255) as a bool (UBSan: "not
// a valid value for type 'bool'"). The layout walk refuses the count first.
TEST_F(VdbIoTest, RootTileCountPastTheTopologyIsRefusedBeforeOpenVdbReadsIt) {
    const fs::path path = fs::path(LBMTRACE_SOURCE_DIR) / "tests" / "fuzz" / "corpus" / "vdb" /
                          "vdb_ubsan_bool_4a81e5ff.vdb";
    const std::string message = message_of([&] { lbmtrace::read_float_grid(path, "fill"); });
    EXPECT_TRUE(contains(message, path.string())) << message;
    EXPECT_TRUE(contains(message,
                         "grid 'fill' is corrupt: its root claims 4190208 tiles, more "
                         "than the 18684 bytes before its data block can hold"))
        << message;
}

// The metadata walk accepts what OpenVDB writes: the fuzz seeds, the golden volumes, and a
// grid written by python3-openvdb (corpus/vdb/grid_pyopenvdb.vdb).
TEST_F(VdbIoTest, ValidFilesPassTheMetadataWalk) {
    const fs::path source = LBMTRACE_SOURCE_DIR;
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(source / "tests" / "fuzz" / "corpus" / "vdb")) {
        const std::string name = entry.path().filename().string();
        if (name.rfind("grid_", 0) == 0 || name.rfind("snapshot_", 0) == 0) files.push_back(entry);
    }
    for (const auto& scene : fs::directory_iterator(source / "golden")) {
        if (!scene.is_directory()) continue;
        for (const auto& entry : fs::directory_iterator(scene)) {
            if (entry.path().extension() == ".vdb") files.push_back(entry);
        }
    }
    EXPECT_GE(files.size(), 11u);
    for (const fs::path& path : files) {
        std::vector<lbmtrace::GridSummary> grids;
        EXPECT_NO_THROW(grids = lbmtrace::list_grids(path)) << path;
        EXPECT_FALSE(grids.empty()) << path;
        std::printf("%s: %zu grids\n", path.filename().string().c_str(), grids.size());
    }
}

TEST_F(VdbIoTest, FillOutsideZeroToOneIsAnInputError) {
    Snapshot s = make_snapshot();
    const fs::path path = directory_ / "s.vdb";
    lbmtrace::write_snapshot(path, s);
    lbmtrace::test::set_voxel<openvdb::FloatGrid>(path, "fill", openvdb::Coord(2, 3, 4), 1.25f);
    const std::string message = message_of([&] { lbmtrace::read_snapshot(path); });
    EXPECT_TRUE(contains(message, path.string())) << message;
    EXPECT_TRUE(contains(message, "'fill' holds 1.25 at voxel (2, 3, 4), outside [0, 1]"))
        << message;
}

TEST_F(VdbIoTest, VersionIsReported) {
    const std::string version = lbmtrace::openvdb_version();
    std::printf("OpenVDB %s\n", version.c_str());
    EXPECT_FALSE(version.empty());
}

}  // namespace
