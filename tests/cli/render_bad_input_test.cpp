// `lbmtrace render` on bad input (issue 3, section 5, robustness): a volume file holding a NaN,
// a volume of the wrong size, a missing volume file and bad render sections each exit 2 with a
// message that names the file, the field and the value, and write no output at all.
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <ostream>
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

class RenderBadInput : public lbmtrace::test::SmallDropSceneTest {
  protected:
    RenderBadInput() : SmallDropSceneTest("render_bad_input", "frame.png") {}

    /// A scene like the small drop scene with `render` as its render section.
    fs::path scene_with_render(const std::string& name, const std::string& render) const {
        const fs::path file = dir / (name + ".json");
        std::ofstream(file) << R"({"name": "drop", "domain": {"cells": [16, 16, 16]},
            "liquid": [{"sphere": {"center": [8, 8, 8], "radius": 4}}], "render": )"
                            << render << "}";
        return file;
    }

    /// Runs `lbmtrace render SCENE ARGUMENTS --out frame.png`: exit 2, every one of `parts` in
    /// the message, and no new file in the folder (neither the frame nor a temporary).
    void expect_refused(const fs::path& scene_file, const std::string& arguments,
                        const std::vector<std::string>& parts) const {
        const auto files = [&] {
            return std::distance(fs::directory_iterator(dir), fs::directory_iterator());
        };
        const auto before = files();
        const lbmtrace::test::CommandResult r = lbmtrace::test::run_command(
            std::string(LBMTRACE_BINARY) + " render " + quoted(scene_file) + " " + arguments +
            " --out " + quoted(out));
        std::printf("%s %s -> exit %d: %s", scene_file.filename().c_str(), arguments.c_str(),
                    r.status, r.output.c_str());
        EXPECT_EQ(r.status, 2) << arguments;
        EXPECT_NE(r.output.find("error"), std::string::npos) << r.output;
        for (const std::string& part : parts)
            EXPECT_NE(r.output.find(part), std::string::npos)
                << "'" << part << "' not in " << r.output;
        EXPECT_FALSE(fs::exists(out)) << arguments;
        EXPECT_EQ(files(), before) << "a file was left behind by " << arguments;
    }
};

TEST_F(RenderBadInput, VolumeWithANan) {
    const fs::path volume = dir / "nan.vdb";
    lbmtrace::write_snapshot(volume, lbmtrace::test::cube_snapshot(16));
    // write_snapshot refuses to write a NaN (an unstable run must stop first).
    lbmtrace::test::set_voxel<openvdb::FloatGrid>(volume, "fill", openvdb::Coord(5, 6, 7),
                                                  std::numeric_limits<float>::quiet_NaN());
    expect_refused(scene, "--volume " + quoted(volume),
                   {volume.string(), "'fill'", "nan", "(5, 6, 7)"});
}

TEST_F(RenderBadInput, VolumeOfTheWrongSize) {
    const fs::path volume = dir / "small.vdb";
    lbmtrace::write_snapshot(volume, lbmtrace::test::cube_snapshot(8));
    expect_refused(scene, "--volume " + quoted(volume), {volume.string(), "8x8x8", "16x16x16"});
}

TEST_F(RenderBadInput, MissingVolumeFile) {
    const fs::path volume = dir / "absent.vdb";
    expect_refused(scene, "--volume " + quoted(volume), {volume.string(), "no such file"});
}

/// A render section that the renderer refuses, and what its message must say after the file.
struct BadRender {
    const char* name;
    const char* render;
    std::vector<std::string> parts;
};

// Names the row in gtest's output instead of dumping its bytes.
void PrintTo(const BadRender& bad, std::ostream* os) {
    *os << bad.name;
}

const BadRender bad_renders[] = {
    {"fov_zero", R"({"camera": {"fov_deg": 0}})", {"/render/camera/fov_deg: 0 is out of range"}},
    {"fov_180", R"({"camera": {"fov_deg": 180}})", {"/render/camera/fov_deg: 180"}},
    {"width_negative", R"({"camera": {"width": -4}})", {"/render/camera/width: -4"}},
    {"light_kind",
     R"({"light": {"type": "spot"}})",
     {"/render/light/type: \"spot\" is not a known name", "\"directional\""}},
    {"depth_zero",
     R"({"tracer": {"max_depth": 0}})",
     {"/render/tracer/max_depth: 0 is out of range", "[1, 32]"}},
    {"ior_below_one", R"({"liquid": {"ior": 0.5}})", {"/render/liquid/ior: 0.5"}},
    {"unknown_key", R"({"camrea": {}})", {"/render/camrea: unknown key"}},
    {"not_an_object", R"("fast")", {"/render: \"fast\""}},
};

class RenderBadSection : public RenderBadInput, public testing::WithParamInterface<BadRender> {};

TEST_P(RenderBadSection, ExitsTwoNamingFileFieldAndValue) {
    const BadRender& bad = GetParam();
    const fs::path file = scene_with_render(bad.name, bad.render);
    std::vector<std::string> parts{file.string()};
    parts.insert(parts.end(), bad.parts.begin(), bad.parts.end());
    expect_refused(file, "--step 0", parts);
}

INSTANTIATE_TEST_SUITE_P(Sections, RenderBadSection, testing::ValuesIn(bad_renders),
                         [](const testing::TestParamInfo<BadRender>& info) {
                             return std::string(info.param.name);
                         });

}  // namespace
