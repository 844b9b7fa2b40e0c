#include "reference/render/iso_intersect.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/geometric.hpp>

namespace lbmtrace::render {
namespace {

// Newton halves the bracket or better in a few steps; bisection alone needs about 21 from one
// cell to 1e-6, so this cap is only a guard against a stalled float bracket.
constexpr int max_refinement_steps = 100;

// The roots of f' = 3 c3 s^2 + 2 c2 s + c1 strictly inside (0, s_end), ascending. Returns their
// count. The quadratic is solved in the cancellation-free form (Numerical Recipes 5.6), which
// also copes with a tiny c3: its far root just falls outside the segment.
template <typename Real>
int derivative_roots(const Cubic<Real>& f, Real s_end, std::array<Real, 2>& roots) {
    const Real a = Real(3) * f.c[3], half_b = f.c[2], c = f.c[1];
    Real candidates[2];
    int n = 0;
    if (a == 0) {
        if (half_b != 0) candidates[n++] = -c / (Real(2) * half_b);  // a parabola's vertex
        // half_b == 0 too: f is linear or constant, no extremum.
    } else {
        const Real discriminant = half_b * half_b - a * c;
        if (discriminant >= 0) {
            const Real q = -(half_b + std::copysign(std::sqrt(discriminant), half_b));
            if (q != 0) {
                candidates[n++] = q / a;
                candidates[n++] = c / q;
            }
            // q == 0: half_b == c == 0, a double root of f' at s = 0, not inside the segment.
        }
    }
    int count = 0;
    for (int i = 0; i < n; ++i) {
        const Real s = candidates[i];
        if (s > 0 && s < s_end) roots[count++] = s;
    }
    if (count == 2) {
        if (roots[1] < roots[0]) std::swap(roots[0], roots[1]);
        if (roots[0] == roots[1]) count = 1;
    }
    return count;
}

// The root of f on [lo, hi], where f is monotone and its signs at the ends differ. Newton,
// safeguarded by bisection (rtsafe, Numerical Recipes 9.4), shrinking a bracket until it is at
// most s_tolerance wide; the midpoint is then within s_tolerance / 2 of the root.
template <typename Real>
Real refine_root(const Cubic<Real>& f, Real lo, Real hi, Real f_lo, Real f_hi, Real s_tolerance) {
    const bool lo_inside = f_lo >= 0;
    // The secant point lies inside the bracket of a monotone piece: a better start than the
    // midpoint.
    Real x = lo + (hi - lo) * (f_lo / (f_lo - f_hi));
    Real step_before_last = hi - lo, last_step = hi - lo;
    for (int i = 0; i < max_refinement_steps; ++i) {
        if (!(x > lo && x < hi)) x = lo + (hi - lo) / 2;
        const Real fx = f(x);
        if ((fx >= 0) == lo_inside) {
            lo = x;
        } else {
            hi = x;
        }
        const Real mid = lo + (hi - lo) / 2;
        if (hi - lo <= s_tolerance || mid <= lo || mid >= hi) break;  // done, or floats exhausted

        Real step = -fx / f.derivative(x);  // inf or NaN where f' = 0: rejected below
        // Bisect where Newton leaves the bracket or converges slower than bisection would.
        if (!(x + step > lo && x + step < hi) ||
            !(std::abs(step) <= std::abs(step_before_last) / 2)) {
            step = mid - x;
        } else if (std::abs(step) < s_tolerance / 4) {
            // Newton approaches a root from one side, so the bracket's far end would never move:
            // step a little past the root to close the bracket.
            step = std::copysign(s_tolerance / 4, step);
        }
        step_before_last = last_step;
        last_step = step;
        x += step;
    }
    return lo + (hi - lo) / 2;
}

}  // namespace

template <typename Real>
Real zero_band(const Cubic<Real>& f, Real s, Real value_scale) {
    const Real a = std::abs(s);
    const Real horner_scale =
        ((std::abs(f.c[3]) * a + std::abs(f.c[2])) * a + std::abs(f.c[1])) * a + std::abs(f.c[0]);
    return Real(16) * std::numeric_limits<Real>::epsilon() * (std::abs(value_scale) + horner_scale);
}

template <typename Real>
bool clear_of_zero(const Cubic<Real>& f, Real s_end, Real value_scale) {
    if (!(s_end >= 0)) return false;
    // f(u s_end) for u in [0, 1] in the Bernstein basis of degree 3.
    const Real a0 = f.c[0], a1 = f.c[1] * s_end, a2 = f.c[2] * s_end * s_end,
               a3 = f.c[3] * s_end * s_end * s_end;
    const Real b0 = a0, b1 = a0 + a1 / Real(3), b2 = a0 + (Real(2) * a1 + a2) / Real(3),
               b3 = a0 + a1 + a2 + a3;
    const Real margin = Real(2) * zero_band(f, s_end, value_scale);
    const Real lowest = std::min(std::min(b0, b1), std::min(b2, b3));
    const Real highest = std::max(std::max(b0, b1), std::max(b2, b3));
    return lowest > margin || highest < -margin;
}

template <typename Real>
Real corner_value_scale(const std::array<Real, 8>& corners, Real iso) {
    Real value_scale = 0;
    for (const Real c : corners) value_scale = std::max(value_scale, std::abs(c - iso));
    return value_scale;
}

template <typename Real>
FirstRoot<Real> first_root(const Cubic<Real>& f, Real s_end, Real s_tolerance, Real value_scale) {
    FirstRoot<Real> result;
    if (!(s_end >= 0)) return result;  // an empty (or NaN) segment
    result.extremum_count = derivative_roots(f, s_end, result.extrema);

    const Real f_start = f.c[0];
    if (std::abs(f_start) <= zero_band(f, Real(0), value_scale)) {
        result.kind = RootKind::at_start;
        return result;
    }

    // The extrema split [0, s_end] into at most three monotone pieces; the first piece with a
    // sign change (or ending on an extremum at zero) holds the first root.
    Real ends[3];
    int piece_count = 0;
    for (int i = 0; i < result.extremum_count; ++i) ends[piece_count++] = result.extrema[i];
    ends[piece_count++] = s_end;

    Real lo = 0, f_lo = f_start;
    for (int i = 0; i < piece_count; ++i) {
        const Real hi = ends[i], f_hi = f(hi);
        const bool ends_on_extremum = i + 1 < piece_count;
        if (ends_on_extremum && std::abs(f_hi) <= zero_band(f, hi, value_scale)) {
            // f is monotone on [lo, hi] and reaches zero only at hi, to rounding: a tangent or a
            // double root.
            result.kind = RootKind::tangent;
            result.s = hi;
            return result;
        }
        if ((f_lo >= 0) != (f_hi >= 0)) {
            result.kind = RootKind::crossing;
            result.s = refine_root(f, lo, hi, f_lo, f_hi, s_tolerance);
            return result;
        }
        lo = hi;
        f_lo = f_hi;
    }
    return result;
}

template <typename Real>
Cubic<Real> ray_cubic(const std::array<Real, 8>& corners, Real iso, const glm::vec<3, Real>& o,
                      const glm::vec<3, Real>& d, Real t0) {
    // Starting at the segment's entry keeps s small and the coefficients O(1) however far the
    // ray's origin is, which float needs.
    const glm::vec<3, Real> p = o + t0 * d;
    std::array<Real, 8> g;
    for (int n = 0; n < 8; ++n) g[n] = corners[n] - iso;

    // Interpolate along u, then v, then w; each step multiplies by a linear polynomial in s
    // (u = p.x + s d.x, ...), so the edges are linear, the faces quadratic and the cell cubic.
    Real edge[4][2];  // edge (j,k) at index j + 2k
    for (int jk = 0; jk < 4; ++jk) {
        const Real g0 = g[2 * jk], du = g[2 * jk + 1] - g0;
        edge[jk][0] = g0 + du * p.x;
        edge[jk][1] = du * d.x;
    }
    Real face[2][3];  // face k
    for (int k = 0; k < 2; ++k) {
        const Real* e0 = edge[2 * k];
        const Real dv0 = edge[2 * k + 1][0] - e0[0], dv1 = edge[2 * k + 1][1] - e0[1];
        face[k][0] = e0[0] + dv0 * p.y;
        face[k][1] = e0[1] + dv0 * d.y + dv1 * p.y;
        face[k][2] = dv1 * d.y;
    }
    const Real dw0 = face[1][0] - face[0][0], dw1 = face[1][1] - face[0][1],
               dw2 = face[1][2] - face[0][2];
    Cubic<Real> f;
    f.c[0] = face[0][0] + dw0 * p.z;
    f.c[1] = face[0][1] + dw0 * d.z + dw1 * p.z;
    f.c[2] = face[0][2] + dw1 * d.z + dw2 * p.z;
    f.c[3] = dw2 * d.z;
    return f;
}

template <typename Real>
IsoIntersection<Real> iso_intersect(const std::array<Real, 8>& corners, Real iso,
                                    const glm::vec<3, Real>& o, const glm::vec<3, Real>& d,
                                    Real t_in, Real t_out, Real tolerance) {
    return iso_intersect(ray_cubic(corners, iso, o, d, t_in), corner_value_scale(corners, iso), d,
                         t_in, t_out, tolerance);
}

template <typename Real>
IsoIntersection<Real> iso_intersect(const Cubic<Real>& cubic, Real value_scale,
                                    const glm::vec<3, Real>& d, Real t_in, Real t_out,
                                    Real tolerance) {
    IsoIntersection<Real> result;
    result.cubic = cubic;
    result.starts_inside = result.cubic.c[0] >= 0;
    if (!(t_out >= t_in)) return result;

    // The tolerance is a distance in cells; t advances |d| cells per unit.
    const Real speed = glm::length(d);
    const Real s_tolerance = speed > 0 ? tolerance / speed : tolerance;
    const FirstRoot<Real> root = first_root(result.cubic, t_out - t_in, s_tolerance, value_scale);
    result.kind = root.kind;
    result.t = std::min(t_in + root.s, t_out);
    result.extremum_count = root.extremum_count;
    for (int i = 0; i < root.extremum_count; ++i) result.extrema[i] = t_in + root.extrema[i];
    return result;
}

template bool clear_of_zero(const Cubic<float>&, float, float);
template float corner_value_scale(const std::array<float, 8>&, float);
template bool clear_of_zero(const Cubic<double>&, double, double);
template double corner_value_scale(const std::array<double, 8>&, double);
template float zero_band(const Cubic<float>&, float, float);
template FirstRoot<float> first_root(const Cubic<float>&, float, float, float);
template Cubic<float> ray_cubic(const std::array<float, 8>&, float, const glm::vec<3, float>&,
                                const glm::vec<3, float>&, float);
template IsoIntersection<float> iso_intersect(const std::array<float, 8>&, float,
                                              const glm::vec<3, float>&, const glm::vec<3, float>&,
                                              float, float, float);
template IsoIntersection<float> iso_intersect(const Cubic<float>&, float, const glm::vec<3, float>&,
                                              float, float, float);
template IsoIntersection<double> iso_intersect(const Cubic<double>&, double,
                                               const glm::vec<3, double>&, double, double, double);
template double zero_band(const Cubic<double>&, double, double);
template FirstRoot<double> first_root(const Cubic<double>&, double, double, double);
template Cubic<double> ray_cubic(const std::array<double, 8>&, double, const glm::vec<3, double>&,
                                 const glm::vec<3, double>&, double);
template IsoIntersection<double> iso_intersect(const std::array<double, 8>&, double,
                                               const glm::vec<3, double>&,
                                               const glm::vec<3, double>&, double, double, double);

const char* root_kind_name(RootKind kind) {
    switch (kind) {
        case RootKind::none:
            return "none";
        case RootKind::at_start:
            return "at_start";
        case RootKind::crossing:
            return "crossing";
        case RootKind::tangent:
            return "tangent";
    }
    return "?";
}

}  // namespace lbmtrace::render
