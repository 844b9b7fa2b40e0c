// lbmtrace bench render: the paper's claim measured here. drop_splash rescaled to 128^3 and run
// to half its steps, one 512 x 512 frame at depth 8 (caustics off, one sample per pixel) by
// trace, mesh (marching cubes on the grid, then Embree) and cast (step 1/4 cell), each the
// median of --repeats runs (cast: one), every method's preparation counted in its frame time.
// Errors are RMSE against trace in double at depth 32. Target: trace's frame time at most mesh's
// total frame time, at lower error. With --backend opencl, also the OpenCL tracer on the same
// frame and the port's HistoPyramid extraction beside the reference's marching cubes; with
// --backend gl, the GL tracer on the same frame with the OpenCL one beside it. Either port's
// mesh, cast (and on GL viewspace) frames follow. --scaling adds issue 12's rows: trace and mesh
// over frame size and over volume size.
#include <algorithm>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "common/errors.h"
#include "common/image_compare.h"
#include "common/planner.h"
#include "common/scene.h"
#include "common/scoped_environment.h"
#include "common/timing.h"
#include "reference/lbm/simulation.h"
#include "reference/render/marching_cubes.h"
#include "tools/lbmtrace/commands.h"
#include "tools/lbmtrace/frame_render.h"
#include "tools/lbmtrace/render_backend.h"
#include "tools/lbmtrace/render_input.h"

