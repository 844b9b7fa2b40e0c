// `lbmtrace report` on a small drop_splash (24 cells, 32 x 32 pixels, one run): the CSV has a
// row per configuration and frame with finite figures, the reference's own method at depth 8
// is the most accurate trace, the table lists every curve, and bad options exit 2. The analytic
// report of the sphere at a tiny size (issue 13): a row per scene, curve and truth, the
// analytic method's own error zero. The simulation report (--scene validation) at scales 1 and 2:
// every case on every backend, or a row saying why not. Each report's backends table and every
// page (index.html, generated and committed) is parsed: every image and link must be a relative
// file that exists in the report's folder.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/support/cli.h"
#include "tests/support/page_links.h"

namespace {

namespace fs = std::filesystem;
using lbmtrace::test::expect_page_resolves;
using lbmtrace::test::quoted;
using lbmtrace::test::run_command;

std::string report(const std::string& arguments) {
    return std::string(LBMTRACE_BINARY) + " report --golden-dir " +
           quoted(fs::path(LBMTRACE_SOURCE_DIR) / "golden") + " " + arguments;
}

std::vector<std::string> split(const std::string& line) {
    std::vector<std::string> out;
    std::stringstream in(line);
    for (std::string field; std::getline(in, field, ',');) out.push_back(field);
    return out;
}

/// backends.csv has `rows` rows, every backend rendered (CI has PoCL and llvmpipe) with finite
/// figures, and each configuration on each of `backends`; the viewspace configuration only on
/// gl, its other rows saying why.
void expect_backend_rows(const fs::path& dir, int rows, const std::vector<std::string>& backends) {
    std::ifstream csv(dir / "backends.csv");
    std::string line;
    std::getline(csv, line);
    ASSERT_EQ(split(line).size(), 9u) << line;
    int n = 0;
    std::map<std::string, int> per_backend;
    while (std::getline(csv, line)) {
        ++n;
        const auto f = split(line);
        ASSERT_GE(f.size(), 8u) << line;
        ++per_backend[f[2]];
        if (f[1] == "viewspace (GL only)" && f[2] != "gl") {
            ASSERT_EQ(f.size(), 9u) << line;
            EXPECT_EQ(f[8], "the view-space method is the GL port's only") << line;
            continue;
        }
        ASSERT_EQ(f.size(), 8u) << line;  // the empty "unavailable" field ends the line
        for (int c = 4; c < 8; ++c)
            EXPECT_TRUE(std::isfinite(std::stod(f[std::size_t(c)]))) << line;
    }
    EXPECT_EQ(n, rows);
    for (const std::string& b : backends)
        EXPECT_EQ(per_backend[b], rows / int(backends.size())) << b;
}

TEST(ReportCli, SmallReportHasEveryCurveAndFiniteFigures) {
    lbmtrace::test::TempDir temp{"report_cli"};
    const auto r =
        run_command(report("--cells 24 --size 32 --runs 1 --backends 'reference double,reference "
                           "float' -q --out " +
                           quoted(temp.path())));
    std::printf("%s", r.output.c_str());
    ASSERT_EQ(r.status, 0);
    std::ifstream csv(temp.path() / "report.csv");
    std::string line;
    std::getline(csv, line);
    EXPECT_EQ(split(line).size(), 12u) << line;
    std::map<std::string, int> rows_per_curve;
    std::map<std::string, double> trace_rmse;
    int rows = 0;
    while (std::getline(csv, line)) {
        const auto f = split(line);
        ASSERT_EQ(f.size(), 12u) << line;
        ++rows;
        ++rows_per_curve[f[0]];
        for (int c = 4; c < 12; ++c) EXPECT_TRUE(std::isfinite(std::stod(f[std::size_t(c)])));
        if (f[0] == "trace") trace_rmse[f[1]] += std::stod(f[7]);
    }
    // 18 configurations (4 + 1 trace, 5 + 5 cast, 3 mesh) on 3 frames.
    EXPECT_EQ(rows, 18 * 3);
    EXPECT_EQ(rows_per_curve["trace"], 12);
    EXPECT_EQ(rows_per_curve["cast"], 15);
    EXPECT_EQ(rows_per_curve["cast+bisection"], 15);
    EXPECT_EQ(rows_per_curve["mesh"], 9);
    std::printf(
        "trace RMSE summed over frames: depth 1 %.4f, depth 8 %.4f (depth 8 must be "
        "smaller)\n",
        trace_rmse["depth 1"], trace_rmse["depth 8"]);
    EXPECT_LT(trace_rmse["depth 8"], trace_rmse["depth 1"]);
    std::ifstream md(temp.path() / "report.md");
    std::stringstream table;
    table << md.rdbuf();
    for (const char* curve :
         {"| trace |", "| trace smooth |", "| cast |", "| cast+bisection |", "| mesh |"})
        EXPECT_NE(table.str().find(curve), std::string::npos) << curve;
    if (fs::exists("/usr/bin/python3")) {
        EXPECT_TRUE(fs::exists(temp.path() / "report.png"));
        EXPECT_TRUE(fs::exists(temp.path() / "report.svg"));
    }
    // The two plots, the scale and 6 strips of 3 images, the two CSVs, the table, two SVGs.
    expect_page_resolves(temp.path(), 2 + 1 + 18 + 3);
    // 7 configurations (trace, cast, mesh, caustics, look at 1, 4, 16 spp) on the 2 backends
    // asked for (the analytic report below runs all 4, for time).
    expect_backend_rows(temp.path(), 8 * 2, {"reference double", "reference float"});
}

TEST(ReportCli, AnalyticReportOfTheSphereMeasuresEveryMethodAgainstTheShapes) {
    lbmtrace::test::TempDir temp{"report_cli"};
    const auto r =
        run_command(report("--scene sphere --size 24 --runs 1 --resolutions 16,24 -q "
                           "--out " +
                           quoted(temp.path())));
    std::printf("%s", r.output.c_str());
    ASSERT_EQ(r.status, 0);
    std::ifstream csv(temp.path() / "report.csv");
    std::string line;
    std::getline(csv, line);
    ASSERT_EQ(split(line).size(), 16u) << line;
    std::map<std::string, int> rows_per_scene;
    int analytic_rows = 0;
    while (std::getline(csv, line)) {
        const auto f = split(line);
        ASSERT_EQ(f.size(), 16u) << line;
        ++rows_per_scene[f[0]];
        for (int c = 8; c < 16; ++c) EXPECT_TRUE(std::isfinite(std::stod(f[std::size_t(c)])));
        if (f[1] == "analytic") {
            ++analytic_rows;
            EXPECT_EQ(std::stod(f[11]), 0.0) << line;  // the truth against itself
        }
    }
    // Per scene: the truth, 3 ramps x 2 normals x 2 resolutions, trace on the scene's volume,
    // and 8 methods each against the truth and against trace.
    for (const char* scene : {"sphere", "slab", "sphere_pair"})
        EXPECT_EQ(rows_per_scene[scene], 1 + 12 + 1 + 16) << scene;
    EXPECT_EQ(analytic_rows, 3);
    // The scale, 3 scenes x (2 trace + 5 method) strips of 3 images, plots, CSVs, table, SVGs.
    expect_page_resolves(temp.path(), 1 + 63 + 2 + 5);
    // Trace, cast and cast+bisection at step 1/4, mesh and viewspace on the sphere's own
    // volume, on 4 backends.
    expect_backend_rows(temp.path(), 5 * 4,
                        {"reference double", "reference float", "opencl", "gl"});
}

TEST(ReportCli, AFailedPlotKeepsThePreviousPngAndLeavesNoTemporary) {
    if (!fs::exists("/usr/bin/python3")) GTEST_SKIP() << "no /usr/bin/python3";
    lbmtrace::test::TempDir temp{"report_cli"};
    const fs::path png = temp.path() / "report.png";
    std::ofstream(png) << "the previous plot";
    // An unknown backend makes matplotlib refuse to start: the plot fails after the CSV and the
    // table are written, as an interrupted or broken plot would.
    const auto r =
        run_command("MPLBACKEND=nosuch " +
                    report("--cells 24 --size 32 --runs 1 --out " + quoted(temp.path())));
    std::printf("%s", r.output.c_str());
    EXPECT_EQ(r.status, 0);  // CSV and table are the report; the plot is optional
    EXPECT_NE(r.output.find("the plot needs python3-matplotlib"), std::string::npos);
    std::ifstream in(png);
    std::string contents;
    std::getline(in, contents);
    EXPECT_EQ(contents, "the previous plot");
    for (const auto& entry : fs::directory_iterator(temp.path()))
        EXPECT_EQ(entry.path().filename().string().find(".report.png.tmp"), std::string::npos)
            << entry.path();
}

TEST(ReportCli, SimulationReportRunsEveryCaseOnEveryBackend) {
    lbmtrace::test::TempDir temp{"report_cli"};
    const auto r =
        run_command(report("--scene validation --scales 1,2 --runs 1 --backends 'reference "
                           "double,opencl' -q --out " +
                           quoted(temp.path())));
    std::printf("%s", r.output.c_str());
    ASSERT_EQ(r.status, 0);
    std::ifstream csv(temp.path() / "report.csv");
    std::string line;
    std::getline(csv, line);
    ASSERT_EQ(split(line).size(), 10u) << line;
    std::map<std::string, int> measured, unavailable;
    while (std::getline(csv, line)) {
        const auto f = split(line);
        const std::string key = f[0] + " " + f[1];
        if (f.size() == 10 && !f[9].empty()) {
            ++unavailable[key];
            continue;
        }
        ASSERT_EQ(f.size(), 9u) << line;  // the empty "unavailable" field ends the line
        ++measured[key];
        for (int c = 6; c < 9; ++c)
            EXPECT_TRUE(std::isfinite(std::stod(f[std::size_t(c)]))) << line;
        EXPECT_GT(std::stod(f[8]), 0.0) << line;
    }
    for (const char* c :
         {"poiseuille", "poiseuille_exact", "shear_wave", "lid_cavity", "dam_break"})
        for (const char* b : {"reference double", "opencl"}) {
            const std::string key = std::string(c) + " " + b;
            EXPECT_EQ(measured[key], 2) << key;
            EXPECT_EQ(unavailable[key], 0) << key;
        }
    expect_page_resolves(temp.path(), 3);
}

TEST(ReportCli, CommittedReportPagesResolve) {
    // The pages under golden/ are what a reader opens first: each must work from its folder.
    int pages = 0;
    for (const auto& entry : fs::directory_iterator(fs::path(LBMTRACE_SOURCE_DIR) / "golden")) {
        const fs::path dir = entry.path() / "report";
        if (!fs::exists(dir / "index.html")) continue;
        ++pages;
        expect_page_resolves(dir, 3);
    }
    // drop_splash (simulated), sphere (analytic) and validation (the simulation's)
    EXPECT_GE(pages, 3);
}

TEST(ReportCli, BadOptionsExitTwo) {
    lbmtrace::test::TempDir temp{"report_cli"};
    for (const std::string& arguments :
         {"--scene nosuch --out " + quoted(temp.path()), "--runs 0 --out " + quoted(temp.path()),
          "--size 2 --out " + quoted(temp.path()), std::string("--cells 24"),
          "--scene sphere --cells 24 --out " + quoted(temp.path()),
          "--scene sphere --resolutions 2 --out " + quoted(temp.path()),
          "--resolutions 24 --out " + quoted(temp.path()),
          "--scene validation --scales 0 --out " + quoted(temp.path()),
          "--scene validation --cells 24 --out " + quoted(temp.path()),
          "--scales 2 --out " + quoted(temp.path()),
          "--backends cuda --out " + quoted(temp.path())}) {
        const auto r = run_command(report(arguments));
        std::printf("%s -> %d: %s", arguments.c_str(), r.status, r.output.c_str());
        EXPECT_EQ(r.status, 2) << arguments;
    }
}

}  // namespace
