// lbmtrace report --scene drop_splash --out DIR: error against run time for every CPU method.
//
// Three frames of the scene's run (at 5/14, 1/2 and 9/14 of its steps: steps 500, 700 and 900
// of drop_splash) are simulated once in double. Each method renders each frame with the same
// pixel samples (the scene's camera; caustics off, so that photon noise does not blur what is
// compared), as a curve over its own cost parameter:
//   trace          max depth 1, 2, 4, 8 (gradient normals), and "trace smooth" (depth 8)
//   cast           step 1, 1/2, 1/4, 1/8, 1/16 cells, without bisection and with 4 steps
//   mesh           marching cubes on the grid and on 2x and 4x refined grids
// The reference is trace in double at depth 32: the exact iso-surface the scene defines.
// Error: RMSE of the frame, the share of pixels over 0.05, the fraction of pixels whose first
// hit (liquid or not) disagrees with the reference's, and the mean distance (cells) and angle
// between first hits and their normals where both hit liquid.
// Time: the median of --runs runs per frame (at least 3 by default), split into preparation
// (min/max grid; mesh extraction and BVH build) and tracing.
//
// Writes DIR/report.csv (one row per configuration and frame), DIR/report.md (the table, means
// over the frames), DIR/report.png and .svg (tools/plot_report.py with Debian's
// python3-matplotlib) and DIR/index.html: the plot, the table and, for the middle frame, a
// strip per method of the same crop (reference | method | difference, false-coloured).
//
// A scene at step 0 made of shapes (the sphere) gets the analytic report instead
// (report_analytic.h): every method against the shapes themselves; --scene validation the
// simulation's (report_simulation.h).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <glm/geometric.hpp>

#include "common/atomic_file.h"
#include "common/errors.h"
#include "common/image_compare.h"
#include "common/planner.h"
#include "common/render_settings.h"
#include "common/scene.h"
#include "common/timing.h"
#include "reference/lbm/simulation.h"
#include "tools/lbmtrace/commands.h"
#include "tools/lbmtrace/frame_render.h"
#include "tools/lbmtrace/golden_frames.h"
#include "tools/lbmtrace/report_analytic.h"
#include "tools/lbmtrace/report_measure.h"
#include "tools/lbmtrace/report_page.h"
#include "tools/lbmtrace/report_simulation.h"

