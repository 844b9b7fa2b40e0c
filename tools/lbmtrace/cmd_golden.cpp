// lbmtrace golden --update | --check [SCENE...]: the golden frames of golden/<scene>/.
//
// Each golden scene is simulated in double to its golden steps; each step's snapshot is stored
// (volume_<step>.vdb) and rendered from the stored file, 256 x 256 as the scene says, in four
// kinds: trace (exact DDA, one sample at each pixel centre, with caustics), cast (step 1/4
// cell) and mesh (marching cubes on the grid), both one sample and without caustics, and look
// (trace, 4 stratified samples, with caustics), as EXR (linear, zip) with a PNG preview. Each
// frame is also rendered in float; the float-versus-double difference is the frame's noise
// floor, recorded in meta.json with the command, the settings and the check's tolerance.
//
// --check first simulates each stored volume again from the scene, in its stored precision, and
// requires every value to be identical (tools/lbmtrace/golden_volumes.h; the reference backend
// only). It then re-renders every frame meta.json lists from its stored volume in double and
// compares it with the stored EXR: RMSE within a tenth of the frame's noise floor (at least 1e-6),
// and at most 0.1% of pixels off by more than 0.05. Exit 0 when all pass, 1 when one fails, 2 when
// a file is missing or unreadable (then `--update` makes it).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "common/atomic_file.h"
#include "common/errors.h"
#include "common/image_compare.h"
#include "common/image_io.h"
#include "common/planner.h"
#include "common/render_settings.h"
#include "common/scene.h"
#include "common/timing.h"
#include "common/vdb_io.h"
#include "reference/lbm/simulation.h"
#include "tools/lbmtrace/commands.h"
#include "tools/lbmtrace/frame_render.h"
#include "tools/lbmtrace/golden_frames.h"
#include "tools/lbmtrace/golden_volumes.h"
#include "tools/lbmtrace/render_backend.h"
#include "tools/lbmtrace/render_input.h"
#include "tools/lbmtrace/report_measure.h"
#include "tools/lbmtrace/report_page.h"

#ifndef LBMTRACE_VERSION
#define LBMTRACE_VERSION "0.1.0"
#endif

namespace lbmtrace::cli {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

/// --check: RMSE within this fraction of the noise floor, and this floor on the tolerance.
constexpr double check_floor_fraction = 0.1;
constexpr double check_min_rmse = 1e-6;
constexpr double check_max_visible_fraction = 1e-3;
/// --check --backend opencl (issue 4): RMSE over the pixels within 0.05 of the golden, within a
/// margin times the frame's recorded float/double noise floor (noise_floor.rmse in meta.json),
/// and at most opencl_max_visible_fraction of pixels over 0.05. Margin 2 (for a float
/// implementation that rounds differently from the reference's float build), except for
/// frames with caustics (trace, look) whose floor holds no pixel over 0.05: margin 16. There
/// the floor is the reference's float rounding alone, and the port's own caustic map (traced
/// from the same seeds along float paths of its own) comes on top: measured on PoCL
/// 2026-12-16 2.1x to 12.4x the floor (12.4x on the sphere's look frame; dam_break's trace frame
/// 2.0e-6 against a floor of 3.9e-7, 5.1x). Every other frame's floor holds the reference's own
/// silhouette flips, which dominate it: measured 0.04x to 1.0x the floor (0.78x with caustics).
/// A floor under a float's rounding of values near 1 (2^-23) counts as that.
constexpr double opencl_floor_margin = 2.0;
constexpr double opencl_caustics_floor_margin = 16.0;
constexpr double float_rounding = 1.0 / (1 << 23);
/// Mesh frames on OpenCL: the reference's mesh is traced by Embree in float in both its
/// builds, so their float/double floor leaves out Embree's own decisions (which an independent
/// tracer makes differently: measured 0.24x to 1600x the floor). Leaving out the pixels whose
/// reference path meets the mesh at a grazing angle does not isolate them: on PoCL the pixels
/// that differ by more than 1e-5 meet it at every angle up to 45 degrees, and leaving out those
/// whose path grazes it within 5 degrees or hits anything again within 0.01 cells (self-hits)
/// leaves RMSE (of the largest channel difference) 1.1e-3 of 2.4e-3 on drop_splash mesh_500,
/// 1.6e-3 of 5.4e-3 on mesh_700, all 1.9e-4 on dam_break, 1.2e-4 of 1.6e-3 on gas_bubble, 6.5e-6
/// of 6.8e-6 on the sphere. So they are gated at 10x the RMSE (pixels within 0.05) measured on
/// PoCL, 2026-12-16, on the goldens made with the floor as the whole plane; `golden --update`
/// makes new frames, whose figures go here.
constexpr double mesh_measured_multiple = 10.0;
struct MeasuredMeshFrame {
    const char* scene;
    const char* file;
    double rmse;
};
constexpr MeasuredMeshFrame opencl_mesh_measured[] = {
    {"drop_splash", "mesh_500.exr", 2.67e-4}, {"drop_splash", "mesh_700.exr", 7.07e-4},
    {"dam_break", "mesh_600.exr", 1.08e-4},   {"gas_bubble", "mesh_600.exr", 1.99e-4},
    {"sphere", "mesh_0.exr", 6.43e-6},
};
const double* measured_mesh_rmse(const std::string& scene, const std::string& file) {
    for (const MeasuredMeshFrame& m : opencl_mesh_measured)
        if (scene == m.scene && file == m.file) return &m.rmse;
    return nullptr;
}

/// RMSE over the pixels whose largest channel difference is at most 0.05 (the others are
/// counted as visible differences).
double rmse_without_visible(const Image& a, const Image& b) {
    double sum = 0.0;
    std::int64_t values = 0;
    for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x) {
            double largest = 0.0, squares = 0.0;
            for (int c = 0; c < a.channels; ++c) {
                const double d = double(a.pixels[a.index(x, y, c)]) - b.pixels[b.index(x, y, c)];
                largest = std::max(largest, std::abs(d));
                squares += d * d;
            }
            if (largest > 0.05) continue;
            sum += squares;
            values += a.channels;
        }
    return values > 0 ? std::sqrt(sum / double(values)) : 0.0;
}
/// 10x the largest share measured on PoCL 2026-12-16 (0.041%, drop_splash cast_700; mesh_700
/// 0.063%); it was 0.5%.
constexpr double opencl_max_visible_fraction = 4e-3;

