#pragma once
// One frame of a stored volume with given render settings (any method, float or double), timed
// over one or more runs: what golden, report and bench render share.
#include <string>
#include <vector>

#include "common/image_io.h"
#include "common/render_settings.h"
#include "common/scene.h"
#include "common/vdb_io.h"
#include "reference/render/tracer.h"

namespace lbmtrace::cli {

enum class Precision { single, dual };  ///< float, double

struct FrameOptions {
    int runs = 1;             ///< timed runs (>= 1); the times are their medians
    bool first_hits = false;  ///< also record what each pixel's camera ray hits first
};

/// A frame and what it took: preparation (the Tracer's construction: min/max grid, mesh
/// extraction and BVH build, photon map) and tracing.
struct FrameResult {
    Image image;                   ///< the first run's (every run renders the same)
    double prepare_seconds = 0.0;  ///< the whole Tracer construction, median of the runs
    double trace_seconds = 0.0;    ///< render(): the frame's rays, median of the runs
    render::RenderStats stats;     ///< the first run's
    /// The first run's, with the mesh extraction and BVH times the medians of the runs.
    render::SurfaceStats surface;
    /// With FrameOptions::first_hits: the first hit of sample 0 of each pixel, row by row.
    std::vector<Hit> first_hits;
};

/// Renders `snapshot`'s fill levels (named `source` in errors) with `settings`.
FrameResult render_frame(const Scene& scene, const RenderSettings& settings,
                         const Snapshot& snapshot, const std::string& source, Precision precision,
                         const FrameOptions& options = {});

}  // namespace lbmtrace::cli