namespace lbmtrace::cli {

namespace {

namespace fs = std::filesystem;

struct ReportOptions {
    std::string scene = "drop_splash";
    std::string out;
    std::string golden_dir = "golden";
    std::optional<int> cells;
    std::optional<int> size;
    int runs = 3;
    std::vector<int> resolutions;  ///< analytic scenes only
    std::vector<std::string> backends = report_backends;
    std::vector<int> scales;  ///< --scene validation only
};

/// The middle frame on every backend: the default methods against the depth-32 reference, and
/// the golden trace frame's caustics and look frame's samples per pixel against their own.
std::vector<BackendRow> compare_backends(const Scene& scene, const RenderSettings& base,
                                         const Snapshot& snapshot, const FrameResult& reference,
                                         const ReportOptions& o, const GlobalOptions& g) {
    std::vector<BackendRow> rows;
    const auto add = [&](const RenderSettings& settings, const Image& truth,
                         const std::string& configuration) {
        for (BackendRow& r : backend_rows(scene, settings, snapshot, truth, configuration,
                                          o.backends, o.runs, g.threads))
            rows.push_back(std::move(r));
    };
    const auto truth_of = [&](RenderSettings settings) {
        settings.tracer.method = SurfaceMethod::trace;
        settings.tracer.max_depth = max_tracer_depth;
        return render_frame(scene, settings, snapshot, "", Precision::dual).image;
    };
    RenderSettings trace = base;
    trace.tracer.method = SurfaceMethod::trace;
    trace.tracer.max_depth = 8;
    add(trace, reference.image, "trace depth 8");
    RenderSettings cast = trace;
    cast.tracer.method = SurfaceMethod::cast;
    cast.tracer.cast_step = 0.25;
    cast.tracer.cast_bisection = 4;
    add(cast, reference.image, "cast step 1/4, 4 bisections");
    RenderSettings mesh = trace;
    mesh.tracer.method = SurfaceMethod::mesh;
    mesh.tracer.mesh_refine = 1;
    add(mesh, reference.image, "mesh refine 1");
    RenderSettings viewspace = trace;
    viewspace.tracer.method = SurfaceMethod::viewspace;
    viewspace.camera.samples_per_pixel = 1;
    add(viewspace, reference.image, "viewspace (GL only)");
    // The golden frames' settings at the report's size; their photons scaled with the pixels
    // (at least 4096), so a small report's caustics cost what its frame does.
    const auto sized = [&](RenderSettings s) {
        const double pixels = double(base.camera.width) * base.camera.height;
        const double golden_pixels = double(s.camera.width) * s.camera.height;
        if (pixels < golden_pixels) {
            s.caustics.photons = std::max<std::int64_t>(
                4096, std::int64_t(double(s.caustics.photons) * pixels / golden_pixels));
        }
        s.full_pipeline = base.full_pipeline;
        s.camera.width = base.camera.width;
        s.camera.height = base.camera.height;
        return s;
    };
    for (const FrameKind& kind : frame_kinds()) {
        if (kind.name == "trace") {
            const RenderSettings caustics = sized(golden_frame_settings(scene, kind));
            add(caustics, truth_of(caustics), "trace depth 8, caustics (golden trace frame)");
        }
        if (kind.name == "look") {
            RenderSettings look = sized(golden_frame_settings(scene, kind));
            look.camera.samples_per_pixel = 16;
            const Image truth = truth_of(look);
            for (const int spp : {1, 4, 16}) {
                look.camera.samples_per_pixel = spp;
                add(look, truth, fmt::format("look frame, {} spp", spp));
            }
        }
    }
    return rows;
}

struct Config {
    std::string curve;      ///< trace, trace smooth, cast, cast+bisection, mesh
    std::string parameter;  ///< the cost parameter's value as shown
    TracerSettings tracer;
};

std::vector<Config> configs(const TracerSettings& base) {
    std::vector<Config> out;
    for (const int depth : {1, 2, 4, 8}) {
        TracerSettings t = base;
        t.method = SurfaceMethod::trace;
        t.normals = NormalMode::gradient;
        t.max_depth = depth;
        out.push_back({"trace", fmt::format("depth {}", depth), t});
    }
    {
        TracerSettings t = base;
        t.method = SurfaceMethod::trace;
        t.normals = NormalMode::smooth;
        t.max_depth = 8;
        out.push_back({"trace smooth", "depth 8", t});
    }
    for (const int bisection : {0, 4}) {
        for (const int inverse : {1, 2, 4, 8, 16}) {
            TracerSettings t = base;
            t.method = SurfaceMethod::cast;
            t.cast_step = 1.0 / inverse;
            t.cast_bisection = bisection;
            t.max_depth = 8;
            out.push_back({bisection ? "cast+bisection" : "cast",
                           inverse == 1 ? "step 1" : fmt::format("step 1/{}", inverse), t});
        }
    }
    for (const int refine : {1, 2, 4}) {
        TracerSettings t = base;
        t.method = SurfaceMethod::mesh;
        t.mesh_refine = refine;
        t.max_depth = 8;
        out.push_back({"mesh", fmt::format("refine {}", refine), t});
    }
    return out;
}

/// The frame's times and its errors against the reference frame (rendered with first hits).
Measured measure(const Scene& scene, const RenderSettings& settings, const Snapshot& snapshot,
                 const FrameResult& reference, int runs, FrameResult* kept = nullptr) {
    FrameResult frame = render_frame(scene, settings, snapshot, "", Precision::dual, {runs, true});
    const Measured m = measure_against(frame, reference, settings.volume.cell_size);
    if (kept) *kept = std::move(frame);
    return m;
}

int run_report(const ReportOptions& o, const GlobalOptions& g) {
    if (o.runs < 1 || o.runs > 100)
        throw InputError(fmt::format("--runs {}: must be 1 to 100", o.runs));
    if (o.size && (*o.size < 8 || *o.size > 4096))
        throw InputError(fmt::format("--size {}: must be 8 to 4096 pixels", *o.size));
    for (const std::string& b : o.backends) {
        if (std::find(report_backends.begin(), report_backends.end(), b) == report_backends.end())
            throw InputError(fmt::format(
                "--backends {}: expected a list of 'reference double', 'reference float', "
                "opencl, gl",
                b));
    }
    if (o.scene == "validation") {
        if (o.cells || o.size || !o.resolutions.empty()) {
            throw InputError(
                "report --scene validation: the simulation report sweeps --scales (no --cells, "
                "--size or --resolutions)");
        }
        SimulationReportOptions s;
        s.out = o.out;
        s.scales = o.scales;
        s.runs = o.runs;
        for (const std::string& b : o.backends)
            if (b != "gl") s.backends.push_back(b);
        if (o.backends == report_backends) s.backends.clear();  // the simulation's defaults
        return run_simulation_report(s, g);
    }
    if (!o.scales.empty())
        throw InputError("--scales: only for --scene validation (the simulation report)");
    const fs::path scene_file = fs::path(o.golden_dir) / o.scene / "scene.json";
    if (!fs::exists(scene_file)) {
        throw InputError(fmt::format("report: --scene {}: no {} (--golden-dir names the folder)",
                                     o.scene, scene_file.string()));
    }
    Scene scene = load_scene(scene_file);
    if (is_analytic_scene(scene)) {
        if (o.cells) {
            throw InputError(fmt::format(
                "--cells {}: {} is analytic (step 0); its report sweeps --resolutions instead",
                *o.cells, o.scene));
        }
        AnalyticReportOptions a;
        a.out = o.out;
        a.size = o.size;
        a.runs = o.runs;
        a.resolutions = o.resolutions;
        a.backends = o.backends;
        return run_analytic_report(scene, scene_file.parent_path() / "analytic", a, g);
    }
    if (!o.resolutions.empty()) {
        throw InputError(fmt::format(
            "--resolutions: only for an analytic scene (step 0); {} runs {} steps (use --cells)",
            o.scene, scene.steps));
    }
    if (o.cells) scene = rescale(scene, *o.cells);
    RenderSettings base = parse_render_settings(scene);
    base.caustics.enabled = false;
    base.camera.samples_per_pixel = 1;
    if (o.size) base.camera.width = base.camera.height = *o.size;
    base.full_pipeline = g.full_pipeline;
    if (g.verbose) fmt::print(stderr, "{}", describe(plan_render(base, true, g.full_pipeline)));
    const fs::path out(o.out);
    std::error_code ec;
    fs::create_directories(out, ec);
    if (ec) throw InputError(fmt::format("--out {}: cannot create ({})", o.out, ec.message()));

    std::vector<int> steps;
    for (const int fourteenth : {5, 7, 9})
        steps.push_back(int(std::lround(scene.steps * fourteenth / 14.0)));
    std::vector<Snapshot> snapshots;
    {
        lbm::SimulationOptions options;
        options.full_pipeline = g.full_pipeline;
        lbm::Simulation<double> simulation(scene, options);
        if (g.verbose) fmt::print(stderr, "simulation {}", describe(simulation.plan()));
        for (const int step : steps) {
            simulation.advance(step - int(simulation.steps_done()));
            snapshots.push_back(simulation.snapshot());
        }
    }
    const std::vector<Config> all = configs(base.tracer);
    std::string csv =
        "curve,parameter,method,step,prepare_ms,trace_ms,total_ms,rmse,over_0_05,"
        "first_hit_disagree,position_error,normal_error_deg\n";
    struct Row {
        const Config* config;
        Measured mean;
    };
    std::vector<Row> rows;
    for (const Config& c : all) rows.push_back({&c, {}});
    std::vector<PageStrip> strips;
    constexpr double strip_scale = 0.25;
    std::vector<BackendRow> backends;
    for (std::size_t f = 0; f < snapshots.size(); ++f) {
        RenderSettings reference_settings = base;
        reference_settings.tracer.method = SurfaceMethod::trace;
        reference_settings.tracer.max_depth = max_tracer_depth;
        const FrameResult reference =
            render_frame(scene, reference_settings, snapshots[f], "", Precision::dual, {1, true});
        if (f == 1) backends = compare_backends(scene, base, snapshots[f], reference, o, g);
        for (Row& row : rows) {
            RenderSettings settings = base;
            settings.tracer = row.config->tracer;
            // The middle frame's strips: one per curve at its costliest setting but trace's.
            const std::string& parameter = row.config->parameter;
            const bool strip = f == 1 && (parameter == "depth 8" || parameter == "step 1/4" ||
                                          parameter == "refine 1" || parameter == "refine 4");
            FrameResult frame;
            const Measured m =
                measure(scene, settings, snapshots[f], reference, o.runs, strip ? &frame : nullptr);
            csv += fmt::format(
                "{},{},{},{},{:.3f},{:.3f},{:.3f},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g}\n",
                row.config->curve, parameter, surface_method_name(settings.tracer.method), steps[f],
                m.prepare_ms, m.trace_ms, m.total_ms(), m.rmse, m.visible, m.disagree, m.position,
                m.normal_deg);
            row.mean.accumulate(m, 1.0 / double(snapshots.size()));
            if (strip) {
                const std::string label = row.config->curve + " " + parameter;
                strips.push_back(write_strip(
                    out, slug(fmt::format("step {} {}", steps[f], label)),
                    fmt::format("step {}: {}", steps[f], label), reference.image,
                    fmt::format("trace depth {} (reference)", max_tracer_depth), frame.image, label,
                    liquid_crop(reference, base.camera.width, base.camera.height, 4), strip_scale,
                    fmt::format("RMSE {:.4f}, {:.3f}% over 0.05, first hits {:.3f}% off, "
                                "normals {:.2f} deg",
                                m.rmse, 100 * m.visible, 100 * m.disagree, m.normal_deg)));
            }
            if (!g.quiet) {
                fmt::print(
                    "step {} {} {}: {:.1f} + {:.1f} ms, RMSE {:.4f}, first hits {:.3f}% "
                    "off, normals {:.2f} deg\n",
                    steps[f], row.config->curve, row.config->parameter, m.prepare_ms, m.trace_ms,
                    m.rmse, 100 * m.disagree, m.normal_deg);
            }
        }
    }
    std::string md = fmt::format(
        "Error against time for {} at {}x{}x{} cells, {}x{} pixels, 1 sample per pixel, caustics "
        "off; means over steps {}, {} and {}; times are medians of {} runs per frame on {} "
        "threads. Reference: trace, double, depth {}.\n\n",
        scene.name, scene.cells.x, scene.cells.y, scene.cells.z, base.camera.width,
        base.camera.height, steps[0], steps[1], steps[2], o.runs,
        g.threads > 0 ? std::to_string(g.threads) : std::string("all"), max_tracer_depth);
    PageTable table;
    table.caption = "means over the frames; position error in cells";
    table.header = {"curve", "parameter", "prepare ms",     "trace ms",       "total ms",
                    "RMSE",  "over 0.05", "first hits off", "position error", "normal error (deg)"};
    for (const Row& row : rows) {
        const Measured& m = row.mean;
        table.rows.push_back(
            {row.config->curve, row.config->parameter, fmt::format("{:.1f}", m.prepare_ms),
             fmt::format("{:.1f}", m.trace_ms), fmt::format("{:.1f}", m.total_ms()),
             fmt::format("{:.4f}", m.rmse), fmt::format("{:.3f}%", 100 * m.visible),
             fmt::format("{:.3f}%", 100 * m.disagree), fmt::format("{:.4f}", m.position),
             fmt::format("{:.2f}", m.normal_deg)});
    }
    md += markdown(table, false);
    PageTable backend_page = backend_table(
        fmt::format("Every backend at step {}, measured in this run (times: medians of {} runs; "
                    "setup is the reference's preparation or a GPU renderer's compile, upload "
                    "and photon map; against trace depth {} in double with the same caustics "
                    "and samples, the look frames against 16 samples)",
                    steps[1], o.runs, max_tracer_depth),
        backends);
    md += "\n" + markdown(backend_page);
    write_file_atomically(out / "report.csv", csv);
    write_file_atomically(out / "backends.csv",
                          backend_csv_header() + backend_csv(scene.name, backends));
    write_file_atomically(out / "report.md", md);
    const bool plotted = plot_report("plot_report.py", out / "report.csv",
                                     {out / "report.png", out / "report.svg"}, g.quiet) &&
                         plot_report("plot_backends.py", out / "backends.csv",
                                     {out / "backends.png", out / "backends.svg"}, g.quiet);
    ReportPage page;
    page.title = fmt::format("lbmtrace report: {}, error against run time", scene.name);
    page.paragraphs = {md.substr(0, md.find("\n"))};
    page.downloads = {
        {"report.csv", "report.csv"}, {"backends.csv", "backends.csv"}, {"report.md", "report.md"}};
    if (plotted) {
        page.plots.push_back({"report.png", "error against time per frame, one curve per method"});
        page.plots.push_back({"backends.png", "every backend: error against frame time"});
        page.downloads.push_back({"report.svg", "report.svg (the plot, vector)"});
        page.downloads.push_back({"backends.svg", "backends.svg"});
    }
    page.tables.push_back(std::move(table));
    page.tables.push_back(std::move(backend_page));
    page.strips.push_back(PageStrip{"difference scale", {write_scale(out, strip_scale)}, ""});
    for (PageStrip& strip : strips) page.strips.push_back(std::move(strip));
    write_page(out, page);
    if (!g.quiet) {
        fmt::print("{}\nreport: {} {} {} {}\n", md, (out / "report.csv").string(),
                   (out / "report.md").string(), plotted ? (out / "report.png").string() : "",
                   (out / "index.html").string());
    }
    return 0;
}

}  // namespace

void register_report(CLI::App& app, const GlobalOptions& global, CommandAction& action) {
    auto o = std::make_shared<ReportOptions>();
    CLI::App* sub = app.add_subcommand("report", "error against run time for every method");
    sub->add_option("--scene", o->scene,
                    "golden scene (default drop_splash; an analytic one such as sphere gets the "
                    "analytic report), or 'validation': the simulation's error against run time");
    sub->add_option("--out", o->out,
                    "output folder: report.csv, report.md, report.png and .svg, index.html")
        ->required();
    sub->add_option("--golden-dir", o->golden_dir, "where the golden scenes are (default golden)");
    sub->add_option("--cells", o->cells, "rescale the scene to N cells on its longest axis");
    sub->add_option("--size", o->size, "frame width and height in pixels (default the scene's)");
    sub->add_option("--runs", o->runs, "timed runs per frame, median taken (default 3)");
    sub->add_option("--resolutions", o->resolutions,
                    "analytic scenes: the volume resolutions to sweep, cells on the longest axis "
                    "(default: the first shape 16, 32, 64 and 128 cells across)")
        ->delimiter(',');
    sub->add_option("--scales", o->scales,
                    "--scene validation: resolution multiples of each case's base, "
                    "comma-separated (default 1,2,4,8)")
        ->delimiter(',');
    sub->add_option("--backends", o->backends,
                    "backends compared in the backends table, comma-separated (default: "
                    "'reference double,reference float,opencl,gl')")
        ->delimiter(',');
    sub->callback(
        [o, &global, &action] { action = [o, &global] { return run_report(*o, global); }; });
}

}  // namespace lbmtrace::cli