std::string frame_file(const FrameKind& kind, int step, const char* extension) {
    return fmt::format("{}_{}.{}", kind.name, step, extension);
}

std::string volume_file(int step) {
    return fmt::format("volume_{}.vdb", step);
}

struct GoldenOptions {
    bool update = false, check = false;
    std::vector<std::string> scenes;
    std::string dir = "golden";
    std::string backend = "reference";
    std::string device;
    std::string report;  ///< --check --report DIR: the page of every frame's figures
};

/// The --report page's difference images are white at this channel difference (the visible
/// threshold, 0.05, shows red).
constexpr double report_difference_scale = 0.1;

/// What --check --report collects: a table row per frame and, for a frame that fails, its strip.
struct CheckReport {
    fs::path dir;
    PageTable table;
    std::vector<PageStrip> strips;
};

/// The `count` pixels with the largest channel difference, largest first.
std::vector<std::pair<int, int>> worst_pixels(const Image& a, const Image& b, int count) {
    std::vector<std::pair<double, std::pair<int, int>>> all;
    for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x) {
            double d = 0;
            for (int c = 0; c < std::min(a.channels, 3); ++c)
                d = std::max(d, double(std::abs(a.pixels[std::size_t(a.index(x, y, c))] -
                                                b.pixels[std::size_t(b.index(x, y, c))])));
            all.push_back({std::isnan(d) ? 1e30 : d, {x, y}});
        }
    const std::size_t n = std::min(all.size(), std::size_t(count));
    std::partial_sort(all.begin(), all.begin() + std::ptrdiff_t(n), all.end(),
                      [](const auto& l, const auto& r) { return l.first > r.first; });
    std::vector<std::pair<int, int>> out;
    for (std::size_t i = 0; i < n; ++i) out.push_back(all[i].second);
    return out;
}

std::vector<GoldenScene> chosen_scenes(const GoldenOptions& o) {
    if (o.scenes.empty()) return golden_scenes();
    std::vector<GoldenScene> out;
    for (const std::string& name : o.scenes) {
        const auto it = std::find_if(golden_scenes().begin(), golden_scenes().end(),
                                     [&](const GoldenScene& s) { return s.name == name; });
        if (it == golden_scenes().end()) {
            std::string names;
            for (const GoldenScene& s : golden_scenes())
                names += (names.empty() ? "" : ", ") + s.name;
            throw InputError(
                fmt::format("golden: no golden scene '{}' (they are: {})", name, names));
        }
        out.push_back(*it);
    }
    return out;
}

