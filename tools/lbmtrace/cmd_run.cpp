// lbmtrace run: simulate a scene and render it with the CPU reference tracer at step 0 and every
// K steps: DIR/frame_NNNNNN.png (sRGB) and .exr (linear), the snapshots fill_NNNNNN.vdb and
// stats.csv as simulate writes them, and DIR/contact_sheet.png of all frames in order. With
// --backend gpu, the paper's whole pipeline: the simulation in OpenCL (float), each frame by the
// GL tracer from the OpenCL simulation's fill levels (a host copy: the snapshot the run writes).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "common/atomic_file.h"
#include "common/checkpoint_file.h"
#include "common/contact_sheet.h"
#include "common/errors.h"
#include "common/image_io.h"
#include "common/interrupt.h"
#include "common/memory_estimate.h"
#include "common/progress.h"
#include "common/render_settings.h"
#include "common/scene.h"
#include "common/timing.h"
#include "common/vdb_io.h"
#include "reference/lbm/simulation.h"
#include "reference/render/tracer.h"
#include "tools/lbmtrace/checkpointing.h"
#include "tools/lbmtrace/commands.h"
#include "tools/lbmtrace/render_backend.h"
#include "tools/lbmtrace/render_input.h"
#if LBMTRACE_WITH_OPENCL
#include "gpu/cl/lbm_simulation.h"
#endif
#include "tools/lbmtrace/run_outputs.h"

namespace lbmtrace::cli {

namespace {

struct RunOptions {
    std::string scene;
    std::string out;
    std::optional<int> steps;
    std::optional<int> every;
    std::optional<int> cells;
    std::string precision = "float";
    std::string backend = "reference";
    std::optional<int> spp;
    std::optional<int> depth;
    bool strict = false;
    std::string max_memory;
    CheckpointOptions checkpoints;
};

/// Renders snapshots with the double-precision reference tracer (or the GL tracer) and writes
/// each output step.
class FrameWriter {
  public:
    FrameWriter(const Scene& scene, const RenderSettings& settings, std::filesystem::path out,
                int frames, bool gl)
        : scene_(scene), settings_(settings), out_(std::move(out)), frames_(frames), gl_(gl) {}

    /// Writes the snapshot, stats.csv and the frame for the simulation's current step.
    template <class Sim>
    void write(const Sim& sim, double mlups) {
        Stopwatch download;
        const Snapshot snapshot = sim.snapshot();
        handover_.snapshot_seconds += download.seconds();
        const std::string step = fmt::format("{:06d}", sim.steps_done());
        csv_ += stats_csv_row(sim.stats(), mlups);
        write_snapshot(out_ / ("fill_" + step + ".vdb"), snapshot);
        write_file_atomically(out_ / "stats.csv", csv_);

        Stopwatch clock;
        Image frame;
        if (gl_) {
            std::vector<float> values;
            Stopwatch convert;
            if (settings_.needs_liquid_tracing())
                values = liquid_volume<float>(scene_, settings_, snapshot, "").values();
            handover_.convert_seconds += convert.seconds();
            GpuFrame gpu_frame = render_gl_frame(settings_, values, "");
            handover_.upload_seconds += gpu_frame.upload_seconds;
            frame = std::move(gpu_frame.image);
        } else {
            std::optional<render::Volume<double>> volume;
            if (settings_.needs_liquid_tracing())
                volume.emplace(liquid_volume<double>(scene_, settings_, snapshot, ""));
            const render::Tracer<double> tracer(settings_, std::move(volume));
            frame = tracer.render();
        }
        render_seconds_ += clock.seconds();
        write_image(out_ / ("frame_" + step + ".png"), frame);
        write_image(out_ / ("frame_" + step + ".exr"), frame);
        // Only the shrunk tile is kept for the contact sheet, so long runs stay small.
        if (!layout_)
            layout_ = contact_sheet_layout(frames_, frame.width, frame.height, sheet_options_);
        tiles_.push_back(resize_box(frame, layout_->tile_width, layout_->tile_height));
        ++written_;
    }

    int frames_this_run() const { return written_; }

