#pragma once
// The stability map: which runs of two small stiff scenes (a lid-driven cavity and a drop into a
// pool) stay stable, per collision model, tau and drive (lid speed or gravity). `lbmtrace bench
// stability` measures it into golden/stability/, the stability test holds cases to it and
// `lbmtrace check` places a scene on it.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "common/scene.h"

namespace lbmtrace::lbm {

/// The two map scenes. `lid`: 24 x 24 x 1 all-liquid cavity, lid (y+) moving along x, walls
/// elsewhere, z periodic. `drop`: 20^3 walled box, pool 5 cells deep, a drop of radius 3 with
/// its centre 13 cells up, gravity along -y.
enum class MapScene { lid, drop };

/// One point of the map. `drive` is the lid speed (lid) or |gravity| (drop), lattice units.
struct MapCase {
    MapScene scene = MapScene::lid;
    CollisionModel collision = CollisionModel::bgk;
    double tau = 0.6;
    double drive = 0.0;
};

/// What a map run did. `stable`: it ran all its steps and never left the scene's plausible
/// range; `implausible`: it ran all its steps, finite, but some step left the plausible range
/// (garbage; `simulate --strict` stops there); `unstable`: InstabilityError (exit 3).
enum class MapOutcome { stable, implausible, unstable };

struct MapResult {
    MapCase point;
    int steps = 0;  ///< steps asked for
    MapOutcome outcome = MapOutcome::stable;
    std::int64_t stopped_at = 0;         ///< step of the InstabilityError (unstable), else steps
    std::int64_t first_implausible = 0;  ///< first step outside the plausible range, 0: none
    double max_velocity = 0;             ///< largest max |u| seen (checked every step)
    double max_mass_drift = 0;           ///< largest |relative mass drift| seen
    std::string message;                 ///< the InstabilityError's text (unstable only)
};

/// The parameter grid the committed map covers.
const std::vector<double>& map_taus();
const std::vector<double>& map_lid_speeds();
const std::vector<double>& map_gravities();
/// Steps each map scene runs (the lid spins up, the drop falls and splashes).
int map_steps(MapScene scene);
/// Cells along the map scene's longest axis (24 lid, 20 drop).
int map_size(MapScene scene);

/// Every point of the map, scene by scene, model by model, tau by tau, drive by drive.
std::vector<MapCase> map_cases();
/// The scene of a map point (float precision is what the map measures).
Scene map_scene(const MapCase& point);
/// Runs one map point in float with the plausibility check counting, not stopping.
MapResult run_map_case(const MapCase& point, int steps = 0);

const char* map_scene_name(MapScene scene);
const char* map_outcome_name(MapOutcome outcome);

/// The map as CSV (header line, one row per point) and back; InputError naming the file and
/// line for a malformed table.
void write_map_csv(const std::filesystem::path& file, const std::vector<MapResult>& rows);
std::vector<MapResult> read_map_csv(const std::filesystem::path& file);
/// The map as a small SVG: one panel per scene and model, tau across, drive up, one coloured
/// square per point.
void write_map_svg(const std::filesystem::path& file, const std::vector<MapResult>& rows);

/// Where a scene sits on the map: the map scene it resembles, its tau, and its drive brought
/// to the map scene's size (lid speed as is; gravity times the scene's height over the map's,
/// the acoustic scaling that rescale() applies).
struct MapPlacement {
    MapScene scene = MapScene::lid;
    double tau = 0, drive = 0;
    /// The map point that bounds the scene from the unstable side: the largest map tau <= the
    /// scene's and the smallest map drive >= the scene's. Empty when the scene lies off the map
    /// (tau below the smallest, drive above the largest).
    std::optional<MapResult> bounding;
    std::string note;  ///< why there is no bounding point, or which one it is
};
MapPlacement place_on_map(const Scene& scene, const std::vector<MapResult>& map);

}  // namespace lbmtrace::lbm
