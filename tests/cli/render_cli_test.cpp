// `lbmtrace render`: a small frame from a scene's initial state, and the errors that exit 2.
#include <sys/wait.h>

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include "tests/support/cli.h"

#include "common/image_io.h"
#include "common/vdb_io.h"

namespace {

namespace fs = std::filesystem;
using Command = lbmtrace::test::CommandResult;
Command run(const std::string& command) {
    return lbmtrace::test::run_command(command, true);
}

class RenderCli : public ::testing::Test {
  protected:
    void SetUp() override {
        ASSERT_FALSE(temp.path().empty());
        dir = temp.path();
        scene = lbmtrace::test::write_small_drop_scene(dir);
    }

    std::string render(const std::string& arguments) const {
        return std::string(LBMTRACE_BINARY) + " render '" + scene.string() + "' " + arguments;
    }

    lbmtrace::test::TempDir temp{"render_cli"};
    fs::path dir, scene;
};

TEST_F(RenderCli, RendersTheInitialState) {
    const fs::path out = dir / "frame.exr";
    const Command r = run(render("--step 0 --spp 2 --out '" + out.string() + "'"));
    std::printf("%s", r.output.c_str());
    ASSERT_EQ(r.status, 0);
    EXPECT_NE(r.output.find("rays"), std::string::npos);
    const lbmtrace::Image image = lbmtrace::read_image(out);
    EXPECT_EQ(image.width, 24);
    EXPECT_EQ(image.height, 16);
}

TEST_F(RenderCli, BadArgumentsExitTwo) {
    const std::string out = " --out '" + (dir / "x.png").string() + "'";
    for (const std::string& arguments :
         {"--step 0 --depth 0" + out, "--step 0 --depth 33" + out, out,
          "--step 0 --volume '" + (dir / "none.vdb").string() + "'" + out,
          "--volume '" + (dir / "none.vdb").string() + "'" + out,
          "--step 0 --out '" + (dir / "x.tif").string() + "'"}) {
        const Command r = run(render(arguments));
        std::printf("%s -> %d: %s", arguments.c_str(), r.status, r.output.c_str());
        EXPECT_EQ(r.status, 2) << arguments;
        EXPECT_NE(r.output.find("error"), std::string::npos) << arguments;
    }
}

TEST_F(RenderCli, EveryMethodRendersAndNamesItself) {
    for (const std::string method :
         {"--method trace", "--method cast --cast-step 0.5 --cast-bisection 2",
          "--method mesh --mesh-refine 2", "--method analytic"}) {
        const fs::path out = dir / "method.png";
        const Command r = run(render("--step 0 " + method + " --out '" + out.string() + "'"));
        std::printf("%s -> %d: %s", method.c_str(), r.status, r.output.c_str());
        ASSERT_EQ(r.status, 0) << method;
        EXPECT_TRUE(fs::exists(out));
        fs::remove(out);
    }
    const Command mesh =
        run(render("--step 0 --method mesh --out '" + (dir / "m.png").string() + "'"));
    EXPECT_NE(mesh.output.find("extraction"), std::string::npos) << "mesh reports its time";
    EXPECT_NE(mesh.output.find("BVH"), std::string::npos);
}

TEST_F(RenderCli, BadMethodOptionsExitTwoAndWriteNothing) {
    const fs::path out = dir / "bad.png";
    for (const std::string arguments :
         {"--method splat", "--method cast --cast-step 0", "--method cast --cast-step 5",
          "--method cast --cast-step nan", "--method cast --cast-bisection -1",
          "--method mesh --mesh-refine 3", "--method mesh --cast-step 0.5",
          "--method trace --mesh-refine 2", "--iso 0.3"}) {
        const Command r = run(render("--step 0 " + arguments + " --out '" + out.string() + "'"));
        std::printf("%s -> %d: %s", arguments.c_str(), r.status, r.output.c_str());
        EXPECT_EQ(r.status, 2) << arguments;
        EXPECT_FALSE(fs::exists(out)) << arguments;
    }
}

TEST_F(RenderCli, AnalyticIsTheReferencesAtStepZeroOnly) {
    const fs::path out = dir / "analytic.png";
    for (const std::string& arguments : {std::string("--step 1 --method analytic"),
                                         std::string("--step 0 --method analytic --backend opencl"),
                                         std::string("--step 0 --method analytic --backend gl")}) {
        const Command r = run(render(arguments + " --out '" + out.string() + "'"));
        std::printf("%s -> %d: %s", arguments.c_str(), r.status, r.output.c_str());
        EXPECT_EQ(r.status, 2) << arguments;
        EXPECT_NE(r.output.find("--method analytic"), std::string::npos) << arguments;
        EXPECT_FALSE(fs::exists(out)) << arguments;
    }
}

TEST_F(RenderCli, ViewspaceIsTheGlPortsAtOneSamplePerPixel) {
    // The reference and OpenCL have no view-space stage (and the OpenCL renderer refuses it
    // itself, gpu/trace_host.cpp); its layers are per pixel, so more than one sample is refused
    // too (by the GL renderer's host side).
    const fs::path out = dir / "viewspace.png";
    for (const auto& [arguments, says] :
         {std::pair<std::string, std::string>{"--step 0 --method viewspace", "--backend gl"},
          {"--step 0 --method viewspace --backend opencl", "--backend is opencl"},
          {"--step 0 --method viewspace --backend gl --spp 4", "--spp 1"}}) {
        const Command r = run(render(arguments + " --out '" + out.string() + "'"));
        std::printf("%s -> %d: %s", arguments.c_str(), r.status, r.output.c_str());
        EXPECT_EQ(r.status, 2) << arguments;
        EXPECT_NE(r.output.find("--method viewspace"), std::string::npos) << arguments;
        EXPECT_NE(r.output.find(says), std::string::npos) << arguments;
        EXPECT_FALSE(fs::exists(out)) << arguments;
    }
    const Command r = run(
        render("--step 0 --method viewspace --backend gl --spp 1 --out '" + out.string() + "'"));
    std::printf("%s", r.output.c_str());
    EXPECT_EQ(r.status, 0);
    EXPECT_NE(r.output.find("viewspace, GL"), std::string::npos);
    EXPECT_TRUE(fs::exists(out));
}

TEST_F(RenderCli, AMeshTheGlDeviceCannotHoldIsRefused) {
    // At 128^3 and refine 4 the sub-cell counts need 137 MB, over llvmpipe's 128 MiB storage
    // buffers (and those of many GPUs): refused as a device that cannot do it, exit 2, named.
    const fs::path big = dir / "big.json";
    {
        std::ofstream f(big);
        f << R"({"name": "big", "domain": {"cells": [128, 128, 128]},
            "liquid": [{"box": {"min": [0, 0, 0], "max": [128, 12, 128]}}],
            "render": {"camera": {"position": [160, 132, 188], "look_at": [64, 16, 64],
                       "width": 16, "height": 16}}})";
    }
    const fs::path out = dir / "big.exr";
    const Command r =
        run(std::string(LBMTRACE_BINARY) + " render '" + big.string() +
            "' --step 0 --method mesh --mesh-refine 4 --backend gl --out '" + out.string() + "'");
    std::printf("-> %d: %s", r.status, r.output.c_str());
    if (r.output.find("llvmpipe") == std::string::npos)
        GTEST_SKIP() << "not llvmpipe (whose storage buffers hold 128 MiB): " << r.output;
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.output.find("sub-cell counts needs 137388096 bytes"), std::string::npos);
    EXPECT_NE(r.output.find("--mesh-refine"), std::string::npos);
    EXPECT_FALSE(fs::exists(out));
}