    /// Writes contact_sheet.png of every frame so far; returns its path.
    std::filesystem::path write_contact_sheet() const {
        const std::filesystem::path path = out_ / "contact_sheet.png";
        write_image(path, contact_sheet(tiles_, sheet_options_));
        return path;
    }

    /// What a checkpoint needs to go on writing: stats.csv so far and the contact sheet's tiles.
    void save(CheckpointSections& sections) const {
        sections.put_bytes("outputs.stats_csv", csv_);
        std::vector<std::int32_t> sizes;
        std::vector<float> pixels;
        for (const Image& tile : tiles_) {
            sizes.insert(sizes.end(), {tile.width, tile.height, tile.channels});
            pixels.insert(pixels.end(), tile.pixels.begin(), tile.pixels.end());
        }
        sections.put_vector("outputs.tile_sizes", sizes);
        sections.put_vector("outputs.tile_pixels", pixels);
    }
    /// Puts back what save() stored and rewrites stats.csv as it was at the checkpoint.
    void restore(const CheckpointSections& sections) {
        csv_ = sections.bytes("outputs.stats_csv");
        const auto sizes = sections.get_vector<std::int32_t>("outputs.tile_sizes");
        const auto pixels = sections.get_vector<float>("outputs.tile_pixels");
        tiles_.clear();
        std::size_t at = 0;
        for (std::size_t i = 0; i + 2 < sizes.size(); i += 3) {
            Image tile{sizes[i], sizes[i + 1], sizes[i + 2], {}};
            const std::size_t n = std::size_t(tile.width) * tile.height * tile.channels;
            if (tile.width < 1 || tile.height < 1 || tile.channels < 1 || n > pixels.size() - at)
                throw InputError(fmt::format(
                    "checkpoint {}: tile {} of {}x{}x{} does not fit the {} stored pixels",
                    sections.source, i / 3, tile.width, tile.height, tile.channels, pixels.size()));
            tile.pixels.assign(pixels.begin() + at, pixels.begin() + at + n);
            at += n;
            tiles_.push_back(std::move(tile));
        }
        if (sizes.size() % 3 != 0 || at != pixels.size())
            throw InputError(fmt::format("checkpoint {}: the tiles do not add up to the pixels",
                                         sections.source));
        write_file_atomically(out_ / "stats.csv", csv_);
    }

    int frames_written() const { return int(tiles_.size()); }
    double render_seconds() const { return render_seconds_; }

    /// The gpu backend's hand-over of each frame's fill levels from the OpenCL simulation to the
    /// GL renderer, a host copy, summed over the frames this process wrote: the state's download
    /// into a snapshot (all fields: the snapshot files need them too), the fill as the renderer's
    /// floats, and the GL buffer's upload.
    struct Handover {
        double snapshot_seconds = 0, convert_seconds = 0, upload_seconds = 0;
    };
    const Handover& handover() const { return handover_; }

