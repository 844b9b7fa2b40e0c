#pragma once
// Exact ray / iso-surface intersection inside one dual cell (Marmitt, Kleer, Wald, Friedrich and
// Slusallek, "Fast and accurate ray-voxel intersection techniques for iso-surface ray tracing",
// VMV 2004). Along a ray the trilinear interpolant is a cubic in t; its first root is bracketed by
// splitting the segment at the cubic's extrema and refined, so a droplet lying wholly between the
// ray's entry and exit faces is found.
//
// Touching counts as a hit: where the cubic has an extremum whose value is within rounding of
// zero (a tangent ray, a double root) there is no sign change to find, yet rays an epsilon closer
// do hit; reporting it keeps the hit set closed, and at grazing incidence Fresnel reflects all
// (R = 1), so the tracer's continuation barely bends. Likewise a value within rounding of the
// iso value at t_in is a hit at t_in, so a root on a face that two cells share is found by one of
// them whichever way rounding falls; rays leaving a hit are offset along the normal, far beyond
// that band.
//
// Corners come as Volume::corners() gives them: corner n at local (n & 1, (n >> 1) & 1,
// (n >> 2) & 1), i.e. c_ijk at index i + 2j + 4k. Instantiated for float and double.
#include <array>

#include <glm/vec3.hpp>

namespace lbmtrace::render {

/// A cubic c[0] + c[1] s + c[2] s^2 + c[3] s^3.
template <typename Real>
struct Cubic {
    std::array<Real, 4> c{};

    /// The value at s (Horner).
    Real operator()(Real s) const { return ((c[3] * s + c[2]) * s + c[1]) * s + c[0]; }
    /// The first derivative at s.
    Real derivative(Real s) const { return (Real(3) * c[3] * s + Real(2) * c[2]) * s + c[1]; }
};

/// How the first root was found.
enum class RootKind {
    none,      ///< no root in the segment
    at_start,  ///< the segment starts on the surface (value within rounding of the iso value)
    crossing,  ///< a sign change, refined to the tolerance
    tangent,   ///< an extremum within rounding of the iso value: the ray touches the surface
};

/// "none", "at_start", "crossing" or "tangent" (the ray log's root detail).
const char* root_kind_name(RootKind kind);

/// The first root of a cubic on [0, s_end], with the extrema that split the segment.
template <typename Real>
struct FirstRoot {
    RootKind kind = RootKind::none;
    Real s = 0;                     ///< the root, when kind != none
    int extremum_count = 0;         ///< extrema strictly inside (0, s_end)
    std::array<Real, 2> extrema{};  ///< their s, ascending
};

/// Below this |f(s)| the computed sign of f is rounding noise and f counts as zero: 16 eps times
/// (value_scale + sum |c_i| |s|^i), a bound on the error of the coefficients and of Horner.
template <typename Real>
Real zero_band(const Cubic<Real>& f, Real s, Real value_scale);

/// Whether f stays farther from 0 than twice its zero band at s_end over all of [0, s_end]: its
/// Bernstein coefficients on that interval, which bound it (convex hull), share a sign with that
/// margin. first_root then finds no root of any kind there (the margin covers the rounding of
/// the coefficients and of Horner). No square root and no root search, only two divisions by 3:
/// a cheap early answer for a segment that holds no root.
template <typename Real>
bool clear_of_zero(const Cubic<Real>& f, Real s_end, Real value_scale);

/// The first root of `f` on [0, s_end] (s_end >= 0), to within s_tolerance in s. `value_scale`
/// is the magnitude of the values f was computed from (its rounding sets what counts as zero).
template <typename Real>
FirstRoot<Real> first_root(const Cubic<Real>& f, Real s_end, Real s_tolerance, Real value_scale);

/// The result of iso_intersect, with what the ray debugger prints.
template <typename Real>
struct IsoIntersection {
    RootKind kind = RootKind::none;
    Real t = 0;                     ///< the ray parameter of the first root, when hit()
    bool starts_inside = false;     ///< the value at t_in is >= iso (the ray starts in the liquid)
    Cubic<Real> cubic;              ///< interpolant minus iso at o + (t_in + s) d, a cubic in s
    int extremum_count = 0;         ///< extrema of the cubic strictly inside (t_in, t_out)
    std::array<Real, 2> extrema{};  ///< their t, ascending

    /// Whether the segment holds a root.
    bool hit() const { return kind != RootKind::none; }
};

/// The trilinear interpolant of `corners` minus `iso` along o + t d, as a cubic in s = t - t0
/// (expanded exactly from the trilinear form; o and d in the cell's local coordinates).
template <typename Real>
Cubic<Real> ray_cubic(const std::array<Real, 8>& corners, Real iso, const glm::vec<3, Real>& o,
                      const glm::vec<3, Real>& d, Real t0);

/// The magnitude of the values a cell's cubic is computed from: max |corner - iso|.
template <typename Real>
Real corner_value_scale(const std::array<Real, 8>& corners, Real iso);

/// The first t in [t_in, t_out] where the ray o + t d (local coordinates of the dual cell with
/// these corner values) meets the iso-surface, to within `tolerance` cells along the ray
/// (|dt| * |d| <= tolerance). A segment starting on the surface hits at t_in; a ray touching the
/// surface at an extremum of the cubic hits there (RootKind::tangent).
template <typename Real>
IsoIntersection<Real> iso_intersect(const std::array<Real, 8>& corners, Real iso,
                                    const glm::vec<3, Real>& o, const glm::vec<3, Real>& d,
                                    Real t_in, Real t_out, Real tolerance = Real(1e-6));
/// The same on a cubic already set up, ray_cubic(corners, iso, o, d, t_in), with the corners'
/// corner_value_scale: a caller that tested the cubic first (clear_of_zero) sets it up once.
template <typename Real>
IsoIntersection<Real> iso_intersect(const Cubic<Real>& cubic, Real value_scale,
                                    const glm::vec<3, Real>& d, Real t_in, Real t_out,
                                    Real tolerance = Real(1e-6));

}  // namespace lbmtrace::render