namespace lbmtrace::cli {

namespace {

struct BenchRenderOptions {
    std::string scene = "golden/drop_splash/scene.json";
    int cells = 128;
    int size = 512;
    int repeats = 3;
    std::string backend = "reference";
    std::string device;
    bool scaling = false;
};

/// Issue 12's scaling rows: trace and mesh frames over frame size (256^2, 512^2, 1024^2 at the
/// bench's volume) and over volume size (the bench's snapshot resampled to half and twice its
/// cells over the same world, at 512^2), so the cost per ray is seen against both.
void bench_scaling(const Scene& scene, const RenderSettings& base, const Snapshot& snapshot,
                   const BenchRenderOptions& o) {
    fmt::print(
        "  scaling (medians of {} runs; trace: min/max grid + tracing; mesh: extraction "
        "+ BVH + tracing):\n",
        o.repeats);
    const auto row = [&](const Scene& s, RenderSettings settings, const Snapshot& fill, int size,
                         const std::string& what) {
        settings.camera.width = settings.camera.height = size;
        RenderSettings mesh = settings;
        mesh.tracer.method = SurfaceMethod::mesh;
        mesh.tracer.mesh_refine = 1;
        const FrameResult t = render_frame(s, settings, fill, "", Precision::dual, {o.repeats});
        const FrameResult m = render_frame(s, mesh, fill, "", Precision::dual, {o.repeats});
        const double t_ms = (t.prepare_seconds + t.trace_seconds) * 1e3;
        const double m_ms = (m.prepare_seconds + m.trace_seconds) * 1e3;
        const double rays = double(t.stats.rays.total());
        fmt::print(
            "    {:<34} {:>5}^2: trace {:8.1f} ms ({:.2f} Mrays/s, {:6.0f} ns/ray), mesh "
            "{:8.1f} ms ({} triangles, prepare {:.1f} ms); trace / mesh {:.2f}\n",
            what, size, t_ms, rays / t.trace_seconds / 1e6, t.trace_seconds / rays * 1e9, m_ms,
            m.surface.mesh.triangles, m.prepare_seconds * 1e3, t_ms / m_ms);
    };
    const std::string own = fmt::format("{}^3 (the simulated step)", scene.cells.x);
    for (const int size : {256, 512, 1024}) row(scene, base, snapshot, size, own);
    const int longest = std::max({scene.cells.x, scene.cells.y, scene.cells.z});
    for (const int factor2 : {1, 4}) {  // half and twice, in halves
        const glm::ivec3 cells = scene.cells * factor2 / 2;
        RenderSettings settings = base;
        settings.volume.cells = cells;
        settings.volume.cell_size =
            base.volume.cell_size * double(longest) / double(std::max({cells.x, cells.y, cells.z}));
        Scene s = scene;
        s.cells = cells;
        row(s, settings, resample_fill(snapshot, cells), 512,
            fmt::format("{}^3 ({} the step's cells)", cells.x,
                        factor2 == 1 ? "averaged from" : "interpolated from"));
    }
}

/// A method's frame, its times the medians of the runs, and its RMSE against the reference.
struct Timed {
    FrameResult frame;
    double rmse = 0;
    double total() const { return frame.prepare_seconds + frame.trace_seconds; }
};

Timed time_method(const Scene& scene, const RenderSettings& settings, const Snapshot& snapshot,
                  const Image& reference, int repeats) {
    Timed out{render_frame(scene, settings, snapshot, "", Precision::dual, {repeats, false})};
    out.rmse = compare_images(out.frame.image, reference).rms_error;
    return out;
}

/// The OpenCL or GL tracer on the same frame, beside the reference's trace in double and in
/// float (and for OpenCL its extraction beside the reference's marching cubes).
void bench_gpu(const Scene& scene, const RenderSettings& settings, const Snapshot& snapshot,
               const Image& reference, const Timed& trace, const BenchRenderOptions& o) {
    const bool gl = o.backend == "gl";
    const Timed trace_float{
        render_frame(scene, settings, snapshot, "", Precision::single, {o.repeats, false})};
    // One float volume for the OpenCL tracer and both extractions.
    const render::Volume<float> volume = liquid_volume<float>(scene, settings, snapshot, "bench");
    const std::vector<float>& values = volume.values();
    // One more run than asked: the first launch also compiles the kernel's work-group code
    // (PoCL), which is setup, not frame time.
    GpuFrame cl = render_gpu_frame(o.backend, settings, values, o.device, o.repeats + 1);
    const double first = cl.run_seconds.front();
    cl.run_seconds.erase(cl.run_seconds.begin());
    const double seconds = median(cl.run_seconds);
    const double rmse = compare_images(cl.image, reference).rms_error;
    const double cl_rays = double(cl.stats.rays.total()) / seconds;
    const double ref_rays = double(trace.frame.stats.rays.total()) / trace.frame.trace_seconds;
    const double float_rays =
        double(trace_float.frame.stats.rays.total()) / trace_float.frame.trace_seconds;
    fmt::print(
        "  trace float {:6.1f} ms/frame (reference, tracing {:.1f} ms), {:.2f} Mrays/s, RMSE "
        "{:.4f}\n",
        trace_float.total() * 1e3, trace_float.frame.trace_seconds * 1e3, float_rays / 1e6,
        compare_images(trace_float.frame.image, reference).rms_error);
    fmt::print(
        "  {:<9} {:8.1f} ms/frame on {} (median of {} runs after a first of {:.1f} ms; "
        "setup {:.1f} ms, of it compile {:.1f} ms), {} rays, {:.2f} Mrays/s, RMSE {:.4f}\n",
        o.backend, seconds * 1e3, cl.device, cl.run_seconds.size(), first * 1e3,
        cl.setup_seconds * 1e3, cl.compile_seconds * 1e3, cl.stats.rays.total(), cl_rays / 1e6,
        rmse);
    fmt::print(
        "  target (issue {}): {} rays/s >= 0.5 x the reference tracer's: {:.2f} / {:.2f} = "
        "{:.2f}x: {} (against the reference in float: {:.2f}x)\n",
        gl ? 11 : 4, gl ? "GL" : "OpenCL", cl_rays / 1e6, ref_rays / 1e6, cl_rays / ref_rays,
        cl_rays >= 0.5 * ref_rays ? "met" : "NOT met", cl_rays / float_rays);

    // GL beside OpenCL in the same run (issue 11): the OpenCL tracer on the same frame.
    if (gl) {
        try {
            GpuFrame ocl = render_gpu_frame("opencl", settings, values, o.device, o.repeats + 1);
            ocl.run_seconds.erase(ocl.run_seconds.begin());
            const double ocl_seconds = median(ocl.run_seconds);
            fmt::print(
                "  opencl    {:8.1f} ms/frame on {} (median of {}), {:.2f} Mrays/s, RMSE {:.4f}; "
                "gl / opencl {:.2f}x the time\n",
                ocl_seconds * 1e3, ocl.device, ocl.run_seconds.size(),
                double(ocl.stats.rays.total()) / ocl_seconds / 1e6,
                compare_images(ocl.image, reference).rms_error, seconds / ocl_seconds);
        } catch (const InputError& e) {
            fmt::print("  opencl    unavailable: {}\n", e.what());
        }
    }

    // The port's other methods on the same frame: mesh (its own extraction and walk), cast (one
    // timed run, as the reference's) and, on GL, the view-space approximation, which has no
    // reference counterpart (its RMSE against the same depth-32 trace is its whole point).
    // On GL the mesh frame is timed twice: its camera rays' first hits from the raster pipeline
    // (the default at one sample per pixel) and walked like every other ray.
    struct PortMethod {
        const char* label;
        SurfaceMethod method;
        int runs;
        bool walk_first_hits = false;
    };
    std::vector<PortMethod> methods{{"mesh", SurfaceMethod::mesh, o.repeats}};
    if (gl) methods.push_back({"mesh walk", SurfaceMethod::mesh, o.repeats, true});
    methods.push_back({"cast 1/4", SurfaceMethod::cast, 1});
    if (gl) methods.push_back({"viewspace", SurfaceMethod::viewspace, o.repeats});
    for (const PortMethod& m : methods) {
        RenderSettings method_settings = settings;
        method_settings.tracer.method = m.method;
        method_settings.tracer.mesh_refine = 1;
        method_settings.tracer.cast_step = 0.25;
        std::optional<ScopedEnvironment> walk;
        if (m.walk_first_hits) walk.emplace("LBMTRACE_GL_FIRST_HITS", "traced");
        GpuFrame frame;
        try {
            frame = render_gpu_frame(o.backend, method_settings, values, o.device, m.runs + 1);
        } catch (const InputError& e) {
            // A frame the device refuses (on llvmpipe: one that reaches its loop limit, as the
            // cast's quarter-cell steps at 128^3) is reported; the other figures still follow.
            fmt::print("  {} {:<9} refused: {}\n", o.backend, m.label, e.what());
            continue;
        }
        frame.run_seconds.erase(frame.run_seconds.begin());
        const double ms = median(frame.run_seconds) * 1e3;
        fmt::print(
            "  {} {:<9} {:8.1f} ms/frame (median of {}; setup {:.1f} ms), {:.2f}x the {} trace "
            "frame, RMSE {:.4f}{}\n",
            o.backend, m.label, ms, frame.run_seconds.size(), frame.setup_seconds * 1e3,
            ms / (seconds * 1e3), o.backend, compare_images(frame.image, reference).rms_error,
            m.method == SurfaceMethod::mesh && gl ? fmt::format("; first hits {}", frame.first_hits)
                                                  : std::string());
    }

    // The port's HistoPyramid extraction beside the reference's marching cubes on the same
    // volume (the port's kernel compile is excluded: one more run than asked, the first dropped).
    for (const int refine : {1, 2, 4}) {
        const render::MarchingCubesSettings mc{settings.tracer.iso, refine,
                                               settings.tracer.normals};
        std::vector<double> reference_seconds;
        std::size_t reference_triangles = 0;
        for (int run = 0; run < o.repeats; ++run) {
            render::MarchingCubesStats stats;
            reference_triangles = render::marching_cubes(volume, mc, &stats).triangles.size();
            reference_seconds.push_back(stats.extract_seconds);
        }
        GpuExtraction port;
        try {
            port = gl ? time_gl_extraction(volume.cells(), volume.values(), mc.iso, refine,
                                           mc.normals, o.device, o.repeats + 1)
                      : time_opencl_extraction(volume.cells(), volume.values(), mc.iso, refine,
                                               mc.normals, o.device, o.repeats + 1);
        } catch (const InputError& e) {
            // A device that cannot hold it (llvmpipe's 128 MiB storage buffers at 128^3 and
            // refine 4): reported beside the reference's time, and the bench goes on.
            fmt::print(
                "  extraction refine {}: {} refused: {} (reference marching cubes {:.1f} "
                "ms)\n",
                refine, o.backend, e.what(), median(reference_seconds) * 1e3);
            continue;
        }
        port.run_seconds.erase(port.run_seconds.begin());
        const double ref_ms = median(reference_seconds) * 1e3;
        const double port_ms = median(port.run_seconds) * 1e3;
        fmt::print(
            "  extraction refine {}: {} HistoPyramid {:.1f} ms ({} triangles), reference "
            "marching cubes {:.1f} ms ({} triangles); port / reference {:.2f}x{}\n",
            refine, o.backend, port_ms, port.triangles, ref_ms, reference_triangles,
            port_ms / ref_ms,
            port.triangles == reference_triangles ? "" : " (TRIANGLE COUNTS DIFFER)");
    }
    if (gl) {
        fmt::print(
            "  (the GL count table, triangles per cube case, was built once for the process in "
            "{:.1f} ms, by the first mesh frame's setup)\n",
            gl_count_table_seconds() * 1e3);
    }
}

int bench_render(const BenchRenderOptions& o, const GlobalOptions& g) {
    check_render_backend(o.backend, "", o.device);
    Scene scene = rescale(load_scene(o.scene), o.cells);
    RenderSettings base = parse_render_settings(scene);
    base.caustics.enabled = false;
    base.camera.samples_per_pixel = 1;
    base.camera.width = base.camera.height = o.size;
    base.tracer.max_depth = 8;
    const int step = scene.steps / 2;
    base.full_pipeline = g.full_pipeline;
    Stopwatch simulate;
    lbm::SimulationOptions options;
    options.full_pipeline = g.full_pipeline;
    lbm::Simulation<double> simulation(scene, options);
    if (g.verbose) {
        fmt::print(stderr, "simulation {}", describe(simulation.plan()));
        for (const SurfaceMethod method :
             {SurfaceMethod::trace, SurfaceMethod::cast, SurfaceMethod::mesh}) {
            RenderSettings settings = base;
            settings.tracer.method = method;
            fmt::print(stderr, "{}: {}", surface_method_name(method),
                       describe(plan_render(settings, true, g.full_pipeline)));
        }
    }
    simulation.advance(step);
    const Snapshot snapshot = simulation.snapshot();
    const double simulate_seconds = simulate.seconds();

    RenderSettings reference_settings = base;
    reference_settings.tracer.max_depth = max_tracer_depth;
    const Image reference =
        render_frame(scene, reference_settings, snapshot, "", Precision::dual).image;

    RenderSettings trace_settings = base, mesh_settings = base, cast_settings = base;
    mesh_settings.tracer.method = SurfaceMethod::mesh;
    mesh_settings.tracer.mesh_refine = 1;
    cast_settings.tracer.method = SurfaceMethod::cast;
    cast_settings.tracer.cast_step = 0.25;
    const Timed trace = time_method(scene, trace_settings, snapshot, reference, o.repeats);
    const Timed mesh = time_method(scene, mesh_settings, snapshot, reference, o.repeats);
    // One cast run: at step 1/4 it is the slowest by far, and the bench must stay within two
    // minutes.
    const Timed cast = time_method(scene, cast_settings, snapshot, reference, 1);

    const auto mrays = [](const Timed& t) {
        return double(t.frame.stats.rays.total()) / t.frame.trace_seconds / 1e6;
    };
    fmt::print(
        "bench render: {} at {}x{}x{} cells, step {} (simulated in {:.1f} s), {}x{} pixels, 1 "
        "sample, depth 8, caustics off, double, {} threads; medians of {} runs; RMSE against "
        "trace at depth {}\n",
        scene.name, scene.cells.x, scene.cells.y, scene.cells.z, step, simulate_seconds, o.size,
        o.size, g.threads > 0 ? std::to_string(g.threads) : std::string("all"), o.repeats,
        max_tracer_depth);
    fmt::print(
        "  trace     {:8.1f} ms/frame (min/max grid {:.1f} ms, tracing {:.1f} ms), {} rays "
        "({} camera, {} secondary, {} shadow, {} contact), {:.2f} Mrays/s, RMSE {:.4f}\n",
        trace.total() * 1e3, trace.frame.prepare_seconds * 1e3, trace.frame.trace_seconds * 1e3,
        trace.frame.stats.rays.total(), trace.frame.stats.rays.camera,
        trace.frame.stats.rays.secondary, trace.frame.stats.rays.shadow,
        trace.frame.stats.rays.contact, mrays(trace), trace.rmse);
    fmt::print(
        "  mesh      {:8.1f} ms/frame (extraction {:.1f} ms, BVH build {:.1f} ms, other "
        "setup {:.1f} ms, tracing {:.1f} ms; {} triangles), {:.2f} Mrays/s, RMSE {:.4f}\n",
        mesh.total() * 1e3, mesh.frame.surface.mesh.extraction.extract_seconds * 1e3,
        mesh.frame.surface.mesh.bvh_seconds * 1e3,
        (mesh.frame.prepare_seconds - mesh.frame.surface.mesh.prepare_seconds()) * 1e3,
        mesh.frame.trace_seconds * 1e3, mesh.frame.surface.mesh.triangles, mrays(mesh), mesh.rmse);
    fmt::print(
        "  cast 1/4  {:8.1f} ms/frame (one run; tracing {:.1f} ms), {:.2f} Mrays/s, RMSE "
        "{:.4f}\n",
        cast.total() * 1e3, cast.frame.trace_seconds * 1e3, mrays(cast), cast.rmse);
    const bool faster = trace.total() <= mesh.total();
    const bool better = trace.rmse < mesh.rmse;
    fmt::print(
        "  target (the paper's claim): trace frame time <= mesh total frame time: {:.1f} "
        "<= {:.1f} ms: {}; trace error below mesh's: {:.4f} < {:.4f}: {}\n",
        trace.total() * 1e3, mesh.total() * 1e3, faster ? "met" : "NOT met", trace.rmse, mesh.rmse,
        better ? "met" : "NOT met");
    if (o.backend != "reference") bench_gpu(scene, trace_settings, snapshot, reference, trace, o);
    if (o.scaling) bench_scaling(scene, trace_settings, snapshot, o);
    return 0;
}

}  // namespace

void register_bench_render(CLI::App& bench, const GlobalOptions& global, CommandAction& action) {
    auto o = std::make_shared<BenchRenderOptions>();
    CLI::App* sub = bench.add_subcommand(
        "render", "trace against mesh and cast: ms/frame, rays/s and error (the paper's claim)");
    sub->add_option("--scene", o->scene, "scene (default golden/drop_splash/scene.json)");
    sub->add_option("--cells", o->cells, "cells on the longest axis (default 128)")
        ->check(CLI::Range(8, 1024));
    sub->add_option("--size", o->size, "frame width and height (default 512)")
        ->check(CLI::Range(8, 8192));
    sub->add_option("--repeats", o->repeats, "runs per figure; the median is shown")
        ->check(CLI::Range(1, 100));
    sub->add_option("--backend", o->backend,
                    "opencl or gl: also time that GPU tracer on the same frame (default "
                    "reference)")
        ->check(CLI::IsMember({"reference", "opencl", "gl"}));
    sub->add_option("--device", o->device,
                    "opencl: device index or name substring; gl: EGL device index or "
                    "'surfaceless'");
    sub->add_flag("--scaling", o->scaling,
                  "also trace and mesh over frame size (256, 512, 1024) and volume size (half "
                  "and twice the cells, resampled from the step)");
    sub->fallthrough();
    sub->callback(
        [o, &global, &action] { action = [o, &global] { return bench_render(*o, global); }; });
}

}  // namespace lbmtrace::cli
