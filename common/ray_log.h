#pragma once
// The single-ray debugger's event log (DESIGN.md, "Single-ray debugging"): one pixel sample's
// path through a tracer as a flat list of events, in the order the tracer takes its steps. The
// format is shared by every tracer (the CPU reference's Tracer<T>::record, the OpenCL port's
// ClRenderer::record), so two logs of the same pixel can be compared event by event.
//
// One struct serves every kind; each kind carries the fields listed in ray_event_fields() and
// leaves the others at their defaults. Positions and directions are world space; t is the ray's
// own parameter (the same in world and cell coordinates, see liquid_intersector.h); dual cells
// and their corners are those of volume.h. `throughput` is the weight the ray's radiance gets in
// the pixel: the product of the Fresnel factors and the absorption of the segments before it.
//
// Two text forms: format_ray_event() for a person (one line, indented by level) and
// ray_event_json() / parse_ray_event_json() for machines (one JSON object per line, holding
// "kind", "level" and the kind's fields; numbers round-trip exactly, non-finite ones are
// written as the strings "inf", "-inf" and "nan").
#include <array>
#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <glm/vec3.hpp>

namespace lbmtrace {

/// What a ray met: the kinds both tracers name in `contact` and `hit` events.
enum class HitKind { none, floor, box, liquid };
const char* hit_kind_name(HitKind kind);

enum class RayEventKind {
    camera_ray,  ///< pixel, sample, origin, direction, throughput (1)
    dual_cell,   ///< cell, t_in, t_out, corners, candidate (corner range holds the iso value)
    root,        ///< cell, t, detail (how it was found: at_start, crossing, tangent)
    liquid_hit,  ///< t, position, inside (the ray started in the liquid), throughput
    normal,      ///< normal (outward, liquid to gas)
    fresnel,     ///< cosine (of incidence), n1, n2, reflectance, transmittance
    reflected,   ///< origin, direction, throughput of the ray it spawns (one level deeper)
    refracted,   ///< origin, direction, throughput
    total_internal_reflection,  ///< cosine, n1, n2 (no refracted ray)
    contact,                    ///< t, detail (floor or box): an opaque surface at a liquid exit
    floor_hit,                  ///< t, position, normal, color (albedo or radiance), throughput
    box_hit,                    ///< t, position, normal, color, box, throughput
    shadow,                     ///< direction (towards the light), visible
    sky,                        ///< direction, color (its radiance), throughput
    absorbed,     ///< t (path length in the liquid), color (the Beer-Lambert factor per channel),
                  ///< throughput
    depth_limit,  ///< a ray past the max depth: it returns black
    radiance,     ///< color: what the ray carries back (before its throughput), throughput
    note,         ///< detail: a remark of the recorder (a disagreement it found, say)
};

/// Every kind, in declaration order.
const std::vector<RayEventKind>& all_ray_event_kinds();
/// The kind's name as written in both text forms ("camera_ray", ...).
const char* ray_event_kind_name(RayEventKind kind);
/// The kind named `name`, or nullopt.
std::optional<RayEventKind> ray_event_kind_from_name(std::string_view name);

struct RayEvent {
    RayEventKind kind = RayEventKind::note;
    int level = 1;  ///< the ray's recursion level (camera ray: 1)

    int pixel_x = 0, pixel_y = 0, sample = 0;  ///< camera_ray
    glm::dvec3 origin{0.0};
    glm::dvec3 direction{0.0};
    glm::ivec3 cell{0};  ///< dual cell
    double t_in = 0.0, t_out = 0.0;
    std::array<double, 8> corners{};  ///< corner n at local (n & 1, (n >> 1) & 1, (n >> 2) & 1)
    bool candidate = false;
    double t = 0.0;
    glm::dvec3 position{0.0};
    glm::dvec3 normal{0.0};
    bool inside = false;
    double cosine = 0.0, n1 = 1.0, n2 = 1.0;
    double reflectance = 0.0, transmittance = 0.0;
    glm::dvec3 color{0.0};
    int box = -1;
    bool visible = false;
    glm::dvec3 throughput{1.0};
    std::string detail;

    bool operator==(const RayEvent&) const = default;
};

/// Thrown when a single-ray log would pass its capacity: the path is longer than the memory the
/// run may use can hold.
class RayLogFull : public std::runtime_error {
  public:
    explicit RayLogFull(std::size_t capacity);
    std::size_t capacity;
};

/// A sample's events as they are recorded, refused past `capacity` (RayLogFull), so that a
/// path too long for the memory a run may use stops with a message instead of std::bad_alloc.
class BoundedRayLog {
  public:
    static constexpr bool enabled = true;  ///< a tracer's event sink that records
    explicit BoundedRayLog(std::size_t capacity) : capacity_(capacity) {}
    void push_back(RayEvent event) {
        if (events_.size() >= capacity_) throw RayLogFull(capacity_);
        events_.push_back(std::move(event));
    }
    std::vector<RayEvent>& events() { return events_; }

  private:
    std::size_t capacity_;
    std::vector<RayEvent> events_;
};

/// One pixel sample's recorded path and the radiance the tracer returned for it.
struct RayRecording {
    std::vector<RayEvent> events;
    glm::dvec3 radiance{0.0};
};

/// The field names each kind carries besides "kind" and "level" (the JSON keys).
const std::vector<std::string>& ray_event_fields(RayEventKind kind);

/// One line for a person: "  [2] refracted  origin (...) direction (...) throughput (...)",
/// indented two spaces per level below 1.
std::string format_ray_event(const RayEvent& event);
/// The whole log, one line per event, each ending in '\n'.
std::string format_ray_log(const std::vector<RayEvent>& events);

/// One JSON object (no newline) with "kind", "level" and the kind's fields.
std::string ray_event_json(const RayEvent& event);
/// The event of one JSON line as ray_event_json() writes it. Throws std::invalid_argument naming
/// the problem for text that is not such an object (unknown kind, missing or mistyped field).
RayEvent parse_ray_event_json(std::string_view line);

/// Where two logs of the same sample (two tracers, say the CPU reference and the OpenCL port)
/// agree and where they part.
struct RayLogComparison {
    bool agree = true;
    std::size_t first = 0, second = 0;  ///< where they part: an index into each (or its size)
    std::string reason;                 ///< what differs there
    std::size_t matched = 0;            ///< event pairs that agree
    std::size_t skipped = 0;            ///< events left out as equivalent (see below)
    double max_t_difference = 0.0;      ///< over the matched t, t_in and t_out, in ray units
};

/// Compares two logs event by event: the same kind and level, the same dual cell, root kind,
/// contact surface, box and shadow visibility, and every t (t, t_in, t_out) within
/// `t_tolerance` (ray units), or within 2^-22 |t| where that is more: a float log (the OpenCL
/// one) holds t to 2^-24 |t|, which for the floor plane towards the horizon, thousands of units
/// away, exceeds any fixed tolerance (the bound is that rounding with a margin of 4). `note`
/// events are left out. A walk may end earlier on one side
/// than the other when it finds no root there (one tracer clips the liquid's walk at the
/// nearest opaque surface, the other may not): such trailing dual cells, which no root follows,
/// are skipped and counted. So are the root, liquid_hit and contact events of a liquid exit
/// that lies on the floor or a box, where the other side meets that surface directly (the
/// contact rule of tracer.h makes the two the same hit).
RayLogComparison compare_ray_logs(const std::vector<RayEvent>& first,
                                  const std::vector<RayEvent>& second, double t_tolerance);

}  // namespace lbmtrace