  private:
    const Scene& scene_;
    const RenderSettings& settings_;
    std::filesystem::path out_;
    int frames_;
    ContactSheetOptions sheet_options_;
    std::optional<ContactSheetLayout> layout_;
    std::string csv_ = stats_csv_header();
    std::vector<Image> tiles_;
    double render_seconds_ = 0.0;
    Handover handover_;
    int written_ = 0;  ///< frames this process wrote (not restored from a checkpoint)
    bool gl_ = false;
};

/// `handover_note`: for the gpu backend, what the OpenCL device says about cl_khr_gl_sharing.
template <class Sim>
int run(Sim& sim, const Scene& scene, const RenderSettings& settings, const RunOptions& o,
        const GlobalOptions& g, const std::string& handover_note = "") {
    const int steps = o.steps.value_or(scene.steps);
    const int every = o.every.value_or(scene.output_every);
    const std::filesystem::path out = output_folder(o.checkpoints, o.out, o.out);
    // The output steps: 0, every K, and the last.
    const int frames = 1 + steps / every + (steps % every != 0 ? 1 : 0);
    const bool gpu = o.backend == "gpu";
    if (g.verbose) {
        fmt::print(stderr, "scene {} ({}x{}x{} cells, {} precision, tau {:.6g})\n", scene.name,
                   scene.cells.x, scene.cells.y, scene.cells.z, o.precision, scene.physics.tau);
        fmt::print(stderr, "simulation {}", describe(sim.plan()));
        fmt::print(stderr, "{}", describe(plan_render(settings, true, g.full_pipeline)));
        fmt::print(
            stderr, "{} frames of {}x{}, {} spp, depth {} ({})\n", frames, settings.camera.width,
            settings.camera.height, settings.camera.samples_per_pixel, settings.tracer.max_depth,
            gpu ? "simulated in OpenCL, rendered by the GL tracer" : "double-precision tracer");
    }

    const std::string settings_text =
        fmt::format("steps {} every {} spp {} depth {}", steps, every,
                    settings.camera.samples_per_pixel, settings.tracer.max_depth);
    RunCheckpoints checkpoints(
        out, checkpoint_identity("run", scene, o.precision, o.backend, settings_text),
        o.checkpoints.every);
    FrameWriter writer(scene, settings, out, frames, gpu);
    // Everything is checked before anything is written: a refused checkpoint changes nothing.
    const bool resumed = resume_or_start(checkpoints, o.checkpoints, out, scene.name, g.quiet,
                                         [&](const Checkpoint& checkpoint) {
                                             sim.restore_state(checkpoint.sections);
                                             writer.restore(checkpoint.sections);
                                         });
    if (!resumed) writer.write(sim, 0.0);

    const double cells = double(sim.shape().interior_cells());
    const std::int64_t first_step = sim.steps_done();
    Stopwatch total;
    double simulate_seconds = 0.0;
    const InterruptRequests interrupts;
    const int signal = step_with_outputs(
        sim, steps, every, "run " + scene.name, !g.quiet,
        [&](double mlups, double seconds) {
            simulate_seconds += seconds;
            writer.write(sim, mlups);
        },
        [&](bool stopping) {
            if (!checkpoints.due(sim.steps_done(), stopping)) return;
            CheckpointSections sections;
            sim.save_state(sections);
            writer.save(sections);
            checkpoints.write(sim.steps_done(), std::move(sections));
        });
    // Interrupted or not, the contact sheet shows every frame written so far.
    const std::filesystem::path sheet = writer.write_contact_sheet();
    if (signal != 0) return report_interrupted(signal, sim.steps_done(), checkpoints, out);
    const std::int64_t stepped = steps - first_step;
    if (!g.quiet) {
        fmt::print(
            "{}: {} steps in {:.1f} s ({:.1f} MLUPs simulating), {} frames of {}x{} rendered in "
            "{:.1f} s ({:.0f} ms each)\n",
            scene.name, stepped, total.seconds(),
            cells * stepped / std::max(simulate_seconds, 1e-9) / 1e6, writer.frames_written(),
            settings.camera.width, settings.camera.height, writer.render_seconds(),
            writer.render_seconds() / writer.frames_written() * 1e3);
        if (gpu && writer.frames_this_run() > 0) {
            const auto& h = writer.handover();
            const double n = writer.frames_this_run();
            fmt::print(
                "hand-over OpenCL to GL by host copy, per frame: state to a snapshot {:.1f} ms, "
                "fill to floats {:.1f} ms, GL upload {:.1f} ms ({})\n",
                h.snapshot_seconds / n * 1e3, h.convert_seconds / n * 1e3,
                h.upload_seconds / n * 1e3, handover_note);
        }
        fmt::print("frames, snapshots and stats.csv in {}\n", out.string());
        fmt::print("contact sheet: {}\n", sheet.string());
    }
    return 0;
}

int run_command(const RunOptions& o, const GlobalOptions& g) {
    // Everything is checked before the output folder is made, so bad input writes nothing.
    if (o.depth && (*o.depth < 1 || *o.depth > max_tracer_depth)) {
        throw InputError(fmt::format(
            "--depth {}: must be 1 to {} (the camera ray is level 1; 0 would trace nothing)",
            *o.depth, max_tracer_depth));
    }
    if (o.spp && (*o.spp < 1 || *o.spp > max_samples_per_pixel)) {
        throw InputError(fmt::format("--spp {}: must be 1 to {}", *o.spp, max_samples_per_pixel));
    }
    if (o.out.empty() && o.checkpoints.resume.empty())
        throw InputError("run: --out is required (or --resume with the folder of a run)");
    Scene scene = load_scene(o.scene);
    if (o.cells) scene = rescale(scene, *o.cells);
    RenderSettings settings = parse_render_settings(scene);
    if (o.spp) settings.camera.samples_per_pixel = *o.spp;
    if (o.depth) settings.tracer.max_depth = *o.depth;
    settings.full_pipeline = g.full_pipeline;
    MemoryEstimate memory;
    add_lattice(memory, scene, o.precision == "double" ? 8 : 4);
    add_snapshot(memory, scene);
    // The reference's frames use the double-precision tracer, the GL tracer float.
    add_render(memory, scene, settings, o.backend == "gpu" ? 4 : 8);
    check_memory(scene, memory, o.max_memory.empty() ? 0 : parse_memory_size(o.max_memory));
    lbm::SimulationOptions options = plausibility_options(o.strict);
    options.full_pipeline = g.full_pipeline;
    if (o.backend == "gpu") {
        if (o.precision != "float")
            throw InputError(
                fmt::format("--precision {}: the gpu backend simulates in float "
                            "only (OpenCL)",
                            o.precision));
#if LBMTRACE_WITH_OPENCL
        check_render_backend("gl", "", "");
        gpu::ClSimulation sim(scene, options, "");
        // The buffer-sharing path (clCreateFromGLBuffer) is not written: no device here offers
        // it, so it could not be tested; the note says whether this one would.
        const std::string note =
            sim.device().has_extension("cl_khr_gl_sharing")
                ? fmt::format("{} offers cl_khr_gl_sharing; lbmtrace does not use it yet",
                              sim.device().device)
                : fmt::format("{} offers no cl_khr_gl_sharing", sim.device().device);
        return run(sim, scene, settings, o, g, note);
#else
        throw_no_opencl();
#endif
    }
    if (o.precision == "double") {
        lbm::Simulation<double> sim(scene, options);
        return run(sim, scene, settings, o, g);
    }
    lbm::Simulation<float> sim(scene, options);
    return run(sim, scene, settings, o, g);
}

}  // namespace

void register_run(CLI::App& app, const GlobalOptions& global, CommandAction& action) {
    auto o = std::make_shared<RunOptions>();
    CLI::App* sub = app.add_subcommand(
        "run", "simulate and render every K steps; frames, snapshots and a contact sheet");
    sub->add_option("scene", o->scene, "scene file (JSON)")->required();
    sub->add_option("--out", o->out, "output folder (required unless --resume names it)");
    sub->add_option("--steps", o->steps, "time steps (default: the scene's)")
        ->check(CLI::NonNegativeNumber);
    sub->add_option("--every", o->every, "render every K steps (default: the scene's)")
        ->check(CLI::PositiveNumber);
    sub->add_option("--cells", o->cells,
                    "rescale to N cells on the longest axis (same Froude and Reynolds numbers)")
        ->check(CLI::Range(2, 4096));
    sub->add_option("--precision", o->precision, "simulation precision: float or double")
        ->check(CLI::IsMember({"float", "double"}));
    sub->add_option("--backend", o->backend,
                    "reference (CPU simulation, double-precision tracer) or gpu (simulation in "
                    "OpenCL, frames by the GL tracer: the paper's pipeline; devices from "
                    "$LBMTRACE_CL_DEVICE and $LBMTRACE_GL_DEVICE)")
        ->check(CLI::IsMember({"reference", "gpu"}));
    sub->add_option("--spp", o->spp, "samples per pixel (default: the scene's)");
    sub->add_option("--depth", o->depth, "max tracer depth, 1 to 32 (camera ray = level 1)");
    sub->add_flag("--strict", o->strict,
                  "stop with exit 3 when the flow leaves the scene's plausible range (otherwise "
                  "a warning)");
    sub->add_option("--max-memory", o->max_memory, max_memory_help);
    add_checkpoint_options(*sub, o->checkpoints);
    sub->callback(
        [o, &global, &action] { action = [o, &global] { return run_command(*o, global); }; });
}

}  // namespace lbmtrace::cli