json comparison_figures(const ImageComparison& c) {
    return {{"rmse", c.rms_error},
            {"max_error", c.max_error},
            {"visible_fraction", c.visible_fraction},
            {"mean_error", c.mean_error}};
}

int update_scene(const GoldenScene& golden, const fs::path& dir, const GlobalOptions& g) {
    const fs::path scene_file = dir / "scene.json";
    const Scene scene = load_scene(scene_file);
    json meta = {{"scene", golden.name},
                 {"command", fmt::format("lbmtrace golden --update {}", golden.name)},
                 {"lbmtrace_version", LBMTRACE_VERSION},
                 {"check",
                  {{"rmse", fmt::format("max({}, {} x noise_floor.rmse)", check_min_rmse,
                                        check_floor_fraction)},
                   {"visible", 0.05},
                   {"max_visible_fraction", check_max_visible_fraction}}},
                 {"volumes", json::array()},
                 {"frames", json::array()}};
    lbm::Simulation<double> simulation(scene);
    Stopwatch simulate;
    for (const int step : golden.steps) {
        simulation.advance(step - int(simulation.steps_done()));
        const fs::path volume = dir / volume_file(step);
        write_snapshot(volume, simulation.snapshot());
        meta["volumes"].push_back({{"file", volume_file(step)},
                                   {"step", step},
                                   {"precision", "double"},
                                   {"simulation_seconds", simulate.seconds()}});
        const Snapshot stored = read_snapshot(volume);
        for (const FrameKind& kind : frame_kinds()) {
            const RenderSettings settings = golden_frame_settings(scene, kind);
            if (g.verbose)
                fmt::print(stderr, "{} {}: {}", scene.name, kind.name,
                           describe(plan_render(settings, true, false)));
            const FrameResult d =
                render_frame(scene, settings, stored, volume.string(), Precision::dual);
            const FrameResult f =
                render_frame(scene, settings, stored, volume.string(), Precision::single);
            const ImageComparison floor = compare_images(d.image, f.image);
            write_image(dir / frame_file(kind, step, "exr"), d.image);
            write_image(dir / frame_file(kind, step, "png"), d.image);
            const double tolerance =
                std::max(check_min_rmse, check_floor_fraction * floor.rms_error);
            meta["frames"].push_back(
                {{"file", frame_file(kind, step, "exr")},
                 {"preview", frame_file(kind, step, "png")},
                 {"volume", volume_file(step)},
                 {"step", step},
                 {"kind", kind.name},
                 {"method", surface_method_name(settings.tracer.method)},
                 {"samples_per_pixel", settings.camera.samples_per_pixel},
                 {"caustics", settings.with_caustics()},
                 {"photons", settings.with_caustics() ? settings.caustics.photons : 0},
                 {"max_depth", settings.tracer.max_depth},
                 {"width", d.image.width},
                 {"height", d.image.height},
                 {"noise_floor", comparison_figures(floor)},
                 {"check_rmse", tolerance},
                 {"seconds",
                  {{"double", {{"prepare", d.prepare_seconds}, {"trace", d.trace_seconds}}},
                   {"float", {{"prepare", f.prepare_seconds}, {"trace", f.trace_seconds}}}}}});
            if (!g.quiet) {
                fmt::print(
                    "{} {}: double {:.0f} + {:.0f} ms; float noise floor RMSE {:.2e}, max "
                    "{:.3f}, {:.3f}% visible\n",
                    golden.name, frame_file(kind, step, "exr"), d.prepare_seconds * 1e3,
                    d.trace_seconds * 1e3, floor.rms_error, floor.max_error,
                    100 * floor.visible_fraction);
            }
        }
    }
    write_file_atomically(dir / "meta.json", meta.dump(2) + "\n");
    return 0;
}

json read_meta(const fs::path& file) {
    std::ifstream in(file);
    if (!in) {
        throw InputError(
            fmt::format("{}: no such file (make the goldens with `lbmtrace golden "
                        "--update`)",
                        file.string()));
    }
    try {
        return json::parse(in);
    } catch (const json::exception& e) {
        throw InputError(fmt::format("{}: not valid JSON ({})", file.string(), e.what()));
    }
}

