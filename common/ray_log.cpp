#include "common/ray_log.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "common/render_settings.h"  // max_tracer_depth

namespace lbmtrace {

namespace {

using nlohmann::json;

struct KindInfo {
    RayEventKind kind;
    const char* name;
    std::vector<std::string> fields;
};

const std::vector<KindInfo>& kind_table() {
    static const std::vector<KindInfo> table = {
        {RayEventKind::camera_ray,
         "camera_ray",
         {"pixel_x", "pixel_y", "sample", "origin", "direction", "throughput"}},
        {RayEventKind::dual_cell, "dual_cell", {"cell", "t_in", "t_out", "corners", "candidate"}},
        {RayEventKind::root, "root", {"cell", "t", "detail"}},
        {RayEventKind::liquid_hit, "liquid_hit", {"t", "position", "inside", "throughput"}},
        {RayEventKind::normal, "normal", {"normal"}},
        {RayEventKind::fresnel, "fresnel", {"cosine", "n1", "n2", "reflectance", "transmittance"}},
        {RayEventKind::reflected, "reflected", {"origin", "direction", "throughput"}},
        {RayEventKind::refracted, "refracted", {"origin", "direction", "throughput"}},
        {RayEventKind::total_internal_reflection,
         "total_internal_reflection",
         {"cosine", "n1", "n2"}},
        {RayEventKind::contact, "contact", {"t", "detail"}},
        {RayEventKind::floor_hit, "floor_hit", {"t", "position", "normal", "color", "throughput"}},
        {RayEventKind::box_hit,
         "box_hit",
         {"t", "position", "normal", "color", "box", "throughput"}},
        {RayEventKind::shadow, "shadow", {"direction", "visible"}},
        {RayEventKind::sky, "sky", {"direction", "color", "throughput"}},
        {RayEventKind::absorbed, "absorbed", {"t", "color", "throughput"}},
        {RayEventKind::depth_limit, "depth_limit", {}},
        {RayEventKind::radiance, "radiance", {"color", "throughput"}},
        {RayEventKind::note, "note", {"detail"}},
    };
    return table;
}

const KindInfo& info(RayEventKind kind) {
    for (const KindInfo& k : kind_table())
        if (k.kind == kind) return k;
    throw std::invalid_argument("ray event: unknown kind");
}

// Numbers: finite ones as JSON numbers (nlohmann writes the shortest round-tripping form),
// others as strings, which JSON numbers cannot hold.
json number(double x) {
    if (std::isfinite(x)) return x;
    if (std::isnan(x)) return "nan";
    return x > 0 ? "inf" : "-inf";
}

double to_number(const json& j, const std::string& field) {
    if (j.is_number()) return j.get<double>();
    if (j.is_string()) {
        const std::string s = j.get<std::string>();
        if (s == "inf") return std::numeric_limits<double>::infinity();
        if (s == "-inf") return -std::numeric_limits<double>::infinity();
        if (s == "nan") return std::numeric_limits<double>::quiet_NaN();
    }
    throw std::invalid_argument(
        fmt::format("ray event: field {}: {} is not a number", field, j.dump()));
}

json vec(const glm::dvec3& v) {
    return json::array({number(v.x), number(v.y), number(v.z)});
}

glm::dvec3 to_vec(const json& j, const std::string& field) {
    if (!j.is_array() || j.size() != 3)
        throw std::invalid_argument(
            fmt::format("ray event: field {}: {} is not 3 numbers", field, j.dump()));
    return {to_number(j[0], field), to_number(j[1], field), to_number(j[2], field)};
}

/// Whether `j` is an integer that int holds: get<int>() would wrap a larger one silently.
bool is_int(const json& j) {
    if (j.is_number_unsigned()) return j.get<std::uint64_t>() <= std::uint64_t(INT_MAX);
    if (!j.is_number_integer()) return false;
    const auto v = j.get<std::int64_t>();
    return v >= INT_MIN && v <= INT_MAX;
}

int to_int(const json& j, const std::string& field) {
    if (!is_int(j))
        throw std::invalid_argument(fmt::format(
            "ray event: field {}: {} is not an integer in int's range", field, j.dump()));
    return j.get<int>();
}

bool to_bool(const json& j, const std::string& field) {
    if (!j.is_boolean())
        throw std::invalid_argument(
            fmt::format("ray event: field {}: {} is not true or false", field, j.dump()));
    return j.get<bool>();
}

json field_json(const RayEvent& e, const std::string& f) {
    if (f == "pixel_x") return e.pixel_x;
    if (f == "pixel_y") return e.pixel_y;
    if (f == "sample") return e.sample;
    if (f == "origin") return vec(e.origin);
    if (f == "direction") return vec(e.direction);
    if (f == "cell") return json::array({e.cell.x, e.cell.y, e.cell.z});
    if (f == "t_in") return number(e.t_in);
    if (f == "t_out") return number(e.t_out);
    if (f == "corners") {
        json a = json::array();
        for (double c : e.corners) a.push_back(number(c));
        return a;
    }
    if (f == "candidate") return e.candidate;
    if (f == "t") return number(e.t);
    if (f == "position") return vec(e.position);
    if (f == "normal") return vec(e.normal);
    if (f == "inside") return e.inside;
    if (f == "cosine") return number(e.cosine);
    if (f == "n1") return number(e.n1);
    if (f == "n2") return number(e.n2);
    if (f == "reflectance") return number(e.reflectance);
    if (f == "transmittance") return number(e.transmittance);
    if (f == "color") return vec(e.color);
    if (f == "box") return e.box;
    if (f == "visible") return e.visible;
    if (f == "throughput") return vec(e.throughput);
    if (f == "detail") return e.detail;
    throw std::invalid_argument("ray event: unknown field " + f);
}

void set_field(RayEvent& e, const std::string& f, const json& j) {
    if (f == "pixel_x") {
        e.pixel_x = to_int(j, f);
    } else if (f == "pixel_y") {
        e.pixel_y = to_int(j, f);
    } else if (f == "sample") {
        e.sample = to_int(j, f);
    } else if (f == "origin") {
        e.origin = to_vec(j, f);
    } else if (f == "direction") {
        e.direction = to_vec(j, f);
    } else if (f == "cell") {
        if (!j.is_array() || j.size() != 3)
            throw std::invalid_argument("ray event: field cell: " + j.dump() +
                                        " is not 3 integers");
        e.cell = {to_int(j[0], f), to_int(j[1], f), to_int(j[2], f)};
    } else if (f == "t_in") {
        e.t_in = to_number(j, f);
    } else if (f == "t_out") {
        e.t_out = to_number(j, f);
    } else if (f == "corners") {
        if (!j.is_array() || j.size() != 8)
            throw std::invalid_argument("ray event: field corners: " + j.dump() +
                                        " is not 8 numbers");
        for (std::size_t i = 0; i < 8; ++i) e.corners[i] = to_number(j[i], f);
    } else if (f == "candidate") {
        e.candidate = to_bool(j, f);
    } else if (f == "t") {
        e.t = to_number(j, f);
    } else if (f == "position") {
        e.position = to_vec(j, f);
    } else if (f == "normal") {
        e.normal = to_vec(j, f);
    } else if (f == "inside") {
        e.inside = to_bool(j, f);
    } else if (f == "cosine") {
        e.cosine = to_number(j, f);
    } else if (f == "n1") {
        e.n1 = to_number(j, f);
    } else if (f == "n2") {
        e.n2 = to_number(j, f);
    } else if (f == "reflectance") {
        e.reflectance = to_number(j, f);
    } else if (f == "transmittance") {
        e.transmittance = to_number(j, f);
    } else if (f == "color") {
        e.color = to_vec(j, f);
    } else if (f == "box") {
        e.box = to_int(j, f);
    } else if (f == "visible") {
        e.visible = to_bool(j, f);
    } else if (f == "throughput") {
        e.throughput = to_vec(j, f);
    } else if (f == "detail") {
        if (!j.is_string())
            throw std::invalid_argument("ray event: field detail: " + j.dump() +
                                        " is not a string");
        e.detail = j.get<std::string>();
    } else {
        throw std::invalid_argument("ray event: unknown field " + f);
    }
}

std::string v3(const glm::dvec3& v) {
    return fmt::format("({:.9g}, {:.9g}, {:.9g})", v.x, v.y, v.z);
}

}  // namespace

const std::vector<RayEventKind>& all_ray_event_kinds() {
    static const std::vector<RayEventKind> kinds = [] {
        std::vector<RayEventKind> out;
        for (const KindInfo& k : kind_table()) out.push_back(k.kind);
        return out;
    }();
    return kinds;
}

const char* ray_event_kind_name(RayEventKind kind) {
    return info(kind).name;
}

std::optional<RayEventKind> ray_event_kind_from_name(std::string_view name) {
    for (const KindInfo& k : kind_table())
        if (name == k.name) return k.kind;
    return std::nullopt;
}

const std::vector<std::string>& ray_event_fields(RayEventKind kind) {
    return info(kind).fields;
}

std::string format_ray_event(const RayEvent& e) {
    const std::string indent(std::size_t(2 * std::max<std::int64_t>(0, std::int64_t(e.level) - 1)),
                             ' ');
    std::string body;
    switch (e.kind) {
        case RayEventKind::camera_ray:
            body = fmt::format("pixel ({}, {}) sample {}  origin {}  direction {}", e.pixel_x,
                               e.pixel_y, e.sample, v3(e.origin), v3(e.direction));
            break;
        case RayEventKind::dual_cell: {
            std::string corners;
            for (double c : e.corners) corners += fmt::format(" {:.6g}", c);
            body = fmt::format("({}, {}, {})  t [{:.9g}, {:.9g}]  corners{}{}", e.cell.x, e.cell.y,
                               e.cell.z, e.t_in, e.t_out, corners,
                               e.candidate ? "  <- may hold the surface" : "");
            break;
        }
        case RayEventKind::root:
            body = fmt::format("t {:.12g} in dual cell ({}, {}, {}) ({})", e.t, e.cell.x, e.cell.y,
                               e.cell.z, e.detail);
            break;
        case RayEventKind::liquid_hit:
            body = fmt::format("t {:.12g}  at {}  {}", e.t, v3(e.position),
                               e.inside ? "leaving the liquid" : "entering the liquid");
            break;
        case RayEventKind::normal:
            body = v3(e.normal);
            break;
        case RayEventKind::fresnel:
            body = fmt::format("cos {:.9g}  n {} -> {}  R {:.9g}  T {:.9g}", e.cosine, e.n1, e.n2,
                               e.reflectance, e.transmittance);
            break;
        case RayEventKind::reflected:
        case RayEventKind::refracted:
            body = fmt::format("origin {}  direction {}  throughput {}", v3(e.origin),
                               v3(e.direction), v3(e.throughput));
            break;
        case RayEventKind::total_internal_reflection:
            body = fmt::format("cos {:.9g}  n {} -> {}: no refracted ray", e.cosine, e.n1, e.n2);
            break;
        case RayEventKind::contact:
            body = fmt::format("{} at t {:.12g}, just past the liquid's exit", e.detail, e.t);
            break;
        case RayEventKind::floor_hit:
            body = fmt::format("t {:.12g}  at {}  normal {}  colour {}", e.t, v3(e.position),
                               v3(e.normal), v3(e.color));
            break;
        case RayEventKind::box_hit:
            body = fmt::format("box {}  t {:.12g}  at {}  normal {}  colour {}", e.box, e.t,
                               v3(e.position), v3(e.normal), v3(e.color));
            break;
        case RayEventKind::shadow:
            body = fmt::format("towards the light {}: {}", v3(e.direction),
                               e.visible ? "visible" : "blocked");
            break;
        case RayEventKind::sky:
            body = fmt::format("direction {}  colour {}", v3(e.direction), v3(e.color));
            break;
        case RayEventKind::absorbed:
            body = fmt::format("path {:.9g} in the liquid  factor {}", e.t, v3(e.color));
            break;
        case RayEventKind::depth_limit:
            body = "past the max depth: black";
            break;
        case RayEventKind::radiance:
            body = v3(e.color);
            break;
        case RayEventKind::note:
            body = e.detail;
            break;
    }
    return fmt::format("{}[{}] {:<12} {}", indent, e.level, ray_event_kind_name(e.kind), body);
}

std::string format_ray_log(const std::vector<RayEvent>& events) {
    std::string out;
    for (const RayEvent& e : events) out += format_ray_event(e) + '\n';
    return out;
}

std::string ray_event_json(const RayEvent& e) {
    json j = json::object();
    j["kind"] = ray_event_kind_name(e.kind);
    j["level"] = e.level;
    for (const std::string& f : ray_event_fields(e.kind)) j[f] = field_json(e, f);
    return j.dump();
}

RayLogFull::RayLogFull(std::size_t capacity)
    : std::runtime_error(fmt::format("the ray log holds at most {} events", capacity)),
      capacity(capacity) {}

RayEvent parse_ray_event_json(std::string_view line) {
    json j;
    try {
        j = json::parse(line);
    } catch (const json::exception& e) {
        // parse_error for a syntax error, out_of_range for a number past a double's range.
        throw std::invalid_argument(fmt::format("ray event: not JSON: {}", e.what()));
    }
    if (!j.is_object()) throw std::invalid_argument("ray event: not a JSON object");
    if (!j.contains("kind") || !j["kind"].is_string())
        throw std::invalid_argument("ray event: no \"kind\"");
    const std::string name = j["kind"].get<std::string>();
    const std::optional<RayEventKind> kind = ray_event_kind_from_name(name);
    if (!kind) throw std::invalid_argument("ray event: unknown kind \"" + name + "\"");
    RayEvent e;
    e.kind = *kind;
    if (!j.contains("level")) throw std::invalid_argument("ray event: no \"level\"");
    e.level = to_int(j["level"], "level");
    // The camera ray is level 1; a ray past the deepest tracer (depth_limit) one more.
    if (e.level < 1 || e.level > max_tracer_depth + 1)
        throw std::invalid_argument(
            fmt::format("ray event: level {} is outside [1, {}]", e.level, max_tracer_depth + 1));
    for (const std::string& f : ray_event_fields(e.kind)) {
        if (!j.contains(f))
            throw std::invalid_argument(fmt::format("ray event: {} without field \"{}\"", name, f));
        set_field(e, f, j[f]);
    }
    return e;
}

namespace {

std::vector<const RayEvent*> without_notes(const std::vector<RayEvent>& events) {
    std::vector<const RayEvent*> out;
    for (const RayEvent& e : events)
        if (e.kind != RayEventKind::note) out.push_back(&e);
    return out;
}

/// Whether events[i..] starts a run of dual cells that no root follows.
bool rootless_dual_cells(const std::vector<const RayEvent*>& events, std::size_t i) {
    if (i >= events.size() || events[i]->kind != RayEventKind::dual_cell) return false;
    while (i < events.size() && events[i]->kind == RayEventKind::dual_cell) ++i;
    return i >= events.size() || events[i]->kind != RayEventKind::root;
}

/// The liquid's exit found on the floor or a box (contact): events[i..] is a run of dual cells,
/// then root, liquid_hit (from inside) and contact, then the opaque hit `other` is too (same
/// kind, t within tolerance). The number of events before that hit, or 0 when it is not so.
std::size_t exit_at_contact(const std::vector<const RayEvent*>& events, std::size_t i,
                            const RayEvent& other, double tolerance) {
    if (other.kind != RayEventKind::floor_hit && other.kind != RayEventKind::box_hit) return 0;
    std::size_t k = i;
    while (k < events.size() && events[k]->kind == RayEventKind::dual_cell) ++k;
    if (k + 3 >= events.size()) return 0;
    const RayEvent &root = *events[k], &hit = *events[k + 1], &contact = *events[k + 2],
                   &opaque = *events[k + 3];
    if (root.kind != RayEventKind::root || hit.kind != RayEventKind::liquid_hit || !hit.inside ||
        contact.kind != RayEventKind::contact || opaque.kind != other.kind ||
        opaque.level != other.level || !(std::abs(opaque.t - other.t) <= tolerance))
        return 0;
    return k + 3 - i;
}

/// What differs between two events of one kind besides their t's (which cell, root kind,
/// surface, box, side or visibility), or empty.
std::string identity_difference(const RayEvent& x, const RayEvent& y) {
    switch (x.kind) {
        case RayEventKind::dual_cell:
            if (x.cell != y.cell)
                return fmt::format("dual cell ({}, {}, {}) against ({}, {}, {})", x.cell.x,
                                   x.cell.y, x.cell.z, y.cell.x, y.cell.y, y.cell.z);
            break;
        case RayEventKind::root:
            if (x.cell != y.cell || x.detail != y.detail)
                return fmt::format("root in ({}, {}, {}) {} against ({}, {}, {}) {}", x.cell.x,
                                   x.cell.y, x.cell.z, x.detail, y.cell.x, y.cell.y, y.cell.z,
                                   y.detail);
            break;
        case RayEventKind::liquid_hit:
            if (x.inside != y.inside)
                return fmt::format("inside {} against {}", x.inside, y.inside);
            break;
        case RayEventKind::contact:
        case RayEventKind::floor_hit:
        case RayEventKind::box_hit:
            if (x.detail != y.detail || x.box != y.box)
                return fmt::format("{} box {} against {} box {}", x.detail, x.box, y.detail, y.box);
            break;
        case RayEventKind::shadow:
            if (x.visible != y.visible)
                return fmt::format("light visible {} against {}", x.visible, y.visible);
            break;
        default:
            break;
    }
    return {};
}

/// The kinds whose t the comparison checks (dual cells check t_in and t_out).
bool carries_t(RayEventKind kind) {
    return kind == RayEventKind::root || kind == RayEventKind::liquid_hit ||
           kind == RayEventKind::contact || kind == RayEventKind::floor_hit ||
           kind == RayEventKind::box_hit;
}

}  // namespace

RayLogComparison compare_ray_logs(const std::vector<RayEvent>& first,
                                  const std::vector<RayEvent>& second, double t_tolerance) {
    const std::vector<const RayEvent*> a = without_notes(first), b = without_notes(second);
    RayLogComparison out;
    // Indices into the note-free lists, mapped back to the callers' at the end.
    std::size_t i = 0, j = 0;
    const auto original = [](const std::vector<RayEvent>& events,
                             const std::vector<const RayEvent*>& kept, std::size_t k) {
        return k < kept.size() ? std::size_t(kept[k] - events.data()) : events.size();
    };
    const auto part = [&](std::string reason) {
        out.agree = false;
        out.first = original(first, a, i);
        out.second = original(second, b, j);
        out.reason = std::move(reason);
        return out;
    };
    const auto close = [&](const char* what, double x, double y, std::string& why) {
        if (x == y) return true;
        const double d = std::abs(x - y);
        // A float log's own rounding of t, 2^-24 |t|, with a margin of 4 (ray_log.h).
        const double bound =
            std::max(t_tolerance, std::ldexp(std::max(std::abs(x), std::abs(y)), -22));
        if (d <= bound) {
            out.max_t_difference = std::max(out.max_t_difference, d);
            return true;
        }
        why = fmt::format("{} {:.9g} against {:.9g} (|difference| {:.3g} > {:.3g})", what, x, y, d,
                          bound);
        return false;
    };
    while (i < a.size() || j < b.size()) {
        const bool a_cell = i < a.size() && a[i]->kind == RayEventKind::dual_cell;
        const bool b_cell = j < b.size() && b[j]->kind == RayEventKind::dual_cell;
        if (a_cell != b_cell) {
            // One walk goes on where the other has stopped: fine when it finds nothing.
            if (a_cell && rootless_dual_cells(a, i)) {
                while (i < a.size() && a[i]->kind == RayEventKind::dual_cell) ++i, ++out.skipped;
                continue;
            }
            if (b_cell && rootless_dual_cells(b, j)) {
                while (j < b.size() && b[j]->kind == RayEventKind::dual_cell) ++j, ++out.skipped;
                continue;
            }
        }
        // Where the liquid's exit coincides with the floor or a box, one side may find the root
        // and apply the contact rule while the other meets the opaque surface first: the same
        // hit either way.
        if (i < a.size() && j < b.size() && a[i]->kind != b[j]->kind) {
            if (const std::size_t n = exit_at_contact(a, i, *b[j], t_tolerance)) {
                i += n;
                out.skipped += n;
                continue;
            }
            if (const std::size_t n = exit_at_contact(b, j, *a[i], t_tolerance)) {
                j += n;
                out.skipped += n;
                continue;
            }
        }
        if (i >= a.size() || j >= b.size())
            return part(fmt::format("one log ends: {} events against {}", a.size(), b.size()));
        const RayEvent &x = *a[i], &y = *b[j];
        if (x.kind != y.kind)
            return part(fmt::format("{} against {}", ray_event_kind_name(x.kind),
                                    ray_event_kind_name(y.kind)));
        if (x.level != y.level) return part(fmt::format("level {} against {}", x.level, y.level));
        std::string why = identity_difference(x, y);
        bool same = why.empty();
        if (same && x.kind == RayEventKind::dual_cell) {
            same = close("t_in", x.t_in, y.t_in, why) && close("t_out", x.t_out, y.t_out, why);
        } else if (same && carries_t(x.kind)) {
            same = close("t", x.t, y.t, why);
        }
        if (!same) return part(std::string(ray_event_kind_name(x.kind)) + ": " + why);
        ++out.matched;
        ++i;
        ++j;
    }
    out.first = first.size();
    out.second = second.size();
    return out;
}

const char* hit_kind_name(HitKind kind) {
    switch (kind) {
        case HitKind::none:
            return "none";
        case HitKind::floor:
            return "floor";
        case HitKind::box:
            return "box";
        case HitKind::liquid:
            return "liquid";
    }
    return "unknown";
}

}  // namespace lbmtrace
