// The analytic report. For the scene and each companion scene (all at step 0, one domain):
//
// - truth: the `analytic` method, the scene's shapes traced exactly in double, with the scene's
//   camera, shading and depth (caustics off, 1 sample per pixel, as the simulated report);
// - representation error: `trace` on the sampled initial fill against the truth, the volume
//   rescaled to each resolution (the world kept: the cell size shrinks as the cells grow), for
//   each fill ramp (1, 3, 5 cells) and normal definition (gradient, smooth);
// - method error: cast, cast + 4 bisections and mesh (refine 1, 2, 4) on the scene's own volume,
//   each against the truth and against trace on the same volume.
//
// Every point is (time, error): the whole frame (prepare + trace, median of --runs runs) and
// RMSE, the share of pixels over 0.05, first hits that disagree, the mean first-hit position
// error (world units of one cell of the scene file's grid) and the mean normal error (degrees).
#include "tools/lbmtrace/report_analytic.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>

#include <fmt/format.h>

#include "common/atomic_file.h"
#include "common/errors.h"
#include "common/render_settings.h"
#include "tools/lbmtrace/frame_render.h"
#include "tools/lbmtrace/render_input.h"
#include "tools/lbmtrace/report_measure.h"
#include "tools/lbmtrace/report_page.h"