/// Whether every frame of one scene passes; prints a line per frame.
bool check_scene(const GoldenScene& golden, const fs::path& dir, const GoldenOptions& o,
                 const GlobalOptions& g, CheckReport* report) {
    const Scene scene = load_scene(dir / "scene.json");
    const fs::path meta_file = dir / "meta.json";
    const json meta = read_meta(meta_file);
    if (g.verbose)
        fmt::print(stderr, "{}: simulation {}", scene.name,
                   describe(plan_run(scene, nullptr, true, false).simulation));
    // The stored volumes first: the frames below are rendered from them, so a change in the
    // simulation would otherwise never show.
    bool all = o.backend != "reference" ||
               check_golden_volumes(scene, dir, meta, meta_file.string(), g.quiet);
    std::map<std::string, Snapshot> volumes;
    try {
        for (const json& frame : meta.at("frames")) {
            const FrameKind& kind =
                frame_kind_named(frame.at("kind").get<std::string>(), meta_file);
            const std::string volume = frame.at("volume").get<std::string>();
            if (!volumes.count(volume)) volumes[volume] = read_snapshot(dir / volume);
            const RenderSettings settings = golden_frame_settings(scene, kind);
            if (g.verbose)
                fmt::print(stderr, "{} {}: {}", scene.name, kind.name,
                           describe(plan_render(settings, true, false)));
            // The GPU ports (OpenCL, GL) are gated alike: both are float implementations of
            // the same specification (gpu/trace_host.h), written apart from the reference.
            const bool opencl = o.backend != "reference";
            const std::string on = o.backend == "gl" ? " on GL" : " on OpenCL";
            Image image;
            double seconds = 0.0;
            std::string extra;
            if (opencl) {
                std::vector<float> values;
                if (settings.needs_liquid_tracing())
                    values = liquid_volume<float>(scene, settings, volumes[volume],
                                                  (dir / volume).string())
                                 .values();
                GpuFrame cl = render_gpu_frame(o.backend, settings, values, o.device);
                image = std::move(cl.image);
                seconds = cl.stats.seconds;
                extra = fmt::format(
                    " (setup {:.0f} ms: compile {:.0f} ms{}{})", cl.setup_seconds * 1e3,
                    cl.compile_seconds * 1e3,
                    cl.stats.caustics
                        ? fmt::format(", photons {:.0f} ms", cl.stats.photons.seconds * 1e3)
                        : std::string(),
                    cl.loop_iterations ? fmt::format("; at most {} loop iterations a SIMD "
                                                     "vector (its invocations' summed), "
                                                     "llvmpipe's limit 65535",
                                                     cl.loop_iterations)
                                       : std::string());
            } else {
                FrameResult now = render_frame(scene, settings, volumes[volume],
                                               (dir / volume).string(), Precision::dual);
                image = std::move(now.image);
                seconds = now.prepare_seconds + now.trace_seconds;
            }
            const fs::path file = dir / frame.at("file").get<std::string>();
            const Image stored = read_image(file);
            const double floor = frame.at("noise_floor").at("rmse").get<double>();
            const double max_visible =
                opencl ? opencl_max_visible_fraction : check_max_visible_fraction;
            CompareOptions options;  // the verdict: visible pixels only (RMSE is checked below)
            options.fail = 1.0;
            options.max_visible_fraction = max_visible;
            const ImageComparison c = compare_images(image, stored, options,
                                                     opencl ? o.backend : "render", file.string());
            // On OpenCL the RMSE is taken over the pixels that do not differ visibly: those are
            // silhouette flips (a near-tangent root decided the other way in float), bounded by
            // their count above, and one of them alone can carry a 256^2 frame's RMSE past 1e-3.
            // (The floor counts the reference's own flips, so for cast frames it is well above
            // the gated figure; see opencl_floor_margin.)
            const double gated_rmse = opencl ? rmse_without_visible(image, stored) : c.rms_error;
            const std::string name = frame.at("file").get<std::string>();
            double tolerance = frame.at("check_rmse").get<double>();
            std::string basis = fmt::format("float noise floor {:.2e}", floor);
            if (opencl && kind.method == SurfaceMethod::mesh) {
                const double* measured = measured_mesh_rmse(golden.name, name);
                tolerance = measured ? mesh_measured_multiple * *measured : 0.0;
                basis = measured ? fmt::format(
                                       "{:.0f}x the {:.2e} measured on PoCL; float noise "
                                       "floor {:.2e}",
                                       mesh_measured_multiple, *measured, floor)
                                 : std::string("no measured figure in opencl_mesh_measured");
            } else if (opencl) {
                const bool floor_flips =
                    frame.at("noise_floor").at("visible_fraction").get<double>() > 0.0;
                const double margin = kind.caustics && !floor_flips ? opencl_caustics_floor_margin
                                                                    : opencl_floor_margin;
                tolerance = margin * std::max(float_rounding, floor);
                basis = fmt::format("{:.0f}x the float noise floor {:.2e}", margin, floor);
            }
            const bool pass = c.passed() && gated_rmse <= tolerance;
            all = all && pass;
            if (report) {
                report->table.rows.push_back(
                    {fmt::format("{} {}", golden.name, name), o.backend,
                     fmt::format("{:.2e}", gated_rmse), fmt::format("{:.2e}", tolerance), basis,
                     fmt::format("{:.3f}%", 100 * c.visible_fraction),
                     fmt::format("{:.1f}%", 100 * max_visible),
                     fmt::format("{:.0f}", seconds * 1e3), pass ? "pass" : "FAIL"});
                report->table.failed.push_back(!pass);
            }
            if (report && !pass) {
                const auto worst = worst_pixels(image, stored, 5);
                const std::string stem =
                    slug(fmt::format("{} {} {}", golden.name, name, o.backend));
                const Image difference =
                    false_colour_difference(image, stored, report_difference_scale);
                const std::array<float, 3> green{0.1f, 1.0f, 0.2f};
                const std::string files[3] = {stem + "_golden.png", stem + "_new.png",
                                              stem + "_difference.png"};
                write_image(report->dir / files[0], stored);
                write_image(report->dir / files[1], mark_pixels(image, worst, 4, green));
                write_image(report->dir / files[2], mark_pixels(difference, worst, 4, green));
                const fs::path volume_path = fs::absolute(dir / volume);
                std::string command = fmt::format(
                    "lbmtrace ray {} --volume {} --pixel {},{} --backend {}",
                    fs::absolute(dir / "scene.json").string(), volume_path.string(),
                    worst.empty() ? 0 : worst[0].first, worst.empty() ? 0 : worst[0].second,
                    o.backend == "gl" ? "all" : "both");
                if (kind.method != SurfaceMethod::trace)
                    command += fmt::format("   (ray follows trace; this frame's method is {})",
                                           surface_method_name(kind.method));
                std::string pixels;
                for (const auto& [x, y] : worst)
                    pixels += fmt::format("{}({}, {})", pixels.empty() ? "" : ", ", x, y);
                report->strips.push_back(PageStrip{
                    fmt::format("FAIL: {} {}{}", golden.name, name, opencl ? on : ""),
                    {{files[0], "golden " + name},
                     {files[1], fmt::format("new ({}), worst pixels marked", o.backend)},
                     {files[2],
                      fmt::format("|difference|, white at {} (scale.png), worst pixels marked",
                                  report_difference_scale)}},
                    fmt::format("RMSE {:.2e} (tolerance {:.2e}), {:.3f}% of pixels over 0.05 "
                                "(at most {:.1f}%); worst pixels {}. The worst pixel's ray, "
                                "event by event: {}",
                                gated_rmse, tolerance, 100 * c.visible_fraction, 100 * max_visible,
                                pixels, command)});
            }
            if (!g.quiet || !pass) {
                fmt::print(
                    "{} {}{}: RMSE {:.2e}{} (tolerance {:.2e}: {}), {:.3f}% of pixels over 0.05 "
                    "(at most {:.1f}%), {:.0f} ms{}: {}\n",
                    golden.name, name, opencl ? on : "", gated_rmse,
                    opencl ? fmt::format(" without the pixels over 0.05 ({:.2e} with them)",
                                         c.rms_error)
                           : std::string(),
                    tolerance, basis, 100 * c.visible_fraction, 100 * max_visible, seconds * 1e3,
                    extra, pass ? "pass" : "FAIL");
            }
        }
    } catch (const json::exception& e) {
        throw InputError(fmt::format("{}: {}", meta_file.string(), e.what()));
    }
    return all;
}

