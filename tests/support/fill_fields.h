#pragma once
// Fill-level fields with known iso-surfaces, as the simulation's initial state builds them, and
// the closed form of the one-cell droplet's interpolant.
#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "reference/render/volume.h"

namespace lbmtrace::test {

/// fill = clamp(0.5 - (|p - c| - r), 0, 1) at the cell centres p of a `cells` grid: the 0.5
/// level of its trilinear interpolant lies close to the sphere of radius r around c.
template <class T>
render::Volume<T> sphere_fill_volume(const glm::ivec3& cells, const glm::dvec3& centre,
                                     double radius) {
    render::Volume<T> volume{cells};
    for (int k = 0; k < cells.z; ++k)
        for (int j = 0; j < cells.y; ++j)
            for (int i = 0; i < cells.x; ++i) {
                const glm::dvec3 p = glm::dvec3(i, j, k) + 0.5;
                const double fill = std::clamp(0.5 - (glm::length(p - centre) - radius), 0.0, 1.0);
                volume.set({i, j, k}, T(fill));
            }
    return volume;
}

/// A flat slab: cells with j < depth at fill 1, the rest 0. Between the centres at depth - 0.5
/// and depth + 0.5 the interpolant is linear in y, so the 0.5 level is the plane y = depth
/// exactly (away from the domain's sides), and y = 0 below, where outside samples are 0.
template <class T>
render::Volume<T> slab_fill_volume(const glm::ivec3& cells, int depth) {
    render::Volume<T> volume{cells};
    for (int k = 0; k < cells.z; ++k)
        for (int j = 0; j < std::min(depth, cells.y); ++j)
            for (int i = 0; i < cells.x; ++i) volume.set({i, j, k}, T(1));
    return volume;
}

/// The trilinear interpolant of one cell at fill 1 in gas (the one-cell droplet), whose centre
/// is `centre`: a hat per axis, prod_a max(0, 1 - |p_a - centre_a|).
inline double droplet_fill(const glm::dvec3& centre, const glm::dvec3& p) {
    double value = 1.0;
    for (int a = 0; a < 3; ++a) value *= std::max(0.0, 1.0 - std::abs(p[a] - centre[a]));
    return value;
}

/// The largest value of the droplet's interpolant along a ray, and where.
struct DropletPeak {
    double value = 0.0;
    double t = 0.0;
};

/// The peak of droplet_fill along origin + t direction, t >= 0. Inside its support (the open
/// cube of side 2 around the centre) the interpolant is a product of positive linear factors,
/// so it is log-concave and unimodal along any line: golden-section search on the ray's chord
/// through the cube finds the peak to rounding. The ray meets the iso-surface of level `iso`
/// exactly when the peak exceeds iso. Independent of the tracer's DDA and root finder.
inline DropletPeak droplet_peak_along_ray(const glm::dvec3& centre, const glm::dvec3& origin,
                                          const glm::dvec3& direction) {
    double t_in = 0.0, t_out = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
        const double lo = centre[a] - 1.0 - origin[a], hi = centre[a] + 1.0 - origin[a];
        if (direction[a] == 0.0) {
            if (lo >= 0.0 || hi <= 0.0) return {};
            continue;
        }
        const double t0 = lo / direction[a], t1 = hi / direction[a];
        t_in = std::max(t_in, std::min(t0, t1));
        t_out = std::min(t_out, std::max(t0, t1));
    }
    if (!(t_in < t_out)) return {};
    const auto value_at = [&](double t) { return droplet_fill(centre, origin + t * direction); };
    const double golden = (std::sqrt(5.0) - 1.0) / 2.0;
    double a = t_in, b = t_out;
    double c = b - golden * (b - a), d = a + golden * (b - a);
    double fc = value_at(c), fd = value_at(d);
    for (int i = 0; i < 200 && b - a > 1e-15 * (1.0 + std::abs(a)); ++i) {
        if (fc >= fd) {
            b = d, d = c, fd = fc;
            c = b - golden * (b - a), fc = value_at(c);
        } else {
            a = c, c = d, fc = fd;
            d = a + golden * (b - a), fd = value_at(d);
        }
    }
    const double t = 0.5 * (a + b);
    return {value_at(t), t};
}

}  // namespace lbmtrace::test
