#include "tools/lbmtrace/golden_frames.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "common/errors.h"

namespace lbmtrace::cli {

const std::vector<GoldenScene>& golden_scenes() {
    static const std::vector<GoldenScene> scenes = {
        {"drop_splash", {500, 700}},
        {"dam_break", {600}},
        {"gas_bubble", {600}},
        {"sphere", {0}},
    };
    return scenes;
}

const std::vector<FrameKind>& frame_kinds() {
    static const std::vector<FrameKind> kinds = {
        {"trace", SurfaceMethod::trace, 1, true},
        {"cast", SurfaceMethod::cast, 1, false},
        {"mesh", SurfaceMethod::mesh, 1, false},
        {"look", SurfaceMethod::trace, 4, true},
    };
    return kinds;
}

const FrameKind& frame_kind_named(const std::string& name, const std::filesystem::path& meta) {
    for (const FrameKind& kind : frame_kinds())
        if (kind.name == name) return kind;
    throw InputError(fmt::format("{}: unknown frame kind '{}'", meta.string(), name));
}

RenderSettings golden_frame_settings(const Scene& scene, const FrameKind& kind) {
    Scene copy = scene;
    if (kind.caustics) {
        const nlohmann::json* caustics = copy.render.is_object() && copy.render.contains("caustics")
                                             ? &copy.render["caustics"]
                                             : nullptr;
        if (!caustics || *caustics == "off")
            copy.render["caustics"] = {{"photons", golden_photons},
                                       {"resolution", golden_caustic_resolution}};
    } else {
        copy.render["caustics"] = "off";
    }
    RenderSettings settings = parse_render_settings(copy);
    settings.tracer.method = kind.method;
    settings.tracer.cast_step = golden_cast_step;
    settings.tracer.cast_bisection = 0;
    settings.tracer.mesh_refine = 1;
    settings.camera.samples_per_pixel = kind.samples;
    return settings;
}

}  // namespace lbmtrace::cli