int run_golden(const GoldenOptions& o, const GlobalOptions& g) {
    if (o.update == o.check) throw InputError("golden: give exactly one of --update and --check");
    check_render_backend(o.backend, "", o.device);
    if (o.update && o.backend != "reference")
        throw InputError(
            "golden --update: the goldens are the reference's (no --backend opencl or gl)");
    const std::vector<GoldenScene> scenes = chosen_scenes(o);
    if (!o.report.empty() && !o.check) throw InputError("golden: --report DIR only with --check");
    std::optional<CheckReport> report;
    if (!o.report.empty()) {
        report.emplace();
        report->dir = o.report;
        std::error_code ec;
        fs::create_directories(report->dir, ec);
        if (ec)
            throw InputError(
                fmt::format("--report {}: cannot create ({})", o.report, ec.message()));
        report->table.caption = "every frame against its gate";
        report->table.header = {"frame",     "backend", "RMSE", "tolerance", "basis",
                                "over 0.05", "allowed", "ms",   "verdict"};
    }
    bool all = true;
    Stopwatch total;
    for (const GoldenScene& scene : scenes) {
        const fs::path dir = fs::path(o.dir) / scene.name;
        if (!fs::is_directory(dir)) {
            throw InputError(
                fmt::format("golden: {} is not a folder (--dir names the golden/ "
                            "folder)",
                            dir.string()));
        }
        if (o.update) {
            update_scene(scene, dir, g);
        } else {
            all = check_scene(scene, dir, o, g, report ? &*report : nullptr) && all;
        }
    }
    if (report) {
        ReportPage page;
        page.title = fmt::format("lbmtrace golden --check{}: {}",
                                 o.backend == "reference" ? "" : " --backend " + o.backend,
                                 all ? "all frames pass" : "FAILED");
        std::size_t failed = 0;
        for (const bool f : report->table.failed) failed += f;
        page.paragraphs = {fmt::format(
            "{} frames of {} scenes checked, {} failed. A failed frame's strip below shows the "
            "golden frame, the new one and their difference, the five worst pixels marked, and "
            "the command that prints the worst pixel's ray event by event on both backends.",
            report->table.rows.size(), scenes.size(), failed)};
        page.tables.push_back(std::move(report->table));
        if (!report->strips.empty())
            page.strips.push_back(PageStrip{
                "difference scale", {write_scale(report->dir, report_difference_scale)}, ""});
        for (PageStrip& strip : report->strips) page.strips.push_back(std::move(strip));
        write_page(report->dir, page);
    }
    if (o.check && !all && report) {
        fmt::print(
            "golden --check: FAILED; open {} (every frame against its gate, and golden | "
            "new | difference for each failure)\n",
            (report->dir / "index.html").string());
    }
    if (o.check) {
        fmt::print(
            "golden --check: {} scenes in {:.1f} s: {}\n", scenes.size(), total.seconds(),
            all ? (o.backend == "reference" ? "all volumes and frames pass" : "all frames pass")
                : "FAILED");
    }
    return all ? 0 : 1;
}

}  // namespace

