#include "tools/lbmtrace/frame_render.h"

#include <optional>

#include "common/timing.h"
#include "tools/lbmtrace/render_input.h"

namespace lbmtrace::cli {

namespace {

template <class T>
std::vector<Hit> camera_first_hits(const render::Tracer<T>& tracer) {
    const Camera& camera = tracer.camera();
    std::vector<Hit> hits;
    hits.reserve(std::size_t(camera.width()) * camera.height());
    for (int y = 0; y < camera.height(); ++y)
        for (int x = 0; x < camera.width(); ++x)
            hits.push_back(tracer.first_hit(camera.primary_ray(x, y, 0)));
    return hits;
}

template <class T>
FrameResult render_in(const Scene& scene, const RenderSettings& settings, const Snapshot& snapshot,
                      const std::string& source, const FrameOptions& options) {
    FrameResult out;
    std::vector<double> prepare, trace, extract, bvh;
    for (int run = 0; run < std::max(1, options.runs); ++run) {
        std::optional<render::Volume<T>> volume;
        Stopwatch prepare_watch;
        if (settings.needs_liquid_tracing())
            volume.emplace(liquid_volume<T>(scene, settings, snapshot, source));
        const render::Tracer<T> tracer(settings, std::move(volume));
        prepare.push_back(prepare_watch.seconds());
        render::RenderStats stats;
        Stopwatch trace_watch;
        Image image = tracer.render(&stats);
        trace.push_back(trace_watch.seconds());
        extract.push_back(tracer.surface_stats().mesh.extraction.extract_seconds);
        bvh.push_back(tracer.surface_stats().mesh.bvh_seconds);
        if (run > 0) continue;
        out.image = std::move(image);
        out.stats = stats;
        out.surface = tracer.surface_stats();
        if (options.first_hits) out.first_hits = camera_first_hits(tracer);
    }
    out.prepare_seconds = median(prepare);
    out.trace_seconds = median(trace);
    out.surface.mesh.extraction.extract_seconds = median(extract);
    out.surface.mesh.bvh_seconds = median(bvh);
    return out;
}

}  // namespace

FrameResult render_frame(const Scene& scene, const RenderSettings& settings,
                         const Snapshot& snapshot, const std::string& source, Precision precision,
                         const FrameOptions& options) {
    if (precision == Precision::single)
        return render_in<float>(scene, settings, snapshot, source, options);
    return render_in<double>(scene, settings, snapshot, source, options);
}

}  // namespace lbmtrace::cli
