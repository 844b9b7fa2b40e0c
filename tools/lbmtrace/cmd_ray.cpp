// lbmtrace ray: one pixel sample's path through the CPU reference tracer, step by step
// (ray_recorder.h): each dual cell with its t range and corner values, roots, hits, normals,
// Fresnel terms, reflected and refracted rays, floor hits, the throughput and the radiance.
// Readable by a person; --json prints one ray_log.h event per line.
#include <cstdio>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

#include "common/errors.h"
#include "common/ray_log.h"
#include "common/render_settings.h"
#include "common/scene.h"
#include "common/vdb_io.h"
#include "reference/render/ray_recorder.h"
#include "reference/render/tracer.h"
#include "tools/lbmtrace/commands.h"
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
    std::string precision = "double";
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

template <class T>
int trace_ray(const Scene& scene, const RenderSettings& settings, const RayOptions& o, int px,
              int py) {
    std::optional<render::Volume<T>> volume;
    if (settings.needs_liquid_tracing()) {
        const Snapshot snapshot = fill_snapshot(scene, o.volume, o.step);
        volume.emplace(liquid_volume<T>(scene, settings, snapshot, o.volume));
    }
    const render::Tracer<T> tracer(settings, std::move(volume));
    const render::RayRecorder<T> recorder(tracer);
    const render::RayRecording recording = recorder.record(px, py, o.sample);
    if (o.json) {
        for (const RayEvent& e : recording.events) fmt::print("{}\n", ray_event_json(e));
        return 0;
    }
    fmt::print("{}: pixel ({}, {}) sample {} of {}, {}x{}, depth {}, {}{}\n", scene.name, px, py,
               o.sample, settings.camera.samples_per_pixel, settings.camera.width,
               settings.camera.height, settings.tracer.max_depth, o.precision,
               tracer.liquid() ? "" : ", liquid not traced (IOR 1, no absorption)");
    fmt::print("{}", format_ray_log(recording.events));
    fmt::print("sample radiance ({:.9g}, {:.9g}, {:.9g}) from {} events\n", recording.radiance.x,
               recording.radiance.y, recording.radiance.z, recording.events.size());
    return 0;
}

int run_ray(const RayOptions& o) {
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
    if (o.precision == "float") return trace_ray<float>(scene, settings, o, px, py);
    return trace_ray<double>(scene, settings, o, px, py);
}

}  // namespace

void register_ray(CLI::App& app, const GlobalOptions& /*global*/, CommandAction& action) {
    auto o = std::make_shared<RayOptions>();
    CLI::App* sub = app.add_subcommand("ray", "trace one pixel's ray step by step");
    sub->add_option("scene", o->scene, "scene file (JSON)")->required();
    sub->add_option("--volume", o->volume, "snapshot file (.vdb) whose fill grid to trace");
    sub->add_option("--step", o->step, "simulate N steps and trace (0: the initial state)");
    sub->add_option("--pixel", o->pixel, "the pixel X,Y (0,0: top left)")->required();
    sub->add_option("--sample", o->sample, "which of the pixel's samples (default 0)");
    sub->add_option("--depth", o->depth, "max tracer depth, 1 to 32 (camera ray = level 1)");
    sub->add_flag("--json", o->json, "one JSON event per line");
    sub->add_option("--precision", o->precision, "tracer precision: float or double")
        ->check(CLI::IsMember({"float", "double"}));
    sub->callback([o, &action] { action = [o] { return run_ray(*o); }; });
}

}  // namespace lbmtrace::cli
