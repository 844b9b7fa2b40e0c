#include "reference/render/analytic_surface.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <glm/geometric.hpp>

namespace lbmtrace::render {

namespace {

constexpr double infinity = std::numeric_limits<double>::infinity();

glm::dvec3 axis_vector(int axis, double sign) {
    glm::dvec3 v(0.0);
    v[axis] = sign;
    return v;
}

/// The ball |p - c| < r: the roots of the quadratic, the smaller one computed without
/// cancellation (the product of the roots is c / a).
std::optional<ShapeInterval> ball_interval(const glm::dvec3& center, double radius,
                                           const glm::dvec3& o, const glm::dvec3& d) {
    const glm::dvec3 oc = o - center;
    const double a = glm::dot(d, d);
    const double b = glm::dot(oc, d);
    const double c = glm::dot(oc, oc) - radius * radius;
    const double discriminant = b * b - a * c;
    if (!(discriminant > 0.0) || !(a > 0.0)) return std::nullopt;
    const double q = -(b + std::copysign(std::sqrt(discriminant), b));
    double t0 = q / a, t1 = c / q;
    if (q == 0.0) t0 = t1 = 0.0;
    if (t0 > t1) std::swap(t0, t1);
    if (!(t0 < t1)) return std::nullopt;
    ShapeInterval s;
    s.t_in = t0;
    s.t_out = t1;
    s.normal_in = glm::normalize(o + t0 * d - center);
    s.normal_out = glm::normalize(o + t1 * d - center);
    return s;
}

/// The half-space sign * (p[axis] - at) >= 0: its outward normal is -sign along the axis.
std::optional<ShapeInterval> half_space_interval(int axis, double sign, double at,
                                                 const glm::dvec3& o, const glm::dvec3& d) {
    const double height = sign * (o[axis] - at);
    const double rate = sign * d[axis];
    ShapeInterval s;
    s.normal_in = s.normal_out = axis_vector(axis, -sign);
    s.t_in = -infinity;
    s.t_out = infinity;
    if (rate == 0.0) {
        if (height < 0.0) return std::nullopt;
        return s;
    }
    const double t = -height / rate;
    if (rate > 0.0)
        s.t_in = t;
    else
        s.t_out = t;
    return s;
}

/// The overlap of two intervals, each end with its own normal.
std::optional<ShapeInterval> overlap(const ShapeInterval& a, const ShapeInterval& b) {
    ShapeInterval s = a;
    if (b.t_in > s.t_in) {
        s.t_in = b.t_in;
        s.normal_in = b.normal_in;
    }
    if (b.t_out < s.t_out) {
        s.t_out = b.t_out;
        s.normal_out = b.normal_out;
    }
    if (!(s.t_in < s.t_out)) return std::nullopt;
    return s;
}

std::optional<ShapeInterval> box_interval(const glm::dvec3& lo, const glm::dvec3& hi,
                                          const glm::dvec3& o, const glm::dvec3& d) {
    ShapeInterval s;
    s.t_in = -infinity;
    s.t_out = infinity;
    for (int a = 0; a < 3; ++a) {
        const auto above = half_space_interval(a, 1.0, lo[a], o, d);
        const auto below = half_space_interval(a, -1.0, hi[a], o, d);
        if (!above || !below) return std::nullopt;
        for (const ShapeInterval* h : {&*above, &*below}) {
            const auto o2 = overlap(s, *h);
            if (!o2) return std::nullopt;
            s = *o2;
        }
    }
    return s;
}

/// Membership just after t: t_in <= t < t_out.
bool inside_after(const std::optional<ShapeInterval>& s, double t) {
    return s && s->t_in <= t && t < s->t_out;
}

}  // namespace

std::optional<ShapeInterval> shape_interval(const Shape& shape, const glm::dvec3& origin,
                                            const glm::dvec3& direction) {
    switch (shape.kind) {
        case Shape::Kind::box:
            return box_interval(shape.min, shape.max, origin, direction);
        case Shape::Kind::sphere:
            return ball_interval(shape.center, shape.radius, origin, direction);
        case Shape::Kind::half_sphere: {
            const auto ball = ball_interval(shape.center, shape.radius, origin, direction);
            if (!ball) return std::nullopt;
            const auto half = half_space_interval(shape.axis, double(shape.axis_sign),
                                                  shape.center[shape.axis], origin, direction);
            if (!half) return std::nullopt;
            return overlap(*ball, *half);
        }
    }
    return std::nullopt;
}

AnalyticSurface::AnalyticSurface(std::vector<Shape> liquid, std::vector<Shape> gas,
                                 const std::vector<Shape>& obstacles,
                                 const VolumePlacement& placement)
    : liquid_(std::move(liquid)), gas_(std::move(gas)), placement_(placement) {
    if (liquid_.empty())
        throw std::invalid_argument("the scene has no liquid shapes to render analytically");
    if (!obstacles.empty()) {
        throw std::invalid_argument(
            "the scene has obstacles, whose solid cells are voxels, not analytic shapes");
    }
    domain_.kind = Shape::Kind::box;
    domain_.min = glm::dvec3(0.0);
    domain_.max = glm::dvec3(placement.cells);
}

std::optional<LiquidHit> AnalyticSurface::intersect_cells(const glm::dvec3& o, const glm::dvec3& d,
                                                          double t_near, double t_far) const {
    // Every shape's interval once; the liquid's membership changes only at their ends.
    struct Member {
        std::optional<ShapeInterval> interval;
        bool gas;  ///< gas shapes and the domain's outside take liquid away
    };
    // Per-thread scratch: every ray of every tracer thread comes here, and a scene has few
    // shapes, so the buffers stop growing after the first ray.
    thread_local std::vector<Member> members;
    members.clear();
    const auto domain = shape_interval(domain_, o, d);
    if (!domain) return std::nullopt;
    for (const Shape& s : liquid_) members.push_back({shape_interval(s, o, d), false});
    for (const Shape& s : gas_) members.push_back({shape_interval(s, o, d), true});
    const auto inside = [&](double t) {
        if (!inside_after(domain, t)) return false;
        bool liquid = false;
        for (const Member& m : members) {
            if (!inside_after(m.interval, t)) continue;
            if (m.gas) return false;
            liquid = true;
        }
        return liquid;
    };
    const bool starts_inside = inside(t_near);
    // The ends in (t_near, t_far], in order; the first where membership changes is the hit.
    struct End {
        double t;
        glm::dvec3 normal;  ///< the liquid's outward normal, were this end its boundary
        bool enters;        ///< crossing it enters the liquid (if it changes membership)
    };
    thread_local std::vector<End> ends;
    ends.clear();
    const auto add = [&](double t, const glm::dvec3& n, bool enters) {
        if (t > t_near && t <= t_far) ends.push_back({t, n, enters});
    };
    add(domain->t_in, domain->normal_in, true);
    add(domain->t_out, domain->normal_out, false);
    for (const Member& m : members) {
        if (!m.interval) continue;
        const ShapeInterval& s = *m.interval;
        if (m.gas) {
            add(s.t_in, -s.normal_in, false);
            add(s.t_out, -s.normal_out, true);
        } else {
            add(s.t_in, s.normal_in, true);
            add(s.t_out, s.normal_out, false);
        }
    }
    std::sort(ends.begin(), ends.end(), [](const End& a, const End& b) { return a.t < b.t; });
    for (std::size_t i = 0; i < ends.size();) {
        const double t = ends[i].t;
        std::size_t j = i;
        while (j < ends.size() && ends[j].t == t) ++j;
        if (inside(t) != starts_inside) {
            // Of the ends at t, one that crosses the way membership went.
            const bool enters = !starts_inside;
            glm::dvec3 normal = ends[i].normal;
            for (std::size_t k = i; k < j; ++k) {
                if (ends[k].enters == enters) {
                    normal = ends[k].normal;
                    break;
                }
            }
            LiquidHit hit;
            hit.t = t;
            hit.normal = normal;
            hit.starts_inside = starts_inside;
            return hit;
        }
        i = j;
    }
    return std::nullopt;
}

std::optional<LiquidHit> AnalyticSurface::intersect(const glm::dvec3& origin,
                                                    const glm::dvec3& direction, double t_near,
                                                    double t_far) const {
    // Uniform scaling keeps normals; t is the same in world and cell coordinates.
    return intersect_cells(placement_.to_cells(origin), direction / placement_.cell_size, t_near,
                           t_far);
}

bool AnalyticSurface::contains_cells(const glm::dvec3& p) const {
    if (domain_.signed_distance(p) > 0.0) return false;
    bool liquid = false;
    for (const Shape& s : gas_)
        if (s.signed_distance(p) < 0.0) return false;
    for (const Shape& s : liquid_)
        if (s.signed_distance(p) <= 0.0) liquid = true;
    return liquid;
}

bool AnalyticSurface::contains(const glm::dvec3& world) const {
    return contains_cells(placement_.to_cells(world));
}

}  // namespace lbmtrace::render