void register_golden(CLI::App& app, const GlobalOptions& global, CommandAction& action) {
    auto o = std::make_shared<GoldenOptions>();
    CLI::App* sub = app.add_subcommand("golden", "update or check the golden frames");
    sub->add_flag("--update", o->update, "simulate, store the volumes, render every golden frame");
    sub->add_flag("--check", o->check,
                  "re-simulate every stored volume (reference backend) and re-render every "
                  "golden frame, and compare (exit 1 on failure)");
    sub->add_option("scenes", o->scenes, "golden scenes (default: all)");
    sub->add_option("--dir", o->dir, "the golden folder (default: golden)");
    sub->add_option("--backend", o->backend,
                    "--check with opencl or gl: compare the GPU renderer's frames (RMSE within 2x "
                    "the frame's noise floor, 16x with caustics and no flips in the floor, mesh "
                    "10x measured on PoCL; 0.4% of pixels over 0.05)")
        ->check(CLI::IsMember({"reference", "opencl", "gl"}));
    sub->add_option("--device", o->device,
                    "opencl: device index or name substring; gl: EGL device index or "
                    "'surfaceless'");
    sub->add_option("--report", o->report,
                    "--check: write DIR/index.html, every frame's figures against its gate and "
                    "golden | new | difference for each failure");
    sub->callback(
        [o, &global, &action] { action = [o, &global] { return run_golden(*o, global); }; });
}

}  // namespace lbmtrace::cli