namespace lbmtrace::cli {

namespace {

namespace fs = std::filesystem;

/// The smallest extent of the scene's first liquid shape, in its cells.
double span(const Scene& scene) {
    const glm::dvec3 e = scene.liquid.front().bounds_max() - scene.liquid.front().bounds_min();
    return std::min({e.x, e.y, e.z});
}

int longest(const Scene& scene) {
    return std::max({scene.cells.x, scene.cells.y, scene.cells.z});
}

/// `scene` at `cells` on its longest axis with every shape's ramp `ramp` (0: kept), and its
/// render settings with the world kept: the same camera, board and light at any resolution.
struct Resampled {
    Scene scene;
    RenderSettings settings;
};
Resampled resample(const Scene& scene, const RenderSettings& base, int cells, double ramp) {
    Resampled r;
    r.scene = cells == longest(scene) ? scene : rescale(scene, cells);
    for (int a = 0; a < 3; ++a) {
        if (std::int64_t(r.scene.cells[a]) * longest(scene) !=
            std::int64_t(scene.cells[a]) * cells) {
            throw InputError(fmt::format(
                "report: {}: {} cells does not rescale every axis of {}x{}x{} alike; give "
                "--resolutions that divide the domain evenly",
                scene.name, cells, scene.cells.x, scene.cells.y, scene.cells.z));
        }
    }
    if (ramp > 0) {
        for (auto* shapes : {&r.scene.liquid, &r.scene.gas})
            for (Shape& s : *shapes) s.ramp = ramp;
    }
    r.settings = base;
    r.settings.volume.cells = r.scene.cells;
    r.settings.volume.cell_size = base.volume.cell_size * double(longest(scene)) / cells;
    r.settings.liquid_shapes = r.scene.liquid;
    r.settings.gas_shapes = r.scene.gas;
    return r;
}

struct Point {
    std::string scene, curve, parameter;
    int cells = 0;
    double across = 0, ramp = 0;
    std::string normals, truth;
    Measured m;
};

std::string csv_row(const Point& p) {
    return fmt::format(
        "{},{},{},{},{:.4g},{:.4g},{},{},{:.3f},{:.3f},{:.3f},{:.6g},{:.6g},{:.6g},"
        "{:.6g},{:.6g}\n",
        p.scene, p.curve, p.parameter, p.cells, p.across, p.ramp, p.normals, p.truth,
        p.m.prepare_ms, p.m.trace_ms, p.m.total_ms(), p.m.rmse, p.m.visible, p.m.disagree,
        p.m.position, p.m.normal_deg);
}

std::vector<std::string> table_row(const Point& p) {
    return {p.curve,
            p.parameter,
            std::to_string(p.cells),
            fmt::format("{:.1f}", p.across),
            p.truth,
            fmt::format("{:.1f}", p.m.total_ms()),
            fmt::format("{:.4f}", p.m.rmse),
            fmt::format("{:.3f}%", 100 * p.m.visible),
            fmt::format("{:.3f}%", 100 * p.m.disagree),
            fmt::format("{:.4f}", p.m.position),
            fmt::format("{:.2f}", p.m.normal_deg)};
}

const std::vector<std::string> table_header = {
    "curve", "parameter", "cells",          "across",         "against",           "total ms",
    "RMSE",  "over 0.05", "first hits off", "position error", "normal error (deg)"};

}  // namespace

bool is_analytic_scene(const Scene& scene) {
    return scene.steps == 0 && !scene.liquid.empty() && scene.obstacles.empty();
}

int run_analytic_report(const Scene& main_scene, const fs::path& analytic_dir,
                        const AnalyticReportOptions& o, const GlobalOptions& g) {
    std::vector<Scene> scenes{main_scene};
    if (fs::is_directory(analytic_dir)) {
        std::vector<fs::path> files;
        for (const auto& entry : fs::directory_iterator(analytic_dir))
            if (entry.path().extension() == ".json") files.push_back(entry.path());
        std::sort(files.begin(), files.end());
        for (const fs::path& file : files) {
            Scene s = load_scene(file);
            if (!is_analytic_scene(s) || s.cells != main_scene.cells) {
                throw InputError(fmt::format(
                    "{}: an analytic companion of {} must be at step 0 (steps {}), have liquid "
                    "shapes and no obstacles, and its domain {}x{}x{} must be {}x{}x{}",
                    file.string(), main_scene.name, s.steps, s.cells.x, s.cells.y, s.cells.z,
                    main_scene.cells.x, main_scene.cells.y, main_scene.cells.z));
            }
            scenes.push_back(std::move(s));
        }
    }
    std::vector<int> resolutions = o.resolutions;
    if (resolutions.empty()) {
        // The main scene's first shape 16, 32, 64 and 128 cells across.
        for (const int across : {16, 32, 64, 128})
            resolutions.push_back(
                int(std::lround(longest(main_scene) * double(across) / span(main_scene))));
    }
    for (const int r : resolutions) {
        if (r < 4 || r > 1024)
            throw InputError(fmt::format("--resolutions {}: each must be 4 to 1024 cells", r));
    }
    const fs::path out = o.out;
    std::error_code ec;
    fs::create_directories(out, ec);
    if (ec)
        throw InputError(fmt::format("--out {}: cannot create ({})", out.string(), ec.message()));

    std::string csv =
        "scene,curve,parameter,cells,across,ramp,normals,against,prepare_ms,trace_ms,total_ms,"
        "rmse,over_0_05,first_hit_disagree,position_error,normal_error_deg\n";
    ReportPage page;
    page.title = fmt::format("lbmtrace report: {} against its analytic truth", main_scene.name);
    std::string md;
    constexpr double strip_scale = 0.25;
    std::vector<BackendRow> backends;
    const auto say = [&](const Point& p) {
        csv += csv_row(p);
        if (!g.quiet) {
            fmt::print(
                "{} {} {} ({} cells, {:.1f} across) against {}: {:.1f} ms, RMSE {:.4f}, "
                "{:.3f}% over 0.05, position {:.4f}, normals {:.2f} deg\n",
                p.scene, p.curve, p.parameter, p.cells, p.across, p.truth, p.m.total_ms(), p.m.rmse,
                100 * p.m.visible, p.m.position, p.m.normal_deg);
        }
    };
    for (const Scene& scene : scenes) {
        RenderSettings base = parse_render_settings(scene);
        base.caustics.enabled = false;
        base.camera.samples_per_pixel = 1;
        if (o.size) base.camera.width = base.camera.height = *o.size;
        base.full_pipeline = g.full_pipeline;
        const double unit = base.volume.cell_size;  // one cell of the scene file's grid
        const double across0 = span(scene);
        const Snapshot own = initial_fill_snapshot(scene);
        RenderSettings analytic = base;
        analytic.tracer.method = SurfaceMethod::analytic;
        const FrameResult truth =
            render_frame(scene, analytic, own, scene.name, Precision::dual, {o.runs, true});
        const CropBox box = liquid_crop(truth, base.camera.width, base.camera.height, 6);
        std::vector<Point> points;
        std::vector<PageStrip> strips;
        Point a{scene.name,    "analytic", "exact",
                scene.cells.x, across0,    0,
                "exact",       "analytic", measure_against(truth, truth, unit)};
        points.push_back(a);
        say(a);
        // Representation error.
        for (const double ramp : {1.0, 3.0, 5.0}) {
            // Each resolution's volume once per ramp; both normal definitions trace it.
            std::vector<Resampled> volumes;
            std::vector<Snapshot> fills;
            for (const int cells : resolutions) {
                volumes.push_back(resample(scene, base, cells, ramp));
                fills.push_back(initial_fill_snapshot(volumes.back().scene));
            }
            for (const NormalMode normals : {NormalMode::gradient, NormalMode::smooth}) {
                for (std::size_t k = 0; k < resolutions.size(); ++k) {
                    const int cells = resolutions[k];
                    Resampled& r = volumes[k];
                    r.settings.tracer.method = SurfaceMethod::trace;
                    r.settings.tracer.normals = normals;
                    const FrameResult frame = render_frame(
                        r.scene, r.settings, fills[k], scene.name, Precision::dual, {o.runs, true});
                    Point p{scene.name,
                            fmt::format("trace ramp {} {}", ramp, normal_mode_name(normals)),
                            fmt::format("{} cells", cells),
                            cells,
                            across0 * cells / longest(scene),
                            ramp,
                            normal_mode_name(normals),
                            "analytic",
                            measure_against(frame, truth, unit)};
                    points.push_back(p);
                    say(p);
                    if (ramp == 3 && normals == NormalMode::gradient &&
                        (cells == resolutions.front() || cells == resolutions.back())) {
                        strips.push_back(write_strip(
                            out, slug(scene.name + " " + p.curve + " " + p.parameter),
                            fmt::format("{}: {} at {} cells ({:.1f} across)", scene.name, p.curve,
                                        cells, p.across),
                            truth.image, "analytic", frame.image, p.curve, box, strip_scale,
                            fmt::format("RMSE {:.4f}, {:.3f}% over 0.05, normals {:.2f} deg",
                                        p.m.rmse, 100 * p.m.visible, p.m.normal_deg)));
                    }
                }
            }
        }
        // Method error on the scene's own volume, against the truth and against trace.
        RenderSettings own_trace = base;
        own_trace.tracer.method = SurfaceMethod::trace;
        const FrameResult trace =
            render_frame(scene, own_trace, own, scene.name, Precision::dual, {o.runs, true});
        struct Method {
            std::string curve, parameter;
            TracerSettings tracer;
        };
        std::vector<Method> methods;
        methods.push_back({"trace", "own volume", own_trace.tracer});
        for (const int bisection : {0, 4}) {
            for (const int inverse : {1, 4, 16}) {
                if (bisection && inverse == 16) continue;
                TracerSettings t = base.tracer;
                t.method = SurfaceMethod::cast;
                t.cast_step = 1.0 / inverse;
                t.cast_bisection = bisection;
                methods.push_back({bisection ? "cast+bisection" : "cast",
                                   inverse == 1 ? "step 1" : fmt::format("step 1/{}", inverse), t});
            }
        }
        for (const int refine : {1, 2, 4}) {
            TracerSettings t = base.tracer;
            t.method = SurfaceMethod::mesh;
            t.mesh_refine = refine;
            methods.push_back({"mesh", fmt::format("refine {}", refine), t});
        }
        for (const Method& method : methods) {
            RenderSettings settings = base;
            settings.tracer = method.tracer;
            const FrameResult frame = method.curve == "trace"
                                          ? trace
                                          : render_frame(scene, settings, own, scene.name,
                                                         Precision::dual, {o.runs, true});
            Measured against_truth;
            for (const FrameResult* against : {&truth, &trace}) {
                if (against == &trace && method.curve == "trace") continue;
                Point p{scene.name,
                        method.curve,
                        method.parameter,
                        scene.cells.x,
                        across0,
                        scene.liquid.front().ramp,
                        normal_mode_name(base.tracer.normals),
                        against == &truth ? "analytic" : "trace",
                        measure_against(frame, *against, unit)};
                if (against == &truth) against_truth = p.m;
                points.push_back(p);
                say(p);
            }
            if (method.parameter == "step 1/4" || method.curve == "mesh") {
                const std::string label = method.curve + " " + method.parameter;
                strips.push_back(write_strip(
                    out, slug(scene.name + " " + label), fmt::format("{}: {}", scene.name, label),
                    truth.image, "analytic", frame.image, label, box, strip_scale,
                    fmt::format("RMSE {:.4f}, {:.3f}% over 0.05, normals {:.2f} deg",
                                against_truth.rmse, 100 * against_truth.visible,
                                against_truth.normal_deg)));
            }
        }
        if (&scene == &scenes.front()) {
            // Every backend on the same axes: the default methods on the scene's own volume.
            for (const Method& method : methods) {
                if (method.parameter != "own volume" && method.parameter != "step 1/4" &&
                    method.parameter != "refine 1")
                    continue;
                RenderSettings settings = base;
                settings.tracer = method.tracer;
                for (BackendRow& r : backend_rows(scene, settings, own, truth.image,
                                                  method.curve + " " + method.parameter, o.backends,
                                                  o.runs, g.threads))
                    backends.push_back(std::move(r));
            }
            // The paper's 2.5D approximation, the GL port's only, on the same axes.
            RenderSettings viewspace = base;
            viewspace.tracer.method = SurfaceMethod::viewspace;
            viewspace.camera.samples_per_pixel = 1;
            for (BackendRow& r : backend_rows(scene, viewspace, own, truth.image,
                                              "viewspace (GL only)", o.backends, o.runs, g.threads))
                backends.push_back(std::move(r));
        }
        PageTable table;
        table.caption = fmt::format(
            "{}: {}x{}x{} cells, first shape {:.1f} cells across; {}x{} pixels, depth {}; "
            "position error in cells of the {}-cell grid",
            scene.name, scene.cells.x, scene.cells.y, scene.cells.z, across0, base.camera.width,
            base.camera.height, base.tracer.max_depth, longest(scene));
        table.header = table_header;
        for (const Point& p : points) table.rows.push_back(table_row(p));
        md += fmt::format("### {}\n\n", scene.name) + markdown(table);
        page.tables.push_back(std::move(table));
        for (PageStrip& s : strips) page.strips.push_back(std::move(s));
    }
    const std::string intro = fmt::format(
        "Error against run time against independent truth: the analytic method renders the "
        "scenes' shapes themselves (exact intersections and normals in double) with the same "
        "camera, shading and depth as every other method. Representation error: trace on the "
        "sampled initial fill against it, over the volume's resolution (the world kept), the "
        "fill ramp and the normal definition. Method error: cast, cast+bisection and mesh on "
        "the scene's own volume against the analytic truth and against trace. Times are "
        "medians of {} runs on {} threads, the whole frame (prepare + trace); 1 sample per "
        "pixel, caustics off.",
        o.runs, g.threads > 0 ? std::to_string(g.threads) : std::string("all"));
    PageTable backend_page = backend_table(
        fmt::format("{}: every backend on the scene's own volume against the analytic truth, "
                    "measured in this run (times: medians of {} runs; setup is the reference's "
                    "preparation or a GPU renderer's compile and upload)",
                    main_scene.name, o.runs),
        backends);
    md = fmt::format("# {}\n\n{}\n\n", page.title, intro) + md + markdown(backend_page);
    page.tables.push_back(std::move(backend_page));
    write_file_atomically(out / "report.csv", csv);
    write_file_atomically(out / "backends.csv",
                          backend_csv_header() + backend_csv(main_scene.name, backends));
    write_file_atomically(out / "report.md", md);
    const bool plotted = plot_report("plot_analytic_report.py", out / "report.csv",
                                     {out / "report.png", out / "report.svg"}, g.quiet) &&
                         plot_report("plot_backends.py", out / "backends.csv",
                                     {out / "backends.png", out / "backends.svg"}, g.quiet);
    page.paragraphs = {intro};
    page.downloads = {
        {"report.csv", "report.csv"}, {"backends.csv", "backends.csv"}, {"report.md", "report.md"}};
    if (plotted) {
        page.plots.push_back({"report.png", "error against time and against resolution"});
        page.plots.push_back({"backends.png", "every backend: error against frame time"});
        page.downloads.push_back({"report.svg", "report.svg (the plot, vector)"});
        page.downloads.push_back({"backends.svg", "backends.svg"});
    }
    page.strips.insert(page.strips.begin(),
                       PageStrip{"difference scale", {write_scale(out, strip_scale)}, ""});
    write_page(out, page);
    if (!g.quiet) fmt::print("report: {}\n", (out / "index.html").string());
    return 0;
}

}  // namespace lbmtrace::cli
