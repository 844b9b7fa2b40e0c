// `lbmtrace render --volume` on corrupt snapshots (issue 14, parts 4 and 5): every file of the
// regression corpus tests/fuzz/corpus/snapshot/, a valid snapshot cut at several lengths, an
// empty file, and grids holding NaN, infinities or fill levels outside [0, 1] each exit 2 with a
// message naming the file (and the grid, where one was being read), and write no output.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <openvdb/openvdb.h>

#include "common/vdb_io.h"
#include "tests/support/cli.h"
#include "tests/support/drop_scene_fixture.h"
#include "tests/support/vdb_edit.h"

namespace {

namespace fs = std::filesystem;
using lbmtrace::test::quoted;

const fs::path corpus_dir =
    fs::path(LBMTRACE_SOURCE_DIR) / "tests" / "fuzz" / "corpus" / "snapshot";

class CorruptVolume : public lbmtrace::test::SmallDropSceneTest {
  protected:
    CorruptVolume() : SmallDropSceneTest("corrupt_volume", "frame.png") {}

    /// Runs `lbmtrace render SCENE --volume VOLUME --out frame.png`: exit 2, an error naming
    /// the volume file and every one of `parts`, and no new file in the folder.
    std::string expect_refused(const fs::path& scene_file, const fs::path& volume,
                               const std::vector<std::string>& parts) const {
        const auto files = [&] {
            return std::distance(fs::directory_iterator(dir), fs::directory_iterator());
        };
        const auto before = files();
        const lbmtrace::test::CommandResult r = lbmtrace::test::run_command(
            std::string(LBMTRACE_BINARY) + " render " + quoted(scene_file) + " --volume " +
            quoted(volume) + " --out " + quoted(out));
        std::printf("  %s -> exit %d: %s", volume.filename().c_str(), r.status, r.output.c_str());
        EXPECT_EQ(r.status, 2) << volume;
        EXPECT_NE(r.output.find("lbmtrace: error: "), std::string::npos) << r.output;
        EXPECT_NE(r.output.find(volume.string()), std::string::npos)
            << "the message does not name the file: " << r.output;
        for (const std::string& part : parts)
            EXPECT_NE(r.output.find(part), std::string::npos)
                << "'" << part << "' not in " << r.output;
        EXPECT_FALSE(fs::exists(out)) << volume;
        EXPECT_EQ(files(), before) << "a file was left behind for " << volume;
        return r.output;
    }
};

// The two files that crashed `render --volume` with SIGSEGV (issue 14, part 5), and any input
// that crashes a reader later: dam_a16 snapshots (192 x 40 x 1 cells) whose value chunks have
// corrupted size fields.
TEST_F(CorruptVolume, EveryCorpusFileIsRefusedNamingFileAndGrid) {
    const fs::path dam = dir / "dam_a16.json";
    std::ofstream(dam) << R"({"name": "dam_a16", "domain": {"cells": [192, 40, 1]},
        "boundaries": {"z-": "periodic", "z+": "periodic"},
        "liquid": [{"box": {"min": [0, 0, 0], "max": [16, 32, 1]}}],
        "physics": {"collision": "smagorinsky", "tau": 0.5066666666666667,
                    "gravity": [0, -0.00015, 0]}, "render": {}})";
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(corpus_dir)) files.push_back(entry.path());
    std::sort(files.begin(), files.end());
    ASSERT_GE(files.size(), 2u) << corpus_dir;
    for (const fs::path& file : files) {
        SCOPED_TRACE(file.filename().string());
        expect_refused(dam, file, {"grid '", "cannot be read"});
    }
}

TEST_F(CorruptVolume, EmptyFile) {
    const fs::path volume = dir / "empty.vdb";
    std::ofstream{volume};
    expect_refused(scene, volume, {"cannot be read as an OpenVDB file"});
}

// Cut inside the header, inside each grid and one byte short of the end: never a crash, never
// a half-read volume rendered.
TEST_F(CorruptVolume, TruncatedSnapshotAtSeveralLengths) {
    const fs::path whole = dir / "whole.vdb.keep";
    lbmtrace::write_snapshot(whole, lbmtrace::test::cube_snapshot(16));
    std::ifstream in(whole, std::ios::binary);
    const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    in.close();
    ASSERT_GT(bytes.size(), 1000u);
    const std::size_t size = bytes.size();
    for (const std::size_t length : {std::size_t(4), std::size_t(16), std::size_t(200), size / 8,
                                     size / 4, size / 2, 3 * size / 4, size - 100, size - 1}) {
        SCOPED_TRACE("cut to " + std::to_string(length) + " of " + std::to_string(size));
        const fs::path volume = dir / ("cut_" + std::to_string(length) + ".vdb");
        std::ofstream(volume, std::ios::binary).write(bytes.data(), std::streamsize(length));
        expect_refused(scene, volume, {});
        fs::remove(volume);
    }
}

struct BadValue {
    const char* name;
    const char* grid;
    float value;
    std::vector<std::string> parts;
};

void PrintTo(const BadValue& bad, std::ostream* os) {
    *os << bad.name;
}

const float inf = std::numeric_limits<float>::infinity();

const BadValue bad_values[] = {
    {"fill_nan", "fill", std::numeric_limits<float>::quiet_NaN(), {"'fill'", "nan", "(3, 4, 5)"}},
    {"fill_inf", "fill", inf, {"'fill'", "inf", "(3, 4, 5)"}},
    {"fill_minus_inf", "fill", -inf, {"'fill'", "-inf"}},
    {"fill_above_one", "fill", 1.5f, {"'fill'", "1.5", "(3, 4, 5)", "outside [0, 1]"}},
    {"fill_below_zero", "fill", -0.25f, {"'fill'", "-0.25", "outside [0, 1]"}},
    {"density_nan", "density", std::numeric_limits<float>::quiet_NaN(), {"'density'", "nan"}},
    {"density_inf", "density", inf, {"'density'", "inf", "(3, 4, 5)"}},
};

class CorruptVolumeValue : public CorruptVolume, public testing::WithParamInterface<BadValue> {};

TEST_P(CorruptVolumeValue, IsRefusedNamingFileGridVoxelAndValue) {
    const BadValue& bad = GetParam();
    const fs::path volume = dir / (std::string(bad.name) + ".vdb");
    lbmtrace::write_snapshot(volume, lbmtrace::test::cube_snapshot(16));
    lbmtrace::test::set_voxel<openvdb::FloatGrid>(volume, bad.grid, openvdb::Coord(3, 4, 5),
                                                  bad.value);
    expect_refused(scene, volume, bad.parts);
}

INSTANTIATE_TEST_SUITE_P(Values, CorruptVolumeValue, testing::ValuesIn(bad_values),
                         [](const testing::TestParamInfo<BadValue>& info) {
                             return std::string(info.param.name);
                         });

TEST_F(CorruptVolume, VelocityHoldingInfinity) {
    const fs::path volume = dir / "velocity_inf.vdb";
    lbmtrace::write_snapshot(volume, lbmtrace::test::cube_snapshot(16));
    lbmtrace::test::set_voxel<openvdb::Vec3SGrid>(volume, "velocity", openvdb::Coord(6, 6, 6),
                                                  openvdb::Vec3s(0.0f, inf, 0.0f));
    expect_refused(scene, volume, {"'velocity'", "inf", "(6, 6, 6)"});
}

}  // namespace
