// lbmtrace render: one frame of a scene with the CPU reference tracer, from a snapshot's fill
// grid (--volume) or from the simulation at step N (--step 0: the scene's initial state).
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include <fmt/format.h>

#include "common/errors.h"
#include "common/image_io.h"
#include "common/memory_estimate.h"
#include "common/planner.h"
#include "common/render_settings.h"
#include "common/scene.h"
#include "common/timing.h"
#include "common/vdb_io.h"
#include "reference/render/tracer.h"
#include "tools/lbmtrace/commands.h"
#include "tools/lbmtrace/render_backend.h"
#include "tools/lbmtrace/render_input.h"
#include "tools/lbmtrace/render_method.h"
#include "tools/lbmtrace/user_grid.h"

namespace lbmtrace::cli {

namespace {

struct RenderOptions {
    std::string scene;
    std::string volume;
    std::optional<int> step;
    std::optional<int> spp;
    std::optional<int> depth;
    std::string method;
    std::optional<double> cast_step;
    std::optional<int> cast_bisection;
    std::optional<int> mesh_refine;
    bool no_caustics = false;
    std::string grid;
    std::optional<double> iso;
    std::string out;
    std::string precision;  ///< empty: double on the reference, float on OpenCL
    std::string backend = "reference";
    std::string device;
    std::string max_memory;
};

/// What the method's preparation took, for the summary line.
std::string preparation_text(const render::SurfaceStats& s) {
    switch (s.method) {
        case SurfaceMethod::trace:
            return fmt::format("min/max grid {:.1f} ms", s.exact_seconds * 1e3);
        case SurfaceMethod::cast:
            return "no preparation";
        case SurfaceMethod::analytic:
            return "the scene's shapes, no preparation";
        case SurfaceMethod::viewspace:
            return "front and back layers";
        case SurfaceMethod::mesh:
            return fmt::format("mesh {} triangles: extraction {:.1f} ms, BVH {:.1f} ms",
                               s.mesh.triangles, s.mesh.extraction.extract_seconds * 1e3,
                               s.mesh.bvh_seconds * 1e3);
    }
    return "";
}

std::string lower_extension(const std::filesystem::path& path) {
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    return ext;
}

template <class T>
int render(const Scene& scene, const RenderSettings& settings, const Snapshot& snapshot,
           const RenderOptions& o, const GlobalOptions& g) {
    std::optional<render::Volume<T>> volume;
    if (settings.needs_liquid_tracing()) {
        volume.emplace(liquid_volume<T>(scene, settings, snapshot,
                                        o.grid.empty() ? o.volume : o.volume + ":" + o.grid));
    } else if (g.verbose) {
        fmt::print(stderr, "liquid IOR 1 without absorption: the liquid is not traced\n");
    }
    Stopwatch build;
    const render::Tracer<T> tracer(settings, std::move(volume));
    const double build_seconds = build.seconds();
    render::RenderStats stats;
    const Image image = tracer.render(&stats);
    write_image(o.out, image);
    if (!g.quiet) {
        const render::RayCounts& r = stats.rays;
        fmt::print(
            "{}: {}x{}, {} spp, depth {}, {}, {}: frame {:.1f} ms (scene build {:.1f} ms, of it "
            "{}), {} rays ({} camera, {} secondary, {} shadow, {} contact), {:.2f} Mrays/s -> "
            "{}\n",
            scene.name, image.width, image.height, settings.camera.samples_per_pixel,
            settings.tracer.max_depth, method_text(settings.tracer),
            o.precision.empty() ? "double" : o.precision, stats.seconds * 1e3, build_seconds * 1e3,
            preparation_text(tracer.surface_stats()), r.total(), r.camera, r.secondary, r.shadow,
            r.contact, double(r.total()) / std::max(stats.seconds, 1e-9) / 1e6, o.out);
    }
    return 0;
}

int render_gpu(const Scene& scene, const RenderSettings& settings, const Snapshot& snapshot,
               const RenderOptions& o, const GlobalOptions& g) {
    std::vector<float> values;
    if (settings.needs_liquid_tracing()) {
        values = liquid_volume<float>(scene, settings, snapshot,
                                      o.grid.empty() ? o.volume : o.volume + ":" + o.grid)
                     .values();
    }
    const GpuFrame frame = render_gpu_frame(o.backend, settings, values, o.device);
    const bool gl = o.backend == "gl";
    write_image(o.out, frame.image);
    if (!g.quiet) {
        const render::RayCounts& r = frame.stats.rays;
        fmt::print(
            "{}: {}x{}, {} spp, depth {}, {}, {} float on {}: frame {:.1f} ms (setup {:.1f} "
            "ms, of it {} compile {:.1f} ms{}), {} rays ({} camera, {} secondary, {} shadow, "
            "{} contact), {:.2f} Mrays/s{} -> {}\n",
            scene.name, frame.image.width, frame.image.height, settings.camera.samples_per_pixel,
            settings.tracer.max_depth, method_text(settings.tracer), gl ? "GL" : "OpenCL",
            frame.device, frame.stats.seconds * 1e3, frame.setup_seconds * 1e3,
            gl ? "shader" : "kernel", frame.compile_seconds * 1e3,
            frame.stats.caustics
                ? fmt::format(", photon map {:.1f} ms", frame.stats.photons.seconds * 1e3)
                : std::string(),
            r.total(), r.camera, r.secondary, r.shadow, r.contact,
            double(r.total()) / std::max(frame.stats.seconds, 1e-9) / 1e6,
            frame.first_hits == "raster" ? ", camera rays' first hits rasterised" : "", o.out);
    }
    return 0;
}

int run_render(const RenderOptions& o, const GlobalOptions& g) {
    if (o.volume.empty() == !o.step.has_value()) {
        throw InputError("render: give exactly one of --volume FILE.vdb and --step N");
    }
    if (o.step && *o.step < 0) throw InputError(fmt::format("--step {}: must be >= 0", *o.step));
    if (o.depth && (*o.depth < 1 || *o.depth > max_tracer_depth)) {
        throw InputError(fmt::format(
            "--depth {}: must be 1 to {} (the camera ray is level 1; 0 would trace nothing)",
            *o.depth, max_tracer_depth));
    }
    if (o.spp && (*o.spp < 1 || *o.spp > max_samples_per_pixel)) {
        throw InputError(fmt::format("--spp {}: must be 1 to {}", *o.spp, max_samples_per_pixel));
    }
    const std::string ext = lower_extension(o.out);
    if (ext != ".exr" && ext != ".png") {
        throw InputError(fmt::format("--out {}: must end in .exr or .png", o.out));
    }
    if (!o.grid.empty() && o.volume.empty()) {
        throw InputError("render: --grid NAME needs --volume FILE.vdb (the file holding the grid)");
    }
    if (o.iso && o.grid.empty()) {
        throw InputError(fmt::format(
            "--iso {}: only with --grid (a snapshot's fill level is the scene's render.tracer.iso)",
            *o.iso));
    }
    const Scene scene = load_scene(o.scene);
    RenderSettings settings = parse_render_settings(scene);
    if (o.spp) settings.camera.samples_per_pixel = *o.spp;
    if (o.depth) settings.tracer.max_depth = *o.depth;
    apply_method_options(settings.tracer, o.method, o.cast_step, o.cast_bisection, o.mesh_refine);
    if (settings.tracer.method == SurfaceMethod::analytic)
        check_analytic(scene, o.step == 0, o.backend);  // --step excludes --volume, --grid
    if (settings.tracer.method == SurfaceMethod::viewspace) check_viewspace(o.backend);
    if (o.no_caustics) settings.caustics.enabled = false;
    settings.full_pipeline = g.full_pipeline;
    if (g.verbose) {
        const bool simulates = o.volume.empty() && o.grid.empty();
        fmt::print(stderr, "{}", describe(plan_run(scene, &settings, simulates, g.full_pipeline)));
    }
    // --step simulates in double first; a volume file is read into a dense snapshot.
    MemoryEstimate memory;
    if (o.step) add_lattice(memory, scene, 8);
    add_snapshot(memory, scene);
    add_render(memory, scene, settings, o.precision == "float" || o.backend != "reference" ? 4 : 8);
    check_memory(scene, memory, o.max_memory.empty() ? 0 : parse_memory_size(o.max_memory));
    Snapshot snapshot;
    if (!o.grid.empty()) {
        const double iso = o.iso.value_or(0.5);
        UserGridField field = read_user_grid(scene, o.volume, o.grid, iso);
        if (!g.quiet) {
            fmt::print("{}: grid '{}' ({}), its {} level, inside where the value is {} it{}\n",
                       o.volume, o.grid, field.grid_class, iso,
                       field.inside_below ? "below" : "above",
                       field.voxels_outside
                           ? fmt::format("; {} active voxels outside the scene's domain left out",
                                         field.voxels_outside)
                           : std::string());
        }
        snapshot.nx = scene.cells.x;
        snapshot.ny = scene.cells.y;
        snapshot.nz = scene.cells.z;
        snapshot.fill = std::move(field.values);
        settings.tracer.iso = 0.5;  // the mapped field's 0.5 level is the grid's iso level
    } else {
        snapshot = fill_snapshot(scene, o.volume, o.step, g.full_pipeline);
    }
    check_render_backend(o.backend, o.precision, o.device);
    if (o.backend == "opencl" || o.backend == "gl")
        return render_gpu(scene, settings, snapshot, o, g);
    if (o.precision == "float") return render<float>(scene, settings, snapshot, o, g);
    return render<double>(scene, settings, snapshot, o, g);
}

}  // namespace

void register_render(CLI::App& app, const GlobalOptions& global, CommandAction& action) {
    auto o = std::make_shared<RenderOptions>();
    CLI::App* sub = app.add_subcommand("render", "render a frame (CPU reference or OpenCL)");
    sub->add_option("scene", o->scene, "scene file (JSON)")->required();
    sub->add_option("--volume", o->volume, "snapshot file (.vdb) whose fill grid to render");
    sub->add_option("--step", o->step, "simulate N steps and render (0: the initial state)");
    sub->add_option("--spp", o->spp, "samples per pixel (default: the scene's)");
    sub->add_option("--depth", o->depth, "max tracer depth, 1 to 32 (camera ray = level 1)");
    sub->add_option("--method", o->method,
                    "how the surface is found: trace (exact), cast, mesh, analytic (the "
                    "scene's shapes at step 0) or viewspace (GL: the 2.5D approximation)")
        ->check(CLI::IsMember({"trace", "cast", "mesh", "analytic", "viewspace"}));
    sub->add_option("--cast-step", o->cast_step, "cast: cells between samples, in (0, 4]");
    sub->add_option("--cast-bisection", o->cast_bisection, "cast: bisection steps, 0 to 32");
    sub->add_option("--mesh-refine", o->mesh_refine, "mesh: marching cubes refinement 1, 2, 4");
    sub->add_flag("--no-caustics", o->no_caustics, "build no photon map");
    sub->add_option("--grid", o->grid,
                    "render this float grid of --volume instead of a snapshot's fill (any "
                    "OpenVDB file; voxel (i,j,k) is cell (i,j,k))");
    sub->add_option("--iso", o->iso, "with --grid: the grid's level to render (default 0.5)");
    sub->add_option("--out", o->out, "output image (.exr linear, .png sRGB)")->required();
    sub->add_option(
           "--precision", o->precision,
           "tracer precision: float or double (default: double; OpenCL and GL: float only)")
        ->check(CLI::IsMember({"float", "double"}));
    sub->add_option("--backend", o->backend, "reference (CPU, Embree), opencl or gl (headless EGL)")
        ->check(CLI::IsMember({"reference", "opencl", "gl"}));
    sub->add_option("--device", o->device,
                    "opencl: device index or name substring (default $LBMTRACE_CL_DEVICE); gl: "
                    "EGL device index or 'surfaceless' (default $LBMTRACE_GL_DEVICE)");
    sub->add_option("--max-memory", o->max_memory, max_memory_help);
    sub->callback(
        [o, &global, &action] { action = [o, &global] { return run_render(*o, global); }; });
}

}  // namespace lbmtrace::cli