/// A 16^3 level set of the scene's sphere (radius 4 around (8, 8, 8)) in voxels 2..13, and the
/// same surface as a fog "density" (minus the level set): one surface, two grid classes.
void write_user_grids(const fs::path& level_set_file, const fs::path& fog_file) {
    lbmtrace::DenseFloatGrid phi, density;
    phi.nx = phi.ny = phi.nz = 12;
    phi.index_min = {2, 2, 2};
    phi.grid_class = "level set";
    phi.background = 3.0f;
    for (int k = 0; k < 12; ++k)
        for (int j = 0; j < 12; ++j)
            for (int i = 0; i < 12; ++i) {
                const double x = i + 2.5 - 8, y = j + 2.5 - 8, z = k + 2.5 - 8;
                phi.values.push_back(float(std::min(3.0, std::sqrt(x * x + y * y + z * z) - 4)));
            }
    density = phi;
    density.grid_class = "fog volume";
    density.background = -phi.background;
    for (float& v : density.values) v = -v;
    lbmtrace::write_float_grid(level_set_file, "surface", phi);
    lbmtrace::write_float_grid(fog_file, "density", density);
}

TEST_F(RenderCli, RendersAUserLevelSetAndFogGridAsTheSameSurface) {
    const fs::path level_set = dir / "level_set.vdb", fog = dir / "fog.vdb";
    write_user_grids(level_set, fog);
    const fs::path a = dir / "a.exr", b = dir / "b.exr", none = dir / "none.exr";
    const Command r1 = run(render("--volume '" + level_set.string() +
                                  "' --grid surface --iso 0 --out '" + a.string() + "'"));
    const Command r2 = run(render("--volume '" + fog.string() + "' --grid density --iso 0 --out '" +
                                  b.string() + "'"));
    std::printf("%s%s", r1.output.c_str(), r2.output.c_str());
    ASSERT_EQ(r1.status, 0);
    ASSERT_EQ(r2.status, 0);
    EXPECT_NE(r1.output.find("inside where the value is below"), std::string::npos);
    EXPECT_NE(r2.output.find("inside where the value is above"), std::string::npos);
    // f = 0.5 - phi in both cases: the same field, so the same image bit for bit; and not the
    // empty scene's image (iso far outside every value: no surface at all).
    const lbmtrace::Image ia = lbmtrace::read_image(a), ib = lbmtrace::read_image(b);
    EXPECT_EQ(ia.pixels, ib.pixels);
    ASSERT_EQ(run(render("--volume '" + fog.string() + "' --grid density --iso 100 --out '" +
                         none.string() + "'"))
                  .status,
              0);
    const lbmtrace::Image empty = lbmtrace::read_image(none);
    int changed = 0;
    for (std::size_t i = 0; i < ia.pixels.size(); i += 3) {
        changed += ia.pixels[i] != empty.pixels[i] || ia.pixels[i + 1] != empty.pixels[i + 1] ||
                   ia.pixels[i + 2] != empty.pixels[i + 2];
    }
    std::printf("level-set sphere: %d of %d pixels differ from the empty scene (bound >= 10)\n",
                changed, ia.width * ia.height);
    EXPECT_GE(changed, 10);
}

