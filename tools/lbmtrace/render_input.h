#pragma once
// What render and ray trace: the fill levels of a snapshot file, or of the scene simulated to a
// step, checked against the scene's grid.
#include <optional>
#include <string>

#include "common/render_settings.h"
#include "common/scene.h"
#include "common/vdb_io.h"
#include "reference/render/volume.h"

namespace lbmtrace::cli {

/// The snapshot in `volume_file`, or the scene simulated (double precision) to `step`.
/// InputError when the file's grid does not match the scene's cells.
/// `full_pipeline`: the simulation runs every stage (--full-pipeline; the same snapshot).
Snapshot fill_snapshot(const Scene& scene, const std::string& volume_file, std::optional<int> step,
                       bool full_pipeline = false);

/// The scene's fill at step 0 straight from the rasterised initial state (what fill_snapshot
/// at step 0 gives, without building a lattice): only the fill and the cell counts are set.
Snapshot initial_fill_snapshot(const Scene& scene);

/// `snapshot`'s fill resampled to `cells` over the same domain: each new cell centre takes the
/// trilinear interpolant of the old cell centres (clamped at the faces), so halving averages
/// 2 x 2 x 2 cells and doubling interpolates between them. Only fill and the counts are set.
Snapshot resample_fill(const Snapshot& snapshot, const glm::ivec3& cells);

/// The liquid volume for the tracer from a snapshot's fill levels; InputError naming the source
/// for a bad value.
template <class T>
render::Volume<T> liquid_volume(const Scene& scene, const RenderSettings& settings,
                                const Snapshot& snapshot, const std::string& volume_file);

}  // namespace lbmtrace::cli
