// The per-cell cubic root finder against dense sampling, plus constructed tangent, multi-root,
// on-surface and one-cell-droplet cases.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "reference/render/iso_intersect.h"

namespace lbmtrace::render {
namespace {

template <typename Real>
using Vec3 = glm::vec<3, Real>;
template <typename Real>
using Corners = std::array<Real, 8>;

// The trilinear interpolant straight from its definition, independent of ray_cubic's expansion.
double trilinear_reference(const Corners<double>& c, const glm::dvec3& p) {
    double value = 0;
    for (int n = 0; n < 8; ++n) {
        const double wu = (n & 1) ? p.x : 1 - p.x;
        const double wv = (n & 2) ? p.y : 1 - p.y;
        const double ww = (n & 4) ? p.z : 1 - p.z;
        value += c[n] * wu * wv * ww;
    }
    return value;
}

// Corner values of iso + scale * (u - a)(v - b)(w - c): along the diagonal u = v = w = t the
// cubic is scale * (t - a)(t - b)(t - c), with exactly known roots.
template <typename Real>
Corners<Real> product_cell(double a, double b, double c, double scale, double iso) {
    Corners<Real> corners;
    for (int n = 0; n < 8; ++n) {
        corners[n] = Real(iso + scale * ((n & 1) - a) * (((n >> 1) & 1) - b) * ((n >> 2) - c));
    }
    return corners;
}

// Corner values of iso + scale * (u - a)(v - b), constant in w.
template <typename Real>
Corners<Real> bilinear_cell(double a, double b, double scale, double iso) {
    Corners<Real> corners;
    for (int n = 0; n < 8; ++n) {
        corners[n] = Real(iso + scale * ((n & 1) - a) * (((n >> 1) & 1) - b));
    }
    return corners;
}

// Where the line o + t d crosses the unit cube (slab method); false if it misses.
bool clip_to_cell(const glm::dvec3& o, const glm::dvec3& d, double& t_in, double& t_out) {
    t_in = -std::numeric_limits<double>::infinity();
    t_out = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
        if (d[a] == 0) {
            if (o[a] < 0 || o[a] > 1) return false;
            continue;
        }
        double t0 = (0 - o[a]) / d[a], t1 = (1 - o[a]) / d[a];
        if (t0 > t1) std::swap(t0, t1);
        t_in = std::max(t_in, t0);
        t_out = std::min(t_out, t1);
    }
    return t_in < t_out;
}

struct RandomCase {
    Corners<double> corners;
    double iso = 0.5;
    glm::dvec3 o, d;
    double t_in = 0, t_out = 0;
};

// Fill-level-like corners (uniform, or mixed with exact 0 and 1 as in gas and liquid cells),
// directions with zero components (degenerate cubics) and non-unit speeds, segments clipped to
// the cell or inside it.
RandomCase random_case(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> unit(0, 1), wide(-1, 2);
    std::normal_distribution<double> normal;
    RandomCase c;
    const bool mixed = unit(rng) < 0.4;
    for (double& v : c.corners) {
        const double pick = unit(rng);
        v = !mixed ? unit(rng) : pick < 0.3 ? 0.0 : pick < 0.6 ? 1.0 : unit(rng);
    }
    for (;;) {
        c.d = {normal(rng), normal(rng), normal(rng)};
        const double kind = unit(rng);
        if (kind < 0.1) {
            c.d[int(unit(rng) * 3) % 3] = 0;  // the cubic drops to a quadratic
        } else if (kind < 0.15) {
            const int keep = int(unit(rng) * 3) % 3;  // axis-parallel: linear
            for (int a = 0; a < 3; ++a) c.d[a] = a == keep ? (unit(rng) < 0.5 ? -1 : 1) : 0;
        }
        c.d = glm::normalize(c.d);
        if (unit(rng) < 0.2) c.d *= std::exp(std::log(10.0) * wide(rng) * 2 / 3);  // 0.2..10
        c.o = {wide(rng), wide(rng), wide(rng)};
        if (!clip_to_cell(c.o, c.d, c.t_in, c.t_out)) continue;
        if (unit(rng) < 0.3) {
            double a = c.t_in + unit(rng) * (c.t_out - c.t_in);
            double b = c.t_in + unit(rng) * (c.t_out - c.t_in);
            if (a > b) std::swap(a, b);
            c.t_in = a;
            c.t_out = b;
        }
        return c;
    }
}

// Dense sampling of the cubic (1e5 intervals) for its first sign change, then bisection to the
// last bit. Returns false when no sample pair brackets a root (and f(t_in) != 0).
struct DenseResult {
    bool hit = false;
    double t = 0;
    int sign_changes = 0;
};

DenseResult dense_first_root(const RandomCase& c, std::vector<double>& buffer) {
    constexpr int samples = 100000;
    const Cubic<double> f = ray_cubic(c.corners, c.iso, c.o, c.d, c.t_in);
    const double length = c.t_out - c.t_in;
    buffer.resize(samples + 1);
    for (int i = 0; i <= samples; ++i) buffer[i] = f(length * i / samples);
    DenseResult result;
    if (buffer[0] == 0) {
        result.hit = true;
        result.t = c.t_in;
    }
    for (int i = 0; i < samples; ++i) {
        if ((buffer[i] >= 0) == (buffer[i + 1] >= 0)) continue;
        if (++result.sign_changes > 1 || result.hit) continue;
        double lo = length * i / samples, hi = length * (i + 1) / samples;
        const bool lo_inside = buffer[i] >= 0;
        for (int step = 0; step < 64 && lo < hi; ++step) {
            const double mid = lo + (hi - lo) / 2;
            if (mid <= lo || mid >= hi) break;
            ((f(mid) >= 0) == lo_inside ? lo : hi) = mid;
        }
        result.hit = true;
        result.t = c.t_in + lo + (hi - lo) / 2;
    }
    return result;
}

template <typename Real>
Real speed_of(const Vec3<Real>& d) {
    return glm::length(d);
}

// How far (in t) a computed root may lie from the exact one: the requested tolerance, plus the
// rounding band of the cubic's values turned into t by its slope.
template <typename Real>
double root_bound(const IsoIntersection<Real>& r, const Corners<Real>& corners, Real iso,
                  double t_in, double t_exact, double speed) {
    double scale = 0;
    for (const Real c : corners) scale = std::max(scale, std::abs(double(c) - double(iso)));
    Cubic<double> f;
    for (int i = 0; i < 4; ++i) f.c[i] = r.cubic.c[i];
    const double s = t_exact - t_in;
    const double band = 16 * std::numeric_limits<Real>::epsilon() *
                        (scale + std::abs(f.c[0]) + std::abs(f.c[1] * s) +
                         std::abs(f.c[2] * s * s) + std::abs(f.c[3] * s * s * s));
    const double slope = std::abs(f.derivative(s));
    return 1e-6 / speed + (slope > 0 ? 2 * band / slope : 0);
}

// ---------------------------------------------------------------------------------------------
// The cubic's expansion

TEST(IsoIntersect, CubicMatchesTrilinear) {
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> unit(0, 1);
    double worst_double = 0, worst_float = 0;  // |error| / zero_band
    constexpr int cases = 10000;
    for (int n = 0; n < cases; ++n) {
        const RandomCase c = random_case(rng);
        const Cubic<double> f = ray_cubic(c.corners, c.iso, c.o, c.d, c.t_in);
        Corners<float> corners_f;
        for (int i = 0; i < 8; ++i) corners_f[i] = float(c.corners[i]);
        const Vec3<float> o_f(c.o), d_f(c.d);
        const Cubic<float> f_f = ray_cubic(corners_f, 0.5f, o_f, d_f, float(c.t_in));
        double scale = 0, scale_f = 0;
        for (int i = 0; i < 8; ++i) {
            scale = std::max(scale, std::abs(c.corners[i] - c.iso));
            scale_f = std::max(scale_f, std::abs(double(corners_f[i]) - 0.5));
        }
        for (int k = 0; k < 8; ++k) {
            const double s = unit(rng) * (c.t_out - c.t_in);
            const double exact = trilinear_reference(c.corners, c.o + (c.t_in + s) * c.d) - c.iso;
            worst_double = std::max(worst_double, std::abs(f(s) - exact) / zero_band(f, s, scale));
            // Float against the exact value for its own (rounded) inputs.
            Corners<double> promoted;
            for (int i = 0; i < 8; ++i) promoted[i] = corners_f[i];
            const glm::dvec3 p =
                glm::dvec3(o_f) + (double(float(c.t_in)) + double(float(s))) * glm::dvec3(d_f);
            const double exact_f = trilinear_reference(promoted, p) - 0.5;
            worst_float =
                std::max(worst_float, std::abs(double(f_f(float(s))) - exact_f) /
                                          double(zero_band(f_f, float(s), float(scale_f))));
        }
    }
    std::printf(
        "cubic vs trilinear, %d cells x 8 points: worst |error| / zero_band = %.3g (double), "
        "%.3g (float); bound 1\n",
        cases, worst_double, worst_float);
    EXPECT_LT(worst_double, 1.0);
    EXPECT_LT(worst_float, 1.0);
}

// ---------------------------------------------------------------------------------------------
// The early answer: a segment clear_of_zero holds no root of any kind

// On random cells, on cells whose diagonal cubic touches or nearly touches the iso value
// (product_cell with a double root, shifted by a few rounding bands) and on segments that start
// within rounding of it: wherever clear_of_zero says so, iso_intersect finds nothing; and it
// says so for most segments without a root.
template <typename Real>
void check_clear_of_zero(const char* precision) {
    std::mt19937_64 rng(77);
    std::uniform_real_distribution<double> unit(0, 1);
    int clear = 0, rootless = 0, wrong = 0, near_tangent = 0;
    constexpr int cases = 20000;
    for (int n = 0; n < cases; ++n) {
        Corners<Real> corners;
        Real iso = Real(0.5);
        Vec3<Real> o, d;
        Real t_in, t_out;
        if (n % 4 == 2) {
            // A face of values a few ulps above iso at the entry, rising along x: a root at
            // the start (within rounding), with every Bernstein coefficient positive.
            const Real above = Real(n % 9) * std::numeric_limits<Real>::epsilon();
            for (int i = 0; i < 8; ++i) corners[i] = iso + above + Real(i & 1);
            o = Vec3<Real>(0, Real(0.5), Real(0.5));
            d = Vec3<Real>(1, 0, 0);
            t_in = 0;
            t_out = 1;
            ++near_tangent;
        } else if (n % 4 == 3) {
            // (t - a)^2 (t - c) scaled on the diagonal, moved off the iso value by k bands.
            const double a = 0.2 + 0.6 * unit(rng), k = double(n % 7) - 3;
            const double shift = k * 16 * std::numeric_limits<Real>::epsilon();
            const Corners<double> c = product_cell<double>(a, a, 3.0, 1.0, 0.5 + shift);
            for (int i = 0; i < 8; ++i) corners[i] = Real(c[i]);
            o = Vec3<Real>(0);
            d = Vec3<Real>(1);
            t_in = 0;
            t_out = 1;
            ++near_tangent;
        } else {
            const RandomCase c = random_case(rng);
            for (int i = 0; i < 8; ++i) corners[i] = Real(c.corners[i]);
            o = Vec3<Real>(c.o);
            d = Vec3<Real>(c.d);
            t_in = Real(c.t_in);
            t_out = std::max(Real(c.t_out), t_in);
        }
        const IsoIntersection<Real> full = iso_intersect(corners, iso, o, d, t_in, t_out);
        const Cubic<Real> f = ray_cubic(corners, iso, o, d, t_in);
        const bool says_clear = clear_of_zero(f, t_out - t_in, corner_value_scale(corners, iso));
        rootless += !full.hit();
        clear += says_clear;
        if (says_clear && full.hit() && ++wrong <= 5)
            ADD_FAILURE() << precision << " case " << n << ": clear_of_zero, but a "
                          << root_kind_name(full.kind) << " root at t " << full.t;
    }
    std::printf(
        "clear_of_zero (%s), %d cases (%d near a touch): %d clear of %d without a root "
        "(%.0f%%), %d clear with a root (bound 0)\n",
        precision, cases, near_tangent, clear, rootless, 100.0 * clear / std::max(rootless, 1),
        wrong);
    EXPECT_EQ(wrong, 0);
    EXPECT_GT(clear, rootless / 2);
}

TEST(IsoIntersect, ClearOfZeroNeverHidesARoot) {
    check_clear_of_zero<double>("double");
    check_clear_of_zero<float>("float");
}

// ---------------------------------------------------------------------------------------------
// Random cells against dense sampling

TEST(IsoIntersect, FirstRootMatchesDenseSampling) {
    const auto start = std::chrono::steady_clock::now();
    std::mt19937_64 rng(2004);
    std::vector<double> buffer;
    constexpr int cases = 10000;
    int hits = 0, mismatches = 0, tangents = 0, multi_root = 0, at_start = 0;
    double worst_dt = 0;  // |dt| * |d|, cells along the ray
    for (int n = 0; n < cases; ++n) {
        const RandomCase c = random_case(rng);
        const IsoIntersection<double> r =
            iso_intersect(c.corners, c.iso, c.o, c.d, c.t_in, c.t_out);
        const DenseResult reference = dense_first_root(c, buffer);
        tangents += r.kind == RootKind::tangent;
        at_start += r.kind == RootKind::at_start;
        multi_root += reference.sign_changes >= 2;
        EXPECT_EQ(r.starts_inside, r.cubic.c[0] >= 0);
        if (r.hit() != reference.hit) {
            ++mismatches;
            ADD_FAILURE() << "case " << n << ": solver hit " << r.hit() << ", dense sampling "
                          << reference.hit << " (t " << r.t << " vs " << reference.t << ")";
            continue;
        }
        if (!r.hit()) continue;
        ++hits;
        EXPECT_GE(r.t, c.t_in);
        EXPECT_LE(r.t, c.t_out);
        const double dt = std::abs(r.t - reference.t) * speed_of(c.d);
        worst_dt = std::max(worst_dt, dt);
        EXPECT_LE(dt, 1e-6) << "case " << n;
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf(
        "dense sampling (1e5 samples/segment), %d cases: %d hits, %d with 2+ roots, "
        "%d at start, %d tangent, %d existence mismatches (bound 0); worst |dt| = %.3g "
        "cells (bound 1e-6); %.2f s\n",
        cases, hits, multi_root, at_start, tangents, mismatches, worst_dt, seconds);
    EXPECT_GT(hits, cases / 4);
    EXPECT_GT(multi_root, 100);
}

// Float against double on the same (rounded) inputs: roots agree to the tolerance plus what
// float's rounding band allows at the root's slope; existence may differ only where the double
// cubic comes within float's band of zero.
TEST(IsoIntersect, FloatMatchesDouble) {
    std::mt19937_64 rng(7);
    constexpr int cases = 10000;
    int hits = 0, excused = 0;
    double worst_dt = 0, worst_ratio = 0;
    for (int n = 0; n < cases; ++n) {
        const RandomCase c = random_case(rng);
        Corners<float> corners_f;
        Corners<double> promoted;
        for (int i = 0; i < 8; ++i) promoted[i] = corners_f[i] = float(c.corners[i]);
        const Vec3<float> o_f(c.o), d_f(c.d);
        const float t_in = float(c.t_in), t_out = float(c.t_out);
        const IsoIntersection<float> r = iso_intersect(corners_f, 0.5f, o_f, d_f, t_in, t_out);
        const IsoIntersection<double> ref = iso_intersect(
            promoted, 0.5, glm::dvec3(o_f), glm::dvec3(d_f), double(t_in), double(t_out));
        // The double cubic's closest approach to zero on the segment.
        double nearest = std::min(std::abs(ref.cubic(0)), std::abs(ref.cubic(t_out - t_in)));
        for (int i = 0; i < ref.extremum_count; ++i) {
            nearest = std::min(nearest, std::abs(ref.cubic(ref.extrema[i] - t_in)));
        }
        double scale = 0;
        for (const double v : promoted) scale = std::max(scale, std::abs(v - 0.5));
        const double band_f = 16 * std::numeric_limits<float>::epsilon() * 4 * (scale + 1);
        if (r.hit() != ref.hit()) {
            if (nearest <= band_f) {
                ++excused;
                continue;
            }
            ADD_FAILURE() << "case " << n << ": float hit " << r.hit() << ", double " << ref.hit()
                          << ", nearest approach " << nearest;
            continue;
        }
        if (!r.hit()) continue;
        ++hits;
        const double speed = speed_of(glm::dvec3(d_f));
        const double dt = std::abs(double(r.t) - ref.t);
        const double bound = root_bound(r, corners_f, 0.5f, t_in, ref.t, speed) +
                             2 * std::numeric_limits<float>::epsilon() * std::abs(ref.t);
        if (ref.kind == RootKind::tangent || r.kind == RootKind::tangent) {
            ++excused;  // a double root moves by sqrt(band): checked in the tangent tests
            continue;
        }
        worst_dt = std::max(worst_dt, dt * speed);
        worst_ratio = std::max(worst_ratio, dt / bound);
        EXPECT_LE(dt, bound) << "case " << n;
    }
    std::printf(
        "float vs double, %d cases: %d hits, %d near-tangent excused; worst |dt| = %.3g "
        "cells, worst |dt| / (1e-6 + float band / slope) = %.3g (bound 1)\n",
        cases, hits, excused, worst_dt, worst_ratio);
    EXPECT_LT(excused, cases / 100);
}

// ---------------------------------------------------------------------------------------------
// Constructed cases, in float and double

template <typename Real>
class IsoIntersectCases : public ::testing::Test {};
using RealTypes = ::testing::Types<float, double>;
TYPED_TEST_SUITE(IsoIntersectCases, RealTypes);

// How far a double root may move: a perturbation delta of the values moves it by
// sqrt(delta / (f''/2)).
template <typename Real>
double double_root_bound(double curvature_half) {
    const double band = 16 * std::numeric_limits<Real>::epsilon() * 4;
    return std::sqrt(2 * band / std::abs(curvature_half)) + 1e-6;
}

TYPED_TEST(IsoIntersectCases, ExactDoubleRootIsATangentHit) {
    using Real = TypeParam;
    // (s - 0.5)^2 (s - 0.75): every coefficient and the extremum are exact in binary.
    const Cubic<Real> f{{Real(-0.1875), Real(1), Real(-1.75), Real(1)}};
    const FirstRoot<Real> root = first_root(f, Real(1), Real(1e-6), Real(1));
    EXPECT_EQ(root.kind, RootKind::tangent);
    EXPECT_EQ(root.s, Real(0.5));
    ASSERT_EQ(root.extremum_count, 2);
    EXPECT_EQ(root.extrema[0], Real(0.5));
    EXPECT_NEAR(root.extrema[1], 2.0 / 3, 1e-6);

    // The same through the cell: iso + (u - 0.5)(v - 0.5), inside (>= 0) everywhere along
    // u = v = t, touching at t = 0.5 from the inside; and its negation, touching from outside.
    for (const double sign : {1.0, -1.0}) {
        const Corners<Real> corners = bilinear_cell<Real>(0.5, 0.5, sign, 0.5);
        const IsoIntersection<Real> r = iso_intersect(
            corners, Real(0.5), Vec3<Real>(0, 0, Real(0.3)), Vec3<Real>(1, 1, 0), Real(0), Real(1));
        EXPECT_EQ(r.kind, RootKind::tangent) << "sign " << sign;
        EXPECT_EQ(r.t, Real(0.5));
        EXPECT_EQ(r.starts_inside, sign > 0);
    }
}

TYPED_TEST(IsoIntersectCases, RoundedDoubleRootsAreFound) {
    using Real = TypeParam;
    // k (s - a)^2 (s - b) with a, b not dyadic: rounding leaves the extremum slightly off zero,
    // either side. Every case must still hit, at a (tangent) or within sqrt(band) of it.
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> unit(0, 1);
    constexpr int cases = 10000;
    int tangents = 0, crossings = 0, misses = 0;
    double worst = 0, worst_ratio = 0;
    for (int n = 0; n < cases; ++n) {
        const double a = 0.05 + 0.9 * unit(rng);
        const double b = unit(rng) < 0.5 ? a + 0.05 + 2 * unit(rng) : -unit(rng);
        const double k = (unit(rng) < 0.5 ? -1 : 1) * (0.2 + 2 * unit(rng));
        // k (s^3 - (2a + b) s^2 + (a^2 + 2ab) s - a^2 b)
        const Cubic<Real> f{
            {Real(-k * a * a * b), Real(k * (a * a + 2 * a * b)), Real(-k * (2 * a + b)), Real(k)}};
        const FirstRoot<Real> root = first_root(f, Real(1), Real(1e-6), Real(0));
        if (root.kind == RootKind::none) {
            ++misses;
            ADD_FAILURE() << "missed double root at " << a << " (b " << b << ", k " << k << ")";
            continue;
        }
        tangents += root.kind == RootKind::tangent;
        crossings += root.kind == RootKind::crossing;
        const double error = std::abs(double(root.s) - a);
        const double bound = double_root_bound<Real>(k * (a - b)) * std::max(1.0, std::abs(k));
        worst = std::max(worst, error);
        worst_ratio = std::max(worst_ratio, error / bound);
        EXPECT_LE(error, bound) << "a " << a << " b " << b << " k " << k;
    }
    std::printf(
        "rounded double roots (%s), %d cases: %d tangent, %d crossing, %d missed (bound "
        "0); worst |s - a| = %.3g, worst / sqrt-band bound = %.3g (bound 1)\n",
        sizeof(Real) == 4 ? "float" : "double", cases, tangents, crossings, misses, worst,
        worst_ratio);
    EXPECT_GT(tangents, 0);
}

TYPED_TEST(IsoIntersectCases, DoubleRootThroughCorners) {
    using Real = TypeParam;
    // iso + k (u - a)(v - a) along u = v = t in a plane w = const: a double root at t = a from
    // rounded corner values.
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> unit(0, 1);
    constexpr int cases = 1000;
    int tangents = 0;
    double worst = 0;
    for (int n = 0; n < cases; ++n) {
        const double a = 0.05 + 0.9 * unit(rng), k = unit(rng) < 0.5 ? -0.8 : 0.8;
        const Corners<Real> corners = bilinear_cell<Real>(a, a, k, 0.5);
        const Vec3<Real> o(0, 0, Real(unit(rng))), d(1, 1, 0);
        const IsoIntersection<Real> r = iso_intersect(corners, Real(0.5), o, d, Real(0), Real(1));
        ASSERT_TRUE(r.hit()) << "a " << a << " k " << k;
        tangents += r.kind == RootKind::tangent;
        const double error = std::abs(double(r.t) - a);
        worst = std::max(worst, error);
        EXPECT_LE(error, double_root_bound<Real>(k)) << "a " << a;
    }
    std::printf(
        "double roots through corners (%s), %d cases: %d tangent, all hit; worst |t - a| "
        "= %.3g (bound %.3g)\n",
        sizeof(Real) == 4 ? "float" : "double", cases, tangents, worst,
        double_root_bound<Real>(0.8));
}

TYPED_TEST(IsoIntersectCases, DoubleRootAfterACrossing) {
    using Real = TypeParam;
    // (t - a)^2 (t - b) along the diagonal: with b = 0.75 the first root is the tangent at 0.5;
    // with b = 0.25 it is the crossing at 0.25, before the tangent.
    const Vec3<Real> o(0), d(1);
    const Corners<Real> tangent_first = product_cell<Real>(0.5, 0.5, 0.75, 1, 0.5);
    const IsoIntersection<Real> r1 =
        iso_intersect(tangent_first, Real(0.5), o, d, Real(0), Real(1));
    EXPECT_EQ(r1.kind, RootKind::tangent);
    EXPECT_NEAR(r1.t, 0.5, double_root_bound<Real>(0.25));
    EXPECT_FALSE(r1.starts_inside);

    const Corners<Real> crossing_first = product_cell<Real>(0.5, 0.5, 0.25, 1, 0.5);
    const IsoIntersection<Real> r2 =
        iso_intersect(crossing_first, Real(0.5), o, d, Real(0), Real(1));
    EXPECT_EQ(r2.kind, RootKind::crossing);
    EXPECT_NEAR(r2.t, 0.25, root_bound(r2, crossing_first, Real(0.5), 0, 0.25, std::sqrt(3.0)));
}

TYPED_TEST(IsoIntersectCases, FirstOfThreeRoots) {
    using Real = TypeParam;
    // (t - 0.2)(t - 0.5)(t - 0.8) along the diagonal, walked both ways.
    const Corners<Real> corners = product_cell<Real>(0.2, 0.5, 0.8, 2, 0.5);
    const double speed = std::sqrt(3.0);
    const IsoIntersection<Real> forward =
        iso_intersect(corners, Real(0.5), Vec3<Real>(0), Vec3<Real>(1), Real(0), Real(1));
    EXPECT_EQ(forward.kind, RootKind::crossing);
    const double bound = root_bound(forward, corners, Real(0.5), 0, 0.2, speed);
    EXPECT_NEAR(forward.t, 0.2, bound);
    ASSERT_EQ(forward.extremum_count, 2);
    EXPECT_NEAR(forward.extrema[0], 0.5 - std::sqrt(0.03), 1e-6);
    EXPECT_NEAR(forward.extrema[1], 0.5 + std::sqrt(0.03), 1e-6);

    const IsoIntersection<Real> backward =
        iso_intersect(corners, Real(0.5), Vec3<Real>(1), Vec3<Real>(-1), Real(0), Real(1));
    EXPECT_EQ(backward.kind, RootKind::crossing);
    EXPECT_NEAR(backward.t, 0.2, bound);
    EXPECT_TRUE(backward.starts_inside);

    // Starting past the first root finds the second, then the third.
    const IsoIntersection<Real> second =
        iso_intersect(corners, Real(0.5), Vec3<Real>(0), Vec3<Real>(1), Real(0.3), Real(1));
    EXPECT_NEAR(second.t, 0.5, root_bound(second, corners, Real(0.5), 0.3, 0.5, speed));
    const IsoIntersection<Real> third =
        iso_intersect(corners, Real(0.5), Vec3<Real>(0), Vec3<Real>(1), Real(0.6), Real(1));
    EXPECT_NEAR(third.t, 0.8, root_bound(third, corners, Real(0.5), 0.6, 0.8, speed));
    std::printf("three roots (%s): first at %.9f (exact 0.2), from the far end %.9f; bound %.3g\n",
                sizeof(Real) == 4 ? "float" : "double", double(forward.t), double(backward.t),
                bound);
}

TYPED_TEST(IsoIntersectCases, SegmentStartingOnTheSurface) {
    using Real = TypeParam;
    // iso + (u - 0.5): the plane u = 0.5. Segments starting on it hit at t_in, whichever way
    // they go; one starting just off it finds nothing or the plane ahead.
    const Corners<Real> plane = {0, 1, 0, 1, 0, 1, 0, 1};
    std::mt19937_64 rng(9);
    std::normal_distribution<double> normal;
    for (int n = 0; n < 100; ++n) {
        const Vec3<Real> d(glm::normalize(glm::dvec3(normal(rng), normal(rng), normal(rng))));
        const IsoIntersection<Real> r = iso_intersect(
            plane, Real(0.5), Vec3<Real>(Real(0.5), Real(0.3), Real(0.7)), d, Real(0), Real(0.2));
        EXPECT_EQ(r.kind, RootKind::at_start);
        EXPECT_EQ(r.t, Real(0));
        EXPECT_TRUE(r.starts_inside);  // value == iso counts as inside
    }
    // On the plane at t_in = 2, from an origin outside the cell.
    const IsoIntersection<Real> far_start =
        iso_intersect(plane, Real(0.5), Vec3<Real>(0, Real(0.5), Real(0.5)),
                      Vec3<Real>(Real(0.25), 0, 0), Real(2), Real(4));
    EXPECT_EQ(far_start.kind, RootKind::at_start);
    EXPECT_EQ(far_start.t, Real(2));

    // A root exactly on a shared face: the cell below ends on it (its top face at iso), the cell
    // above starts on it. Walking the two in order hits the face, entering or leaving.
    for (const Real below : {Real(0.1), Real(0.9)}) {
        const Corners<Real> lower = {below, below, below, below, 0.5, 0.5, 0.5, 0.5};
        const Corners<Real> upper = {0.5,       0.5,       0.5,       0.5,
                                     1 - below, 1 - below, 1 - below, 1 - below};
        const Vec3<Real> d(Real(0.3), Real(0.1), 1);
        const IsoIntersection<Real> first = iso_intersect(
            lower, Real(0.5), Vec3<Real>(Real(0.2), Real(0.4), 0), d, Real(0), Real(1));
        const IsoIntersection<Real> second = iso_intersect(
            upper, Real(0.5), Vec3<Real>(Real(0.2), Real(0.4), -1), d, Real(1), Real(2));
        const Real t = first.hit() ? first.t : second.t;
        EXPECT_TRUE(first.hit() || second.hit()) << "below " << below;
        EXPECT_NEAR(t, 1.0, 1e-6 / glm::length(glm::dvec3(d)) + 1e-7) << "below " << below;
    }
}

TYPED_TEST(IsoIntersectCases, DegenerateCubics) {
    using Real = TypeParam;
    // Constant: all corners equal.
    const Corners<Real> inside = {1, 1, 1, 1, 1, 1, 1, 1};
    const Corners<Real> on_surface = {0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5};
    const Vec3<Real> o(Real(0.1), Real(0.2), Real(0.3)), d(Real(0.6), Real(0.5), Real(0.4));
    const IsoIntersection<Real> r_in = iso_intersect(inside, Real(0.5), o, d, Real(0), Real(1));
    EXPECT_FALSE(r_in.hit());
    EXPECT_TRUE(r_in.starts_inside);
    EXPECT_EQ(iso_intersect(on_surface, Real(0.5), o, d, Real(0), Real(1)).kind,
              RootKind::at_start);
    // Linear: an axis-parallel ray through iso + (u - 0.3) crosses at u = 0.3.
    const Corners<Real> ramp = {0.2, 1.2, 0.2, 1.2, 0.2, 1.2, 0.2, 1.2};
    const IsoIntersection<Real> linear =
        iso_intersect(ramp, Real(0.5), Vec3<Real>(1, Real(0.5), Real(0.5)), Vec3<Real>(-1, 0, 0),
                      Real(0), Real(1));
    EXPECT_EQ(linear.kind, RootKind::crossing);
    EXPECT_NEAR(linear.t, 0.7, 1e-6);
    EXPECT_EQ(linear.cubic.c[2], Real(0));
    EXPECT_EQ(linear.cubic.c[3], Real(0));
    // Quadratic (d.z = 0): iso + (u - 0.25)(v - 0.75) along u = v = t crosses at 0.25.
    const Corners<Real> saddle = bilinear_cell<Real>(0.25, 0.75, 1, 0.5);
    const IsoIntersection<Real> quadratic = iso_intersect(
        saddle, Real(0.5), Vec3<Real>(0, 0, Real(0.5)), Vec3<Real>(1, 1, 0), Real(0), Real(1));
    EXPECT_EQ(quadratic.kind, RootKind::crossing);
    EXPECT_NEAR(quadratic.t, 0.25, 1e-6);
    EXPECT_EQ(quadratic.cubic.c[3], Real(0));
    EXPECT_EQ(quadratic.extremum_count, 1);
    // An empty segment and a zero direction.
    EXPECT_FALSE(iso_intersect(ramp, Real(0.5), o, d, Real(1), Real(0)).hit());
    EXPECT_FALSE(iso_intersect(ramp, Real(0.5), o, Vec3<Real>(0), Real(0), Real(1)).hit());
}

TYPED_TEST(IsoIntersectCases, OneCellDroplet) {
    using Real = TypeParam;
    // Only corner (1,1,1) is liquid: the surface is u v w = 1/2, a cap around that corner. Rays
    // in the plane w = w0 along u + v = c touch the cap where w0 c^2 / 4 = 1/2, i.e. at
    // c* = sqrt(2 / w0); closer to the corner (c > c*) they hit between the cell's faces.
    const Corners<Real> droplet = {0, 0, 0, 0, 0, 0, 0, 1};
    const double w0 = 0.9, c_star = std::sqrt(2 / w0);
    auto trace = [&](double c) {
        // The line u + v = c in the plane w = w0, from v = 1 towards v = c - 1.
        const glm::dvec3 o(c - 1, 1, w0), d(glm::normalize(glm::dvec3(1, -1, 0)));
        const double t_out = std::sqrt(2.0) * (2 - c);
        return iso_intersect(droplet, Real(0.5), Vec3<Real>(o), Vec3<Real>(d), Real(0),
                             Real(t_out));
    };
    const double offset = sizeof(Real) == 4 ? 1e-3 : 1e-6;
    const IsoIntersection<Real> near = trace(c_star + offset);
    ASSERT_TRUE(near.hit());
    EXPECT_EQ(near.kind, RootKind::crossing);
    EXPECT_FALSE(near.starts_inside);
    // Both ends of the segment are outside: the droplet lies wholly between the crossing points.
    const double t_out = std::sqrt(2.0) * (2 - (c_star + offset));
    EXPECT_LT(near.cubic(Real(t_out)), 0);
    EXPECT_GT(near.t, 0.1);
    EXPECT_LT(near.t, t_out - 0.1);
    EXPECT_FALSE(trace(c_star - offset).hit());

    // Bisect the hit / miss boundary in c and compare with c*.
    double miss = c_star - 0.01, hit = c_star + 0.01;
    for (int i = 0; i < 60; ++i) {
        const double mid = (miss + hit) / 2;
        (trace(mid).hit() ? hit : miss) = mid;
    }
    const double error = std::abs(hit - c_star);
    const double bound = sizeof(Real) == 4 ? 1e-5 : 1e-9;
    std::printf(
        "one-cell droplet (%s): hit/miss boundary at c = %.12f, analytic %.12f, |error| "
        "= %.3g (bound %.0e)\n",
        sizeof(Real) == 4 ? "float" : "double", hit, c_star, error, bound);
    EXPECT_LE(error, bound);
}

}  // namespace
}  // namespace lbmtrace::render
