#pragma once
// The one Embree adapter (Debian ships Embree 3.13): the device and its error record, the
// renderer's scene, and the mesh BVH queries. No other file calls Embree or includes its
// headers; the Embree 4 differences (rtcIntersect1 arguments) are in embree_adapter.cpp.
//
// The renderer's Embree scene: the chessboard floor, opaque boxes (table, tank walls,
// obstacles) and the liquid volume's box as one user geometry, so one rtcIntersect1 returns the
// nearest of floor, boxes and liquid, whether the ray starts inside the liquid or outside.
// The liquid's intersection is the caller's (the DDA tracer): Embree only orders it against the
// other surfaces.
//
// Embree works in float. Queries take double rays; a floor or box hit's t is recomputed in double
// from the face's own plane, and a liquid hit is returned exactly as the callback gave it.
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "common/ray_log.h"  // HitKind
#include "common/render_settings.h"

struct RTCDeviceTy;  // Embree's opaque device type; RTCDevice is RTCDeviceTy*.

namespace lbmtrace {

// ---- The device ------------------------------------------------------------------------------

/// An error Embree reported (invalid argument, out of memory, unsupported CPU, ...).
class EmbreeError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

/// Owns an Embree device. Errors Embree reports through its callback are recorded (a callback
/// must not throw through Embree's C frames) and thrown by check().
class EmbreeDevice {
  public:
    /// `config` is Embree's device configuration string, e.g. "verbose=1". Leave out "threads=":
    /// with TBB, Embree turns it into a process-wide tbb::global_control.
    /// Throws EmbreeError if the device cannot be created.
    explicit EmbreeDevice(const std::string& config = "");
    ~EmbreeDevice();
    EmbreeDevice(EmbreeDevice&&) noexcept;
    EmbreeDevice& operator=(EmbreeDevice&&) noexcept;
    EmbreeDevice(const EmbreeDevice&) = delete;
    EmbreeDevice& operator=(const EmbreeDevice&) = delete;

    /// The RTCDevice, for the adapter's other files.
    RTCDeviceTy* handle() const;
    /// Throws EmbreeError naming `what` and the first error recorded since the last check (and
    /// how many followed), then clears the record. Does nothing if none was recorded.
    void check(const std::string& what) const;
    /// The first error recorded since the last check, or "" if none.
    std::string pending_error() const;

  private:
    struct State;
    std::unique_ptr<State> state_;
};

/// The Embree library version at run time, e.g. "3.13.5".
std::string embree_version();

// ---- The scene -------------------------------------------------------------------------------

/// A ray origin + t * direction over [t_min, t_max]; the direction need not be a unit vector
/// (t is the ray's own parameter). t_min >= 0 (Embree's tnear).
struct SceneRay {
    glm::dvec3 origin{0.0};
    glm::dvec3 direction{0.0, 0.0, 1.0};
    double t_min = 0.0;
    double t_max = std::numeric_limits<double>::infinity();

    glm::dvec3 at(double t) const { return origin + t * direction; }
};

/// What the liquid callback found on its ray.
struct LiquidHit {
    double t = 0.0;
    glm::dvec3 normal{0.0};      ///< as the callback computed it; the scene passes it on as is
    bool starts_inside = false;  ///< the ray's start was in the liquid
};

/// The liquid's intersection: the first hit of origin + t * direction in [t_near, t_far], or
/// nullopt. The ray is the query's own (world space, double). Called from many threads at once.
using LiquidIntersector = std::function<std::optional<LiquidHit>(
    const glm::dvec3& origin, const glm::dvec3& direction, double t_near, double t_far)>;

/// The floor quad: y = height over [min, max] in x (component 0) and z (component 1).
struct FloorQuad {
    double height = 0.0;
    glm::dvec2 min{0.0};
    glm::dvec2 max{1.0};
};

/// An opaque axis-aligned box with the caller's id and colour index, returned with its hits.
struct SceneBox {
    glm::dvec3 min{0.0};
    glm::dvec3 max{1.0};
    int id = 0;
    int color_index = 0;
};

/// Everything the scene holds; each part optional (no floor, no boxes, no liquid).
struct SceneGeometry {
    std::optional<FloorQuad> floor;
    std::vector<SceneBox> boxes;
    /// The liquid volume's box [min, max]; the callback's hits must lie inside it.
    std::optional<std::pair<glm::dvec3, glm::dvec3>> liquid_box;
};

/// The geometry of a render section: the board over its extent, box i with id and colour index
/// i, and the volume's box (when it has cells).
SceneGeometry scene_geometry(const RenderSettings& settings);

/// The nearest surface a ray meets.
struct Hit {
    HitKind kind = HitKind::none;
    double t = std::numeric_limits<double>::infinity();
    glm::dvec3 position{0.0};
    /// Floor and box: the face's geometric normal, facing against the ray (dot < 0). Liquid:
    /// the callback's normal.
    glm::dvec3 normal{0.0};
    int box_id = -1;             ///< SceneBox::id of a box hit, else -1
    int color_index = -1;        ///< SceneBox::color_index of a box hit, else -1
    bool starts_inside = false;  ///< liquid hit: the ray started in the liquid

