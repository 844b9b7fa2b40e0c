// lbmtrace ray: one pixel sample's path through the CPU reference tracer, step by step
// (Tracer<T>::record, the renderer's own recursion with a recording sink): each dual cell with its
// t range and corner values, roots, hits, normals, Fresnel terms, reflected and refracted rays,
// floor hits, the throughput and the radiance. Readable by a person; --json prints one ray_log.h
// event per line.
#include <cstdio>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

#include "common/errors.h"
#include "common/memory_estimate.h"
#include "common/planner.h"
#include "common/ray_log.h"
#include "common/render_settings.h"
#include "common/scene.h"
#include "common/vdb_io.h"
#include "reference/render/tracer.h"
#include "tools/lbmtrace/commands.h"
#include "tools/lbmtrace/render_backend.h"
#include "tools/lbmtrace/render_input.h"

namespace lbmtrace::cli {

namespace {

struct RayOptions {
    std::string scene;
    std::string volume;
    std::optional<int> step;
    std::string pixel;
    int sample = 0;
    std::optional<int> depth;
    bool json = false;
    std::string precision;  ///< the reference's; empty: double
    std::string backend = "reference";
    std::string device;
    std::string max_memory;
    std::size_t max_events = 0;  ///< the reference's log capacity (from the memory limit)
};

/// "X,Y" as two integers; InputError otherwise.
std::pair<int, int> parse_pixel(const std::string& text) {
    const std::size_t comma = text.find(',');
    const auto bad = [&] {
        return InputError(
            fmt::format("--pixel {}: must be X,Y (two integers, 0,0 the top-left pixel)", text));
    };
    if (comma == std::string::npos) throw bad();
    const auto integer = [&](const std::string& part) {
        std::size_t used = 0;
        int value = 0;
        try {
            value = std::stoi(part, &used);
        } catch (const std::exception&) {
            throw bad();
        }
        if (used != part.size()) throw bad();
        return value;
    };
    return {integer(text.substr(0, comma)), integer(text.substr(comma + 1))};
}

/// The sample's path through the reference tracer, from `snapshot`'s fill levels (null: the
/// liquid is not traced).
template <class T>
RayRecording record_reference(const Scene& scene, const RenderSettings& settings,
                              const Snapshot* snapshot, const RayOptions& o, int px, int py) {
    std::optional<render::Volume<T>> volume;
    if (snapshot) volume.emplace(liquid_volume<T>(scene, settings, *snapshot, o.volume));
    const render::Tracer<T> tracer(settings, std::move(volume));
    return tracer.record(px, py, o.sample, o.max_events);
}

/// The sample's path through the OpenCL (`gl` false) or GL tracer.
RayRecording record_gpu(const Scene& scene, const RenderSettings& settings,
                        const Snapshot* snapshot, const RayOptions& o, int px, int py, bool gl) {
    std::vector<float> values;
    if (snapshot) values = liquid_volume<float>(scene, settings, *snapshot, o.volume).values();
    return gl ? record_gl_ray(settings, values, o.device, px, py, o.sample)
              : record_opencl_ray(settings, values, o.device, px, py, o.sample);
}

void print_radiance(const char* who, const RayRecording& r) {
    fmt::print("{}sample radiance ({:.9g}, {:.9g}, {:.9g}) from {} events\n", who, r.radiance.x,
               r.radiance.y, r.radiance.z, r.events.size());
}

/// Two logs side by side (`left_name` and `right_name` say whose), up to and including the first
/// event where they part.
int print_both(const RayRecording& reference, const RayRecording& opencl, const RayLogComparison& c,
               double tolerance, const std::string& left_name = "reference",
               const std::string& right_name = "opencl") {
    const auto line = [](const std::vector<RayEvent>& events, std::size_t k) {
        return k < events.size() ? format_ray_event(events[k]) : std::string("(end of log)");
    };
    std::size_t i = 0, j = 0;
    fmt::print("{:<96} | {}\n", left_name, right_name);
    const std::size_t stop_i = c.agree ? reference.events.size() : c.first;
    const std::size_t stop_j = c.agree ? opencl.events.size() : c.second;
    while (i < stop_i || j < stop_j) {
        // Notes and skipped dual cells show on their side alone.
        const bool left = i < stop_i, right = j < stop_j;
        const RayEvent* a = left ? &reference.events[i] : nullptr;
        const RayEvent* b = right ? &opencl.events[j] : nullptr;
        if (a && b && a->kind == b->kind) {
            fmt::print("{:<96} | {}\n", line(reference.events, i++), line(opencl.events, j++));
        } else if (a &&
                   (!b || a->kind == RayEventKind::note || a->kind == RayEventKind::dual_cell)) {
            fmt::print("{:<96} |\n", line(reference.events, i++));
        } else {
            fmt::print("{:<96} | {}\n", "", line(opencl.events, j++));
        }
    }
    print_radiance(fmt::format("{:<11}", left_name + ":").c_str(), reference);
    print_radiance(fmt::format("{:<11}", right_name + ":").c_str(), opencl);
    if (c.agree) {
        fmt::print(
            "agree: {} events alike (kinds, levels, dual cells, roots, hits; t within {:.3g}, "
            "largest difference {:.3g}); {} trailing dual cells without a root skipped\n",
            c.matched, tolerance, c.max_t_difference, c.skipped);
        return 0;
    }
    fmt::print("PART at {} event {} / {} event {}: {}\n", left_name, c.first, right_name, c.second,
               c.reason);
    fmt::print("  {:<10} {}\n  {:<10} {}\n", left_name + ":", line(reference.events, c.first),
               right_name + ":", line(opencl.events, c.second));
    fmt::print("(the {} events before agree; t within {:.3g})\n", c.matched, tolerance);
    return 1;
}

/// The three tracers' logs compared pair by pair: a line per pair, then the pair that parts
/// first (the earliest event on its first side) side by side; 0 when all three agree.
int print_all(const RayRecording& reference, const RayRecording& opencl, const RayRecording& gl,
              double tolerance) {
    struct Pair {
        const char *left_name, *right_name;
        const RayRecording *left, *right;
        RayLogComparison c;
    };
    Pair pairs[] = {{"reference", "opencl", &reference, &opencl, {}},
                    {"reference", "gl", &reference, &gl, {}},
                    {"opencl", "gl", &opencl, &gl, {}}};
    const Pair* first = nullptr;
    for (Pair& p : pairs) {
        p.c = compare_ray_logs(p.left->events, p.right->events, tolerance);
        fmt::print("{} | {}: {}\n", p.left_name, p.right_name,
                   p.c.agree ? fmt::format("agree ({} events alike, largest t difference {:.3g})",
                                           p.c.matched, p.c.max_t_difference)
                             : fmt::format("PART at events {} / {}: {}", p.c.first, p.c.second,
                                           p.c.reason));
        if (!p.c.agree && (!first || p.c.first < first->c.first)) first = &p;
    }
    if (!first) {
        print_radiance("reference: ", reference);
        print_radiance("opencl:    ", opencl);
        print_radiance("gl:        ", gl);
        return 0;
    }
    return print_both(*first->left, *first->right, first->c, tolerance, first->left_name,
                      first->right_name);
}

int trace_ray(const Scene& scene, const RenderSettings& settings, const RayOptions& o, int px,
              int py) {
    // Read (or simulated) once, whichever tracers record the sample.
    std::optional<Snapshot> snapshot;
    if (settings.needs_liquid_tracing())
        snapshot = fill_snapshot(scene, o.volume, o.step, settings.full_pipeline);
    const Snapshot* fill = snapshot ? &*snapshot : nullptr;
    const auto reference = [&] {
        return o.precision == "float" ? record_reference<float>(scene, settings, fill, o, px, py)
                                      : record_reference<double>(scene, settings, fill, o, px, py);
    };
    if (o.backend == "both" || o.backend == "all") {
        const bool all = o.backend == "all";
        const RayRecording ref = reference();
        const RayRecording cl = record_gpu(scene, settings, fill, o, px, py, false);
        std::optional<RayRecording> gl;
        if (all) gl = record_gpu(scene, settings, fill, o, px, py, true);
        const double tolerance = ray_log_t_tolerance_cells * settings.volume.cell_size;
        if (o.json) {
            bool agree = true;
            for (const RayRecording* r :
                 std::initializer_list<const RayRecording*>{&ref, &cl, gl ? &*gl : nullptr}) {
                if (!r) continue;
                for (const RayEvent& e : r->events) fmt::print("{}\n", ray_event_json(e));
                agree = agree && compare_ray_logs(ref.events, r->events, tolerance).agree;
            }
            return agree ? 0 : 1;
        }
        fmt::print(
            "{}: pixel ({}, {}) sample {} of {}, {}x{}, depth {}; reference {} against "
            "OpenCL float{}\n",
            scene.name, px, py, o.sample, settings.camera.samples_per_pixel, settings.camera.width,
            settings.camera.height, settings.tracer.max_depth,
            o.precision.empty() ? "double" : o.precision, all ? " and GL float" : "");
        if (all) return print_all(ref, cl, *gl, tolerance);
        return print_both(ref, cl, compare_ray_logs(ref.events, cl.events, tolerance), tolerance);
    }
    const bool gpu = o.backend == "opencl" || o.backend == "gl";
    const RayRecording r =
        gpu ? record_gpu(scene, settings, fill, o, px, py, o.backend == "gl") : reference();
    if (o.json) {
        for (const RayEvent& e : r.events) fmt::print("{}\n", ray_event_json(e));
        return 0;
    }
    fmt::print("{}: pixel ({}, {}) sample {} of {}, {}x{}, depth {}, {}{}\n", scene.name, px, py,
               o.sample, settings.camera.samples_per_pixel, settings.camera.width,
               settings.camera.height, settings.tracer.max_depth,
               o.backend == "opencl" ? std::string("OpenCL float")
               : o.backend == "gl"   ? std::string("GL float")
                                     : (o.precision.empty() ? "double" : o.precision),
               fill ? "" : ", liquid not traced (IOR 1, no absorption)");
    fmt::print("{}", format_ray_log(r.events));
    print_radiance("", r);
    return 0;
}

int run_ray(const RayOptions& o, const GlobalOptions& g) {
    if (o.volume.empty() == !o.step.has_value()) {
        throw InputError("ray: give exactly one of --volume FILE.vdb and --step N");
    }
    if (o.step && *o.step < 0) throw InputError(fmt::format("--step {}: must be >= 0", *o.step));
    if (o.depth && (*o.depth < 1 || *o.depth > max_tracer_depth)) {
        throw InputError(fmt::format(
            "--depth {}: must be 1 to {} (the camera ray is level 1; 0 would trace nothing)",
            *o.depth, max_tracer_depth));
    }
    const auto [px, py] = parse_pixel(o.pixel);
    const Scene scene = load_scene(o.scene);
    RenderSettings settings = parse_render_settings(scene);
    if (o.depth) settings.tracer.max_depth = *o.depth;
    if (settings.tracer.method != SurfaceMethod::trace) {
        // The debugger follows the exact tracer's walk (dual cells, roots); the baselines have
        // no such events.
        fmt::print(stderr,
                   "ray: the scene's render.tracer.method is {}; ray follows the exact tracer "
                   "(trace)\n",
                   surface_method_name(settings.tracer.method));
        settings.tracer.method = SurfaceMethod::trace;
    }
    settings.full_pipeline = g.full_pipeline;
    if (g.verbose)
        fmt::print(stderr, "{}",
                   describe(plan_run(scene, &settings, o.volume.empty(), g.full_pipeline)));
    const int width = settings.camera.width, height = settings.camera.height;
    if (px < 0 || py < 0 || px >= width || py >= height) {
        throw InputError(
            fmt::format("--pixel {}: outside the {}x{} image of {} (x 0 to {}, y 0 to {})", o.pixel,
                        width, height, o.scene, width - 1, height - 1));
    }
    const int spp = settings.camera.samples_per_pixel;
    if (o.sample < 0 || o.sample >= spp) {
        throw InputError(fmt::format("--sample {}: must be 0 to {} ({} samples per pixel)",
                                     o.sample, spp - 1, spp));
    }
    const bool several = o.backend == "both" || o.backend == "all";
    check_render_backend(several ? "opencl" : o.backend, several ? "" : o.precision, o.device);
    if (o.backend == "all") check_render_backend("gl", "", o.device);
    // --step simulates in double; the snapshot and the tracer's volume; what is left of the
    // limit holds the reference's log (OpenCL's has a fixed capacity, cl_renderer.cpp).
    MemoryEstimate memory;
    if (o.step) add_lattice(memory, scene, 8);
    if (settings.needs_liquid_tracing()) add_snapshot(memory, scene);
    add_render(memory, scene, settings, o.precision == "float" ? 4 : 8);
    const std::int64_t max_memory = o.max_memory.empty() ? 0 : parse_memory_size(o.max_memory);
    check_memory(scene, memory, max_memory);
    const MemoryLimit limit = memory_limit(max_memory);
    RayOptions bounded = o;
    bounded.max_events = ray_log_capacity(memory, limit);
    try {
        return trace_ray(scene, settings, bounded, px, py);
    } catch (const RayLogFull& full) {
        throw InputError(fmt::format(
            "{}: /render/tracer/max_depth: {}: the path of pixel ({}, {}) sample {} passed {} "
            "events ({} at {} bytes each), all that fits in the {} {} beside the run's {}; "
            "expected a smaller max_depth (or --depth) or a larger --max-memory",
            scene.file.empty() ? scene.name : scene.file.string(), settings.tracer.max_depth, px,
            py, o.sample, full.capacity,
            memory_text(std::int64_t(full.capacity) * ray_log_bytes_per_event()),
            ray_log_bytes_per_event(), memory_text(limit.bytes), limit.source,
            memory_text(memory.total())));
    }
}

}  // namespace

void register_ray(CLI::App& app, const GlobalOptions& global, CommandAction& action) {
    auto o = std::make_shared<RayOptions>();
    CLI::App* sub = app.add_subcommand("ray", "trace one pixel's ray step by step");
    sub->add_option("scene", o->scene, "scene file (JSON)")->required();
    sub->add_option("--volume", o->volume, "snapshot file (.vdb) whose fill grid to trace");
    sub->add_option("--step", o->step, "simulate N steps and trace (0: the initial state)");
    sub->add_option("--pixel", o->pixel, "the pixel X,Y (0,0: top left)")->required();
    sub->add_option("--sample", o->sample, "which of the pixel's samples (default 0)");
    sub->add_option("--depth", o->depth, "max tracer depth, 1 to 32 (camera ray = level 1)");
    sub->add_flag("--json", o->json, "one JSON event per line");
    sub->add_option("--precision", o->precision,
                    "the reference's precision: float or double (default double; OpenCL is float)")
        ->check(CLI::IsMember({"float", "double"}));
    sub->add_option("--backend", o->backend,
                    "reference, opencl, gl, both (reference and opencl) side by side with the "
                    "first event where they part, or all three, pair by pair")
        ->check(CLI::IsMember({"reference", "opencl", "gl", "both", "all"}));
    sub->add_option("--device", o->device,
                    "opencl: device index or name substring; gl: EGL device index or "
                    "'surfaceless'");
    sub->add_option("--max-memory", o->max_memory, max_memory_help);
    sub->callback([o, &global, &action] { action = [o, &global] { return run_ray(*o, global); }; });
}

}  // namespace lbmtrace::cli
