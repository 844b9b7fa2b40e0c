// lbmtrace bench lbm: MLUPs of the reference LBM beside the machine's own bound, the memory
// bandwidth it measures (roofline MLUPs = copy bandwidth / bytes moved per cell update), the
// bytes of state per cell, a row per size and thread count, and with --backend opencl the
// OpenCL port's MLUPs on the same cases in the same run. Targets: issue 12.
#include <algorithm>
#include <cstring>
#include <filesystem>
#include <vector>

#include <fmt/format.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "common/errors.h"
#include "common/planner.h"
#include "common/scene.h"
#include "common/timing.h"
#include "reference/lbm/simulation.h"
#include "tools/lbmtrace/commands.h"
#include "tools/lbmtrace/render_backend.h"
#if LBMTRACE_WITH_OPENCL
#include "gpu/cl/lbm_simulation.h"
#endif

namespace lbmtrace::cli {

namespace {

struct BenchOptions {
    int size = 128;
    int repeats = 5;
    int steps = 0;  ///< per repeat; 0: chosen from the size
    std::string scene;
    std::string backend = "reference";
    std::string device;
    bool scaling = false;
};

/// STREAM-style copy bandwidth (bytes read + bytes written per second) on `threads` threads.
double copy_bandwidth(int threads, int repeats) {
    const std::size_t n = std::size_t(1) << 26;  // 256 MiB per float array
    std::vector<float> a(n, 1.0f), b(n, 0.0f);
    std::vector<double> rates;
    tbb::task_arena arena(threads);
    arena.execute([&] {
        const auto copy = [&] {
            tbb::parallel_for(
                tbb::blocked_range<std::size_t>(0, n, 1 << 16),
                [&](const tbb::blocked_range<std::size_t>& r) {
                    std::memcpy(b.data() + r.begin(), a.data() + r.begin(),
                                (r.end() - r.begin()) * sizeof(float));
                },
                tbb::static_partitioner());
        };
        copy();  // first touch
        for (int k = 0; k < repeats; ++k) {
            Stopwatch w;
            copy();
            rates.push_back(2.0 * n * sizeof(float) / w.seconds());
        }
    });
    return median(rates);
}

/// A reference run's median MLUPs and the bytes of state per interior cell.
struct LbmFigure {
    double mlups = 0;
    double bytes_per_cell = 0;
};

/// Median MLUPs of `steps` time steps, over `repeats` runs, after `warmup_steps` steps.
/// `full_pipeline`: every stage on (--full-pipeline), to measure what the lean plan saves.
/// `two_buffers`: pull streaming instead of streaming in place (SimulationOptions).
template <class T>
LbmFigure lbm_figure(const Scene& scene, int threads, int steps, int repeats, int warmup_steps,
                     bool full_pipeline = false, bool two_buffers = false) {
    std::vector<double> rates;
    LbmFigure figure;
    tbb::task_arena arena(threads);
    arena.execute([&] {
        lbm::SimulationOptions options;
        options.full_pipeline = full_pipeline;
        options.two_buffers = two_buffers;
        lbm::Simulation<T> sim(scene, options);
        sim.advance(std::max(1, warmup_steps));
        const double cells = double(sim.shape().interior_cells());
        figure.bytes_per_cell = double(sim.state().cell_bytes()) / cells;
        for (int k = 0; k < repeats; ++k) {
            Stopwatch w;
            sim.advance(steps);
            rates.push_back(cells * steps / w.seconds() / 1e6);
        }
    });
    figure.mlups = median(rates);
    return figure;
}

/// Steps per repeat of a scaling row: 20 at 128^3, the same cell updates at every size.
int steps_for(int n) {
    return std::max(2, int(20.0 * (128.0 / n) * (128.0 / n) * (128.0 / n)));
}

#if LBMTRACE_WITH_OPENCL
struct ClFigure {
    double mlups = 0;
    double bytes_per_cell = 0;  ///< device buffers per interior cell
    double compile_seconds = 0;
    std::string device;
};

/// Median MLUPs of the OpenCL port, timed to the end of the device's work. `two_buffers`: pull
/// streaming instead of streaming in place (SimulationOptions).
ClFigure opencl_mlups(const Scene& scene, const std::string& device, int steps, int repeats,
                      int warmup_steps, bool two_buffers = false) {
    lbm::SimulationOptions options;
    options.two_buffers = two_buffers;
    gpu::ClSimulation sim(scene, options, device);
    ClFigure figure;
    figure.compile_seconds = sim.compile_seconds();
    figure.device = sim.device().device;
    sim.advance(std::max(1, warmup_steps));
    sim.finish();
    const double cells = double(sim.shape().interior_cells());
    std::vector<double> rates;
    for (int k = 0; k < repeats; ++k) {
        Stopwatch w;
        sim.advance(steps);
        sim.finish();
        rates.push_back(cells * steps / w.seconds() / 1e6);
    }
    figure.mlups = median(rates);
    figure.bytes_per_cell = double(sim.device_bytes()) / cells;
    return figure;
}
#endif

Scene periodic_box(int n) {
    Scene s;
    s.name = "periodic_box";
    s.cells = {n, n, n};
    for (auto& face : s.faces) face.type = BoundaryType::periodic;
    Shape all;
    all.kind = Shape::Kind::box;
    all.min = glm::dvec3(0.0);
    all.max = glm::dvec3(n);
    s.liquid.push_back(all);
    s.physics.collision = CollisionModel::trt;
    s.physics.tau = 0.6;
    return s;
}

int bench_lbm(const BenchOptions& o, const GlobalOptions& g) {
    const int hw = int(tbb::info::default_concurrency());
    const int threads = g.threads > 0 ? g.threads : hw;
    const int n = o.size;
    const int steps = o.steps > 0 ? o.steps : std::max(2, int(20.0 * (128.0 / n) * (128.0 / n)));
    const std::filesystem::path scene_file =
        o.scene.empty()
            ? std::filesystem::path(LBMTRACE_SOURCE_DIR) / "golden/drop_splash/scene.json"
            : std::filesystem::path(o.scene);
    const Scene splash = rescale(load_scene(scene_file), n);
    const Scene box = periodic_box(n);

    const auto say = [&](const std::string& line) {
        if (!g.quiet) fmt::print("{}\n", line);
        std::fflush(stdout);
    };
    say(
        fmt::format("lbmtrace bench lbm: {}^3 cells, {} steps x {} repeats (medians), {} "
                    "threads available",
                    n, steps, o.repeats, hw));
    const double bw1 = copy_bandwidth(1, o.repeats);
    const double bw = copy_bandwidth(threads, o.repeats);
    say(fmt::format("copy bandwidth: {:.1f} GB/s on 1 thread, {:.1f} GB/s on {} threads", bw1 / 1e9,
                    bw / 1e9, threads));
    // Bytes per cell update: 19 distributions read and written, plus the flag byte.
    const double bytes_float = 19 * 4 * 2 + 1, bytes_double = 19 * 8 * 2 + 1;
    const double roof_float = bw / bytes_float / 1e6, roof_double = bw / bytes_double / 1e6;
    say(fmt::format("roofline: {:.0f} MLUPs float ({} B/cell), {:.0f} MLUPs double ({} B/cell)",
                    roof_float, bytes_float, roof_double, bytes_double));

    const double plain1 = lbm_figure<float>(box, 1, steps, o.repeats, 1).mlups;
    const LbmFigure plain_figure = lbm_figure<float>(box, threads, steps, o.repeats, 1);
    const LbmFigure double_figure = lbm_figure<double>(box, threads, steps, o.repeats, 1);
    const double plain = plain_figure.mlups, plain_double = double_figure.mlups;
    // The splash is measured after the drop has fallen into the pool: crown and droplets.
    const int splash_warmup = std::max(1, splash.steps / 3);
    const LbmFigure splash_figure =
        lbm_figure<float>(splash, threads, steps, o.repeats, splash_warmup);
    const double free_surface = splash_figure.mlups;

    say("");
    say(fmt::format("{:<34} {:>9} {:>10} {:>10}  {}", "case", "MLUPs", "roofline", "fraction",
                    "target (issue 12)"));
    const auto row = [&](const std::string& name, double mlups, double roof,
                         const std::string& target) {
        say(fmt::format("{:<34} {:>9.1f} {:>10.0f} {:>9.1f}%  {}", name, mlups, roof,
                        100.0 * mlups / roof, target));
    };
    const auto half_roof = [](double mlups, double roof) {
        return fmt::format(">= 50% of roofline ({:.0f} MLUPs): {}", 0.5 * roof,
                           mlups >= 0.5 * roof ? "met" : "MISSED");
    };
    row("plain D3Q19 TRT float, 1 thread", plain1, bw1 / bytes_float / 1e6, "");
    row(fmt::format("plain D3Q19 TRT float, {} threads", threads), plain, roof_float,
        half_roof(plain, roof_float));
    row(fmt::format("plain D3Q19 TRT double, {} threads", threads), plain_double, roof_double,
        half_roof(plain_double, roof_double));
    // The same box streamed with pull streaming's two buffers: what streaming in place gains.
    const LbmFigure pull_figure = lbm_figure<float>(box, threads, steps, o.repeats, 1, false, true);
    row(fmt::format("plain float two buffers, {} thr", threads), pull_figure.mlups, roof_float,
        fmt::format("in place is {:.2f}x this, in {:.1f} against {:.1f} B a cell",
                    plain / pull_figure.mlups, plain_figure.bytes_per_cell,
                    pull_figure.bytes_per_cell));
    row(fmt::format("drop_splash free surface, {} thr", threads), free_surface, roof_float,
        fmt::format("time per cell <= 1.3x plain: {:.2f}x, {}", plain / free_surface,
                    plain / free_surface <= 1.3 ? "met" : "MISSED"));
    say(fmt::format("(free surface measured from step {} of drop_splash at {}^3)", splash_warmup,
                    n));
    say(fmt::format(
        "state per interior cell: float {:.1f} B (plain), {:.1f} B (free surface), double {:.1f} "
        "B (plain); target <= 90 B in float: {}",
        plain_figure.bytes_per_cell, splash_figure.bytes_per_cell, double_figure.bytes_per_cell,
        splash_figure.bytes_per_cell <= 90 ? "met" : "MISSED"));
    // What the plan saves on a scene without gas or gravity: the same box with every stage on
    // (free-surface sweeps, a zero force term, the periodic exchange is needed by both).
    const double full = lbm_figure<float>(box, threads, steps, o.repeats, 1, true).mlups;
    row(fmt::format("plain box --full-pipeline, {} thr", threads), full, roof_float,
        fmt::format("lean plan saves {:.0f}% of the time per step ({:.2f}x)",
                    100.0 * (1.0 - full / plain), plain / full));
    if (o.scaling) {
        // Cost per cell against grid size and threads: the same work per row (steps_for).
        say("");
        say(fmt::format("{:<34} {:>9} {:>9} {:>12} {:>12}", "scaling, plain float", "1 thread",
                        fmt::format("{} thr", threads), "ns/cell (1)",
                        fmt::format("ns/cell ({})", threads)));
        for (const int size : {64, 128, 256}) {
            const Scene b = periodic_box(size);
            const double one = lbm_figure<float>(b, 1, steps_for(size), o.repeats, 1).mlups;
            const double all = lbm_figure<float>(b, threads, steps_for(size), o.repeats, 1).mlups;
            say(fmt::format("{:<34} {:>9.1f} {:>9.1f} {:>12.2f} {:>12.2f}",
                            fmt::format("{}^3 periodic box", size), one, all, 1e3 / one,
                            1e3 / all));
        }
    }
    if (g.verbose) {
        fmt::print(stderr, "plain box, lean {}",
                   describe(plan_run(box, nullptr, true, false).simulation));
        fmt::print(stderr, "plain box, full {}",
                   describe(plan_run(box, nullptr, true, true).simulation));
    }
    if (o.backend == "opencl") {
#if LBMTRACE_WITH_OPENCL
        const ClFigure cl_plain = opencl_mlups(box, o.device, steps, o.repeats, 1);
        const ClFigure cl_pull = opencl_mlups(box, o.device, steps, o.repeats, 1, true);
        const ClFigure cl_splash = opencl_mlups(splash, o.device, steps, o.repeats, splash_warmup);
        const ClFigure cl_splash_pull =
            opencl_mlups(splash, o.device, steps, o.repeats, splash_warmup, true);
        say("");
        say(fmt::format("OpenCL on {} (kernels compiled in {:.2f} s plain, {:.2f} s free surface)",
                        cl_plain.device, cl_plain.compile_seconds, cl_splash.compile_seconds));
        say(fmt::format("{:<34} {:>9} {:>10} {:>9} {:>7}  {}", "case", "OpenCL", "reference",
                        "ratio", "B/cell", "target (issue 12)"));
        const auto cl_row = [&](const std::string& name, const ClFigure& cl, double ref) {
            say(
                fmt::format("{:<34} {:>9.1f} {:>10.1f} {:>8.2f}x {:>7.1f}  >= 1.0x the "
                            "reference: {}",
                            name, cl.mlups, ref, cl.mlups / ref, cl.bytes_per_cell,
                            cl.mlups >= ref ? "met" : "MISSED"));
        };
        cl_row("plain D3Q19 TRT float", cl_plain, plain);
        cl_row("plain float, port with two buffers", cl_pull, plain);
        cl_row("drop_splash free surface float", cl_splash, free_surface);
        cl_row("free surface, port with two buffers", cl_splash_pull, free_surface);
#else
        throw_no_opencl();
#endif
    }
    return 0;
}

}  // namespace

void register_bench(CLI::App& app, const GlobalOptions& global, CommandAction& action) {
    CLI::App* bench = app.add_subcommand("bench", "benchmarks against the machine's own bounds");
    bench->require_subcommand(1);
    auto o = std::make_shared<BenchOptions>();
    CLI::App* lbm = bench->add_subcommand("lbm", "LBM MLUPs beside the memory-bandwidth roofline");
    lbm->add_option("--size", o->size, "cells per axis (default 128)")->check(CLI::Range(8, 1024));
    lbm->add_option("--repeats", o->repeats, "runs per figure; the median is shown")
        ->check(CLI::Range(1, 100));
    lbm->add_option("--steps", o->steps, "time steps per run (default: about 20 at 128^3)")
        ->check(CLI::NonNegativeNumber);
    lbm->add_option("--scene", o->scene, "free-surface scene (default: golden/drop_splash)");
    lbm->add_option("--backend", o->backend,
                    "reference, or opencl: also the OpenCL port's figures beside the reference's")
        ->check(CLI::IsMember({"reference", "opencl"}));
    lbm->add_option("--device", o->device, "OpenCL device: index or part of its name");
    lbm->add_flag("--scaling", o->scaling,
                  "also a row per size (64^3, 128^3, 256^3) on 1 and on all threads");
    lbm->fallthrough();
    lbm->callback(
        [o, &global, &action] { action = [o, &global] { return bench_lbm(*o, global); }; });
    register_bench_render(*bench, global, action);
    register_bench_stability(*bench, global, action);
}

}  // namespace lbmtrace::cli
