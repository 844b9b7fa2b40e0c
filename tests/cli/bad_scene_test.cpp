// `lbmtrace simulate` on bad scene files: exit status 2, a message that names the file and the
// JSON pointer, and no output created. Every file in tests/cli/bad_scenes/ needs a row below.
#include <sys/wait.h>

#include <unistd.h>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iterator>
#include <map>
#include <ostream>
#include <string>

#include <gtest/gtest.h>

#include "tests/support/cli.h"

namespace {

namespace fs = std::filesystem;

struct BadScene {
    const char* file;      ///< in tests/cli/bad_scenes/
    const char* expected;  ///< substring of the error message: pointer and what is wrong
};

const BadScene bad_scenes[] = {
    {"missing_domain.json", "/domain: missing; expected"},
    {"missing_cells.json", "/domain/cells: missing; expected"},
    {"unknown_top_key.json", "/stpes: unknown key; expected one of"},
    {"unknown_physics_key.json", "/physics/tua: unknown key; expected one of collision, tau"},
    {"unknown_boundary_face.json", "/boundaries/top: unknown key; expected one of x-, x+"},
    {"wrong_type_tau.json", "/physics/tau: \"0.6\" has the wrong type (string)"},
    {"negative_cells.json", "/domain/cells/1: -8 is out of range"},
    {"non_integer_cells.json", "/domain/cells/1: 2.5 has the wrong type"},
    {"too_many_cells.json", "/domain/cells: [4096,4096,4096] is 68719476736 cells"},
    {"tau_too_small.json", "/physics/tau: 0.5 is out of range; expected a number > 0.5"},
    {"tau_and_viscosity.json", "/physics/viscosity: 0.1 is given together with /physics/tau"},
    {"liquid_outside.json", "/liquid/0: {\"box\""},
    {"box_min_above_max.json", "/liquid/0/box/max: [16,4,16] is not above min"},
    {"negative_radius.json", "/gas/0/sphere/radius: -4 is out of range"},
    {"ramp_below_one.json", "/liquid/0/sphere/ramp: 0.5 is out of range; expected a fill ramp"},
    {"ramp_on_obstacle.json", "/obstacles/0/box/ramp: 2 is given for an obstacle"},
    {"unknown_shape.json", "/obstacles/0/cylinder: unknown key"},
    {"half_sphere_bad_axis.json", "/obstacles/0/half_sphere/axis: \"y\" is not an axis"},
    {"unpaired_periodic.json", "/boundaries/x-: \"periodic\" is not paired"},
    {"moving_wall_too_fast.json", "/boundaries/y+/velocity: [0.7,0,0] is too fast"},
    {"moving_wall_normal.json", "/boundaries/y+/velocity: [0.05,0.01,0] has a component normal"},
    {"bad_collision.json", "/physics/collision: \"lbgk\" is not a known name"},
    {"kappa_out_of_range.json", "/physics/kappa: 0.5 is out of range"},
    {"units_with_tau.json", "/physics/tau: 0.6 cannot be given together with /units"},
    {"units_missing_velocity.json", "/units/velocity_m_s: missing"},
    {"units_tau_too_small.json", "/units/viscosity_m2_s: 1e-12 gives tau"},
    {"bad_name.json", "/name: \"drop splash\" is not a valid name"},
    {"output_every_zero.json", "/output_every: 0 is out of range"},
    {"render_not_object.json", "/render: \"fast\" has the wrong type (string)"},
    {"not_an_object.json", "(root): "},
    {"duplicate_key.json", "/physics/tau: duplicate key"},
    {"number_overflow.json", "invalid JSON: number overflow"},
    {"invalid_json.json", "invalid JSON: parse error at line 4"},
    {"empty_file.json", "invalid JSON: parse error at line 1"},
    // Numbers whose derived values break the run (issue 14, parts 4 and 5).
    {"viscosity_huge.json", "/physics/viscosity: 1e+308 gives tau = inf"},
    {"viscosity_denormal.json", "/physics/viscosity: 1e-320 gives tau = 0.5;"},
    {"tau_near_half.json",
     "/physics/tau: 0.5000000001 is out of range; expected a number > 0.5 "
     "(by at least 1e-6)"},
    {"gravity_huge.json", "/physics/gravity: [0,-1e+308,0] has |g| = 1e+308 per step"},
    {"ramp_huge.json",
     "/liquid/0/sphere/ramp: 1e+308 is out of range; expected a fill ramp "
     "width >= 1 and <= 8 cells"},
    {"box_corner_huge.json",
     "/liquid/0/box/max/0: 1e+308 is out of range; expected a number of "
     "cells within +-2^24"},
    {"smagorinsky_huge.json",
     "/physics/smagorinsky_constant: 1e+308 is out of range; expected a "
     "number in [0, 1]"},
    {"trt_magic_huge.json",
     "/physics/trt_magic: 1e+308 gives tau- = 1/2 + Lambda / (tau - 1/2) = "
     "inf (tau = 0.6)"},
    {"radius_negative_zero.json", "/liquid/0/sphere/radius: -0.0 is out of range"},
    // Integers past their type, literals JSON does not have, structure.
    {"steps_past_int.json", "/steps: 3000000000 is out of range; expected an integer >= 0"},
    {"cells_past_int64.json", "/domain/cells/0: 1e+20 is out of range"},
    {"nan_literal.json",
     "syntax error while parsing value - invalid literal; last read: '\"tau\": N'"},
    {"infinity_literal.json",
     "syntax error while parsing value - invalid literal; last read: '\"tau\": I'"},
    {"duplicate_key_nested.json", "/liquid/1/sphere/radius: duplicate key"},
    {"deep_nesting.json",
     "/render/camera/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0"
     "/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0: nested "
     "more than 64 levels deep"},
};

// Names the row in gtest's output instead of dumping its bytes.
void PrintTo(const BadScene& bad, std::ostream* os) {
    *os << bad.file;
}

using lbmtrace::test::quoted;
using lbmtrace::test::TempDir;
using Run = lbmtrace::test::CommandResult;
Run run(const std::string& command) {
    return lbmtrace::test::run_command(command);
}

const fs::path bad_scene_dir = fs::path(LBMTRACE_SOURCE_DIR) / "tests" / "cli" / "bad_scenes";

/// Runs `lbmtrace simulate` on `scene` and checks the contract for bad input.
void expect_rejected(const fs::path& scene, const std::string& expected) {
    TempDir tmp;
    ASSERT_FALSE(tmp.path().empty());
    const fs::path out = tmp.path() / "o";
    const Run result = run(std::string(LBMTRACE_BINARY) + " simulate " + quoted(scene) +
                           " --steps 1 --out " + quoted(out) + " --quiet");
    std::printf("  %s: exit %d: %s", scene.filename().c_str(), result.status,
                result.output.c_str());
    if (result.output.empty() || result.output.back() != '\n') std::printf("\n");
    EXPECT_EQ(result.status, 2);
    EXPECT_NE(result.output.find("lbmtrace: error: "), std::string::npos) << result.output;
    EXPECT_NE(result.output.find(scene.filename().string()), std::string::npos)
        << "the message does not name the file: " << result.output;
    EXPECT_NE(result.output.find(expected), std::string::npos)
        << "'" << expected << "' not in: " << result.output;
    EXPECT_FALSE(fs::exists(out)) << out << " was created for a bad scene";
}

class BadSceneTest : public testing::TestWithParam<BadScene> {};

TEST_P(BadSceneTest, ExitsWithStatus2AndNamesTheField) {
    const fs::path scene = bad_scene_dir / GetParam().file;
    ASSERT_TRUE(fs::exists(scene)) << scene;
    expect_rejected(scene, GetParam().expected);
}

std::string test_name(const testing::TestParamInfo<BadScene>& info) {
    std::string name = fs::path(info.param.file).stem().string();
    for (char& c : name) {
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
    }
    return name;
}

INSTANTIATE_TEST_SUITE_P(Files, BadSceneTest, testing::ValuesIn(bad_scenes), test_name);

TEST(BadScenes, EveryFileHasAnExpectation) {
    std::map<std::string, int> rows;
    for (const BadScene& bad : bad_scenes) ++rows[bad.file];
    int files = 0;
    for (const auto& entry : fs::directory_iterator(bad_scene_dir)) {
        if (entry.path().extension() != ".json") continue;
        ++files;
        EXPECT_EQ(rows[entry.path().filename().string()], 1)
            << entry.path().filename() << " needs exactly one row in bad_scenes[]";
    }
    std::printf("  %d bad scene files, %zu rows\n", files, std::size(bad_scenes));
    EXPECT_EQ(files, int(std::size(bad_scenes)));
    EXPECT_GE(files, 14);
}

TEST(BadScenes, NonexistentFile) {
    TempDir tmp;
    expect_rejected(tmp.path() / "no_such_scene.json", "cannot read");
}

TEST(BadScenes, DirectoryAsScene) {
    TempDir tmp;
    const fs::path folder = tmp.path() / "folder_scene.json";
    fs::create_directory(folder);
    expect_rejected(folder, "cannot read");
}

}  // namespace
