#pragma once
// One frame of a stored volume with given render settings (any method, float or double): what
// golden, report and bench render share.
#include <string>

#include "common/image_io.h"
#include "common/render_settings.h"
#include "common/scene.h"
#include "common/vdb_io.h"
#include "reference/render/tracer.h"

namespace lbmtrace::cli {

enum class Precision { single, dual };  ///< float, double

const char* precision_name(Precision precision);

/// What a frame took: preparation (the Tracer's construction: min/max grid, mesh extraction
/// and BVH build, photon map) and tracing.
struct FrameResult {
    Image image;
    double prepare_seconds = 0.0;  ///< the whole Tracer construction
    double trace_seconds = 0.0;    ///< render(): the frame's rays
    render::RenderStats stats;
    render::SurfaceStats surface;
};

/// Renders `snapshot`'s fill levels (named `source` in errors) with `settings`.
FrameResult render_frame(const Scene& scene, const RenderSettings& settings,
                         const Snapshot& snapshot, const std::string& source, Precision precision);

}  // namespace lbmtrace::cli