    bool hit() const { return kind != HitKind::none; }
};

/// Whether a shadow ray that meets the liquid is blocked by it.
enum class LiquidShadow {
    transparent,  ///< the liquid is not tested (the callback is not called)
    opaque,       ///< blocked where the liquid callback reports a hit before t_max
};

/// A committed Embree scene of floor, boxes and liquid box. Queries are const and may run on
/// many threads at once (the callback must allow that). The device must outlive the scene.
class EmbreeScene {
  public:
    /// Builds and commits the scene. Throws EmbreeError if Embree reports an error, or
    /// std::invalid_argument for a box with max <= min, a floor with max <= min, or a liquid box
    /// without a callback.
    EmbreeScene(const EmbreeDevice& device, const SceneGeometry& geometry,
                LiquidIntersector liquid = {});
    ~EmbreeScene();
    EmbreeScene(EmbreeScene&&) noexcept;
    EmbreeScene& operator=(EmbreeScene&&) noexcept;
    EmbreeScene(const EmbreeScene&) = delete;
    EmbreeScene& operator=(const EmbreeScene&) = delete;

    /// The nearest hit in [ray.t_min, ray.t_max] of floor, boxes and liquid.
    Hit intersect(const SceneRay& ray) const;
    /// As intersect, with `liquid` in place of the scene's callback for this query (the ray
    /// debugger's recording intersector, say).
    Hit intersect(const SceneRay& ray, const LiquidIntersector& liquid) const;
    /// Whether anything blocks the ray over [ray.t_min, t_max] (shadow rays).
    bool occluded(const SceneRay& ray, double t_max,
                  LiquidShadow liquid = LiquidShadow::transparent) const;

    const SceneGeometry& geometry() const;

  private:
    struct State;
    std::unique_ptr<State> state_;
};

/// The nearest triangle a ray meets in an EmbreeMeshScene: Embree's float t (the caller may
/// recompute it in double from the triangle) and barycentrics, point = (1-u-v) p0 + u p1 + v p2.
struct MeshHit {
    double t = 0.0;
    unsigned triangle = 0;
    double u = 0.0, v = 0.0;
};

/// An indexed triangle mesh alone in its own committed Embree scene (robust traversal): the
/// `mesh` baseline's liquid surface. Building it is the BVH build that the baseline's time
/// counts. Queries are const and thread-safe; the device must outlive the scene.
class EmbreeMeshScene {
  public:
    /// Throws std::invalid_argument for an index past the vertices, EmbreeError on Embree
    /// failure. An empty mesh is a scene that nothing hits.
    EmbreeMeshScene(const EmbreeDevice& device, const std::vector<glm::vec3>& positions,
                    const std::vector<glm::uvec3>& triangles);
    ~EmbreeMeshScene();
    EmbreeMeshScene(EmbreeMeshScene&&) noexcept;
    EmbreeMeshScene& operator=(EmbreeMeshScene&&) noexcept;
    EmbreeMeshScene(const EmbreeMeshScene&) = delete;
    EmbreeMeshScene& operator=(const EmbreeMeshScene&) = delete;

    /// The nearest triangle over [ray.t_min, ray.t_max], or nullopt.
    std::optional<MeshHit> intersect(const SceneRay& ray) const;

  private:
    struct State;
    std::unique_ptr<State> state_;
};

}  // namespace lbmtrace