TEST_F(RenderCli, BadUserGridsExitTwo) {
    const fs::path level_set = dir / "level_set.vdb", fog = dir / "fog.vdb";
    write_user_grids(level_set, fog);
    const fs::path out = dir / "bad.png";
    lbmtrace::DenseFloatGrid far;
    far.nx = far.ny = far.nz = 2;
    far.index_min = {100, 100, 100};
    far.values.assign(8, 1.0f);
    const fs::path far_file = dir / "far.vdb";
    lbmtrace::write_float_grid(far_file, "density", far);
    for (const std::string& arguments :
         {"--volume '" + level_set.string() + "' --grid nosuch", std::string("--grid surface"),
          "--volume '" + far_file.string() + "' --grid density",
          "--volume '" + fog.string() + "' --grid density --iso inf",
          "--volume '" + (dir / "missing.vdb").string() + "' --grid density"}) {
        const Command r = run(render(arguments + " --out '" + out.string() + "'"));
        std::printf("%s -> %d: %s", arguments.c_str(), r.status, r.output.c_str());
        EXPECT_EQ(r.status, 2) << arguments;
        EXPECT_NE(r.output.find("error"), std::string::npos) << arguments;
        EXPECT_FALSE(fs::exists(out)) << arguments;
    }
}

}  // namespace
