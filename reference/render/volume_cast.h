#pragma once
// The `cast` baseline (DESIGN.md, "Rendering"): fixed-step ray casting of the iso-surface, as GPU
// volume ray casters do it. The ray is clipped to the dual grid's box, the trilinear interpolant
// is sampled every `step` cells along it, and the first sign change of (value - iso) between two
// consecutive samples brackets the hit, which N bisection steps may then narrow. Unlike the exact
// tracer (dda + iso_intersect) it misses every feature whose chord along the ray falls between
// two samples: a one-cell droplet at step 1, a thin sheet, a ray grazing the surface.
//
// Hit rule. After the N bisection steps the hit is the linear interpolation (one secant step)
// between the two samples that bracket the crossing, never the later sample: it takes no extra
// sample, its error shrinks as step^2 instead of step for a surface the ray crosses at an angle,
// and it always lies inside the bracket. N = 0 therefore costs exactly the march's samples.
//
// Sides. A sample is inside (liquid) when value >= iso, as iso_intersect's starts_inside counts
// it. A ray that starts inside reports starts_inside and its hit is where it first leaves the
// liquid (the exit that a refracted ray looks for); one that starts outside hits where it enters.
//
// Normal: the liquid's outward unit normal, -grad / |grad|, with the gradient of the interpolant
// taken by central differences of step `normal_step` cells along each axis at the hit (6
// samples); the zero vector where that gradient vanishes. Instantiated for float and double.
#include <cstdint>

#include <glm/vec3.hpp>

#include "reference/render/dda.h"  // DdaRay
#include "reference/render/volume.h"

namespace lbmtrace::render {

/// The cost parameters of `cast`.
template <class T>
struct CastSettings {
    T step = 1;               ///< distance between samples along the ray, in cells (> 0)
    int bisection_steps = 0;  ///< bisection steps on the bracketing pair (>= 0), 1 sample each
    T normal_step = T(0.5);   ///< central-difference step for the normal, in cells (> 0)
    bool compute_normal = true;
};

/// What one cast found, with what the ray debugger and the report print.
template <class T>
struct CastHit {
    bool hit = false;            ///< a sign change was found in the ray's range inside the box
    bool starts_inside = false;  ///< the first sample (at the clipped t_in) has value >= iso
    T t = 0;                     ///< the ray parameter of the hit, when hit
    glm::vec<3, T> position{0};  ///< origin + t * direction, when hit
    glm::vec<3, T> normal{0};    ///< outward unit normal at the hit (zero if not computed)
    T t_before = 0;              ///< the bracket [t_before, t_after] after bisection, when hit
    T t_after = 0;
    T t_in = 0;  ///< the ray's range clipped to the dual grid's box (both 0 when missed)
    T t_out = 0;
    std::int64_t samples = 0;  ///< every interpolant sample taken: march + bisection + normal
};

/// Casts `ray` (origin + t direction, t in [t_min, t_max]; any non-zero finite direction, cells
/// as units) through `volume` at settings.step cells per sample, from the ray's entry into the
/// dual grid's box to its exit (the last sample sits exactly at the exit). Sample k is at
/// t_in + k * step / |direction| (from k, no accumulated drift). A ray that misses the box takes
/// no sample and reports no hit. Throws std::invalid_argument for a zero or non-finite
/// direction, a step or normal_step that is not positive and finite, or bisection_steps < 0.
template <class T>
CastHit<T> cast_ray(const Volume<T>& volume, T iso, const DdaRay<T>& ray,
                    const CastSettings<T>& settings = {});

/// Throws std::invalid_argument for a step or (with compute_normal) normal_step that is not
/// positive and finite, or bisection_steps < 0: what cast_ray checks of its settings.
template <class T>
void check_cast_settings(const CastSettings<T>& settings);

/// The liquid's outward unit normal at p by central differences of the interpolant with step h
/// (6 samples): -grad / |grad|, or the zero vector where the difference gradient vanishes.
template <class T>
glm::vec<3, T> central_difference_normal(const Volume<T>& volume, const glm::vec<3, T>& p, T h);

}  // namespace lbmtrace::render
