#include "tools/lbmtrace/frame_render.h"

#include <optional>

#include "common/timing.h"
#include "tools/lbmtrace/render_input.h"

namespace lbmtrace::cli {

namespace {

template <class T>
FrameResult render_in(const Scene& scene, const RenderSettings& settings, const Snapshot& snapshot,
                      const std::string& source) {
    FrameResult out;
    std::optional<render::Volume<T>> volume;
    Stopwatch prepare;
    if (settings.needs_liquid_tracing())
        volume.emplace(liquid_volume<T>(scene, settings, snapshot, source));
    const render::Tracer<T> tracer(settings, std::move(volume));
    out.prepare_seconds = prepare.seconds();
    Stopwatch trace;
    out.image = tracer.render(&out.stats);
    out.trace_seconds = trace.seconds();
    out.surface = tracer.surface_stats();
    return out;
}

}  // namespace

const char* precision_name(Precision precision) {
    return precision == Precision::single ? "float" : "double";
}

FrameResult render_frame(const Scene& scene, const RenderSettings& settings,
                         const Snapshot& snapshot, const std::string& source, Precision precision) {
    if (precision == Precision::single) return render_in<float>(scene, settings, snapshot, source);
    return render_in<double>(scene, settings, snapshot, source);
}

}  // namespace lbmtrace::cli
