// The `cast` baseline: convergence to the exact per-cell root (dda + iso_intersect) on a sphere as
// the step shrinks and bisection steps grow, rays starting in the liquid, rays missing the box
// and bad settings. The one-cell droplet it misses at step 1 is
// tests/validation/render_small_features_test.cpp's.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <random>
#include <stdexcept>
#include <type_traits>
#include <vector>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "reference/render/dda.h"
#include "reference/render/iso_intersect.h"
#include "reference/render/normals.h"
#include "reference/render/volume.h"
#include "reference/render/volume_cast.h"

namespace lbmtrace::render {
namespace {

template <class T>
using Vec3 = glm::vec<3, T>;

// The exact first hit: every dual cell the ray crosses, the cubic's first root in each.
template <class T>
struct ExactHit {
    bool hit = false;
    bool starts_inside = false;
    T t = 0;
};

template <class T>
ExactHit<T> exact_first_hit(const Volume<T>& volume, T iso, const DdaRay<T>& ray) {
    ExactHit<T> result;
    bool first = true;
    walk_dual_cells(volume.dual_grid(), ray, [&](const DualCellCrossing<T>& c) {
        const Vec3<T> o = ray.origin - Volume<T>::dual_cell_origin(c.dual_cell);
        const IsoIntersection<T> r =
            iso_intersect(volume.corners(c.dual_cell), iso, o, ray.direction, c.t_in, c.t_out,
                          std::is_same_v<T, double> ? T(1e-12) : T(1e-6));
        const bool entry_cell = first;
        if (first) result.starts_inside = r.starts_inside;
        first = false;
        // A ray starting in the liquid looks for its exit, not the value at its own start.
        if (r.hit() && !(entry_cell && result.starts_inside && r.kind == RootKind::at_start)) {
            result.hit = true;
            result.t = r.t;
            return WalkControl::stop;
        }
        return WalkControl::proceed;
    });
    return result;
}

constexpr glm::dvec3 sphere_centre{16.0, 16.0, 16.0};
constexpr double sphere_radius = 10.0;

// fill = clamp(0.5 - d / band, 0, 1) at the cell centres, d the signed distance to the sphere.
template <class T>
Volume<T> sphere_volume(double band = 1.0) {
    const glm::ivec3 n(32);
    std::vector<double> fill(std::size_t(n.x) * n.y * n.z);
    for (int k = 0; k < n.z; ++k)
        for (int j = 0; j < n.y; ++j)
            for (int i = 0; i < n.x; ++i) {
                const glm::dvec3 p = glm::dvec3(i, j, k) + 0.5;
                const double d = glm::length(p - sphere_centre) - sphere_radius;
                fill[i + std::size_t(n.x) * (j + std::size_t(n.y) * k)] =
                    std::clamp(0.5 - d / band, 0.0, 1.0);
            }
    return Volume<T>(n, std::span<const double>(fill));
}

glm::dvec3 random_unit(std::mt19937_64& rng) {
    std::normal_distribution<double> normal;
    for (;;) {
        const glm::dvec3 v(normal(rng), normal(rng), normal(rng));
        const double l = glm::length(v);
        if (l > 1e-6) return v / l;
    }
}

// Rays from 30 cells out aimed at points within 7 cells of the centre: all cross the sphere.
std::vector<DdaRay<double>> sphere_rays(int count) {
    std::mt19937_64 rng(20240603);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::vector<DdaRay<double>> rays;
    for (int n = 0; n < count; ++n) {
        const glm::dvec3 origin = sphere_centre + 30.0 * random_unit(rng);
        const glm::dvec3 target = sphere_centre + 7.0 * std::cbrt(unit(rng)) * random_unit(rng);
        rays.push_back({origin, glm::normalize(target - origin), 0.0, 100.0});
    }
    return rays;
}

template <class T>
DdaRay<T> convert(const DdaRay<double>& r) {
    return {Vec3<T>(r.origin), Vec3<T>(r.direction), T(r.t_min), T(r.t_max)};
}

struct CastFigures {
    double mean_dt = 0;
    double max_dt = 0;
    double mean_normal_deg = 0;
    double mean_samples = 0;
    int disagreements = 0;  // hit versus miss differs from the exact tracer
};

template <class T>
CastFigures cast_against(const Volume<T>& volume, const std::vector<DdaRay<double>>& rays,
                         const std::vector<ExactHit<double>>& exact, const CastSettings<T>& s) {
    CastFigures f;
    int both = 0;
    for (std::size_t n = 0; n < rays.size(); ++n) {
        const CastHit<T> c = cast_ray(volume, T(0.5), convert<T>(rays[n]), s);
        f.mean_samples += double(c.samples);
        if (c.hit != exact[n].hit) ++f.disagreements;
        if (!c.hit || !exact[n].hit) continue;
        ++both;
        const double dt = std::abs(double(c.t) - exact[n].t);
        f.mean_dt += dt;
        f.max_dt = std::max(f.max_dt, dt);
        const glm::dvec3 analytic = glm::normalize(glm::dvec3(c.position) - sphere_centre);
        const double cosine = std::clamp(glm::dot(glm::dvec3(c.normal), analytic), -1.0, 1.0);
        f.mean_normal_deg += std::acos(cosine) * 180.0 / M_PI;
    }
    f.mean_samples /= double(rays.size());
    if (both > 0) {
        f.mean_dt /= both;
        f.mean_normal_deg /= both;
    }
    return f;
}

// Mean angle (degrees) to the analytic sphere normal at the hits of cast at step 1/16 with 8
// bisection steps: central differences h = 0.5 (the cast's own) and 0.25, then the tracer's
// gradient and smooth normals at the same points.
std::array<double, 4> normal_errors(const Volume<double>& volume,
                                    const std::vector<DdaRay<double>>& rays) {
    CastSettings<double> s;
    s.step = 1.0 / 16;
    s.bisection_steps = 8;
    std::array<double, 4> mean_deg{};
    int hits = 0;
    for (const auto& r : rays) {
        const CastHit<double> c = cast_ray(volume, 0.5, r, s);
        if (!c.hit) continue;
        ++hits;
        const glm::dvec3 analytic = glm::normalize(c.position - sphere_centre);
        const std::array<glm::dvec3, 4> normals{
            c.normal, central_difference_normal(volume, c.position, 0.25),
            surface_normal(volume, c.position, NormalMode::gradient),
            surface_normal(volume, c.position, NormalMode::smooth)};
        for (int m = 0; m < 4; ++m)
            mean_deg[m] +=
                std::acos(std::clamp(glm::dot(normals[m], analytic), -1.0, 1.0)) * 180.0 / M_PI;
    }
    for (double& m : mean_deg) m /= std::max(hits, 1);
    return mean_deg;
}

TEST(VolumeCast, SphereHitsConvergeToExactRoot) {
    const Volume<double> volume = sphere_volume<double>();
    const Volume<float> volume_f = sphere_volume<float>();
    const std::vector<DdaRay<double>> rays = sphere_rays(1000);
    std::vector<ExactHit<double>> exact;
    for (const auto& r : rays) {
        exact.push_back(exact_first_hit(volume, 0.5, r));
        ASSERT_TRUE(exact.back().hit);
        ASSERT_FALSE(exact.back().starts_inside);
    }

    const std::array<double, 3> steps{1.0, 0.25, 1.0 / 16};
    const std::array<int, 2> bisections{0, 8};
    std::array<std::array<CastFigures, 3>, 2> figures{};
    std::printf("cast on the r = 10 sphere (32^3), %zu rays, |dt| against dda + iso_intersect:\n",
                rays.size());
    std::printf("  %-8s %-4s %-12s %-12s %-12s %-10s %s\n", "step", "N", "mean |dt|", "max |dt|",
                "normal deg", "samples", "hit/miss diffs");
    for (int b = 0; b < 2; ++b)
        for (int s = 0; s < 3; ++s) {
            CastSettings<double> settings;
            settings.step = steps[s];
            settings.bisection_steps = bisections[b];
            const CastFigures f = cast_against(volume, rays, exact, settings);
            figures[b][s] = f;
            std::printf("  1/%-6g %-4d %-12.3e %-12.3e %-12.3f %-10.1f %d\n", 1.0 / steps[s],
                        bisections[b], f.mean_dt, f.max_dt, f.mean_normal_deg, f.mean_samples,
                        f.disagreements);
        }
    for (int b = 0; b < 2; ++b)
        for (int s = 0; s < 3; ++s) {
            EXPECT_EQ(figures[b][s].disagreements, 0) << "step " << steps[s] << " N " << b * 8;
            if (s > 0) {
                EXPECT_LT(figures[b][s].mean_dt, figures[b][s - 1].mean_dt);
            }
        }
    for (int s = 0; s < 3; ++s) EXPECT_LT(figures[1][s].mean_dt, figures[0][s].mean_dt);
    // Linear interpolation between samples is second order in the step: a 4 times smaller step
    // cuts the error more than 8 times (measured 22 and 14).
    for (int s = 1; s < 3; ++s) {
        const double ratio = figures[0][s - 1].mean_dt / figures[0][s].mean_dt;
        std::printf("  no bisection: step 1/%g -> 1/%g cuts mean |dt| %.1f times (bound > 8)\n",
                    1.0 / steps[s - 1], 1.0 / steps[s], ratio);
        EXPECT_GT(ratio, 8.0);
    }
    EXPECT_LT(figures[0][2].mean_dt, 1e-3) << "step 1/16, no bisection";
    EXPECT_LT(figures[1][2].mean_dt, 1e-7) << "step 1/16, 8 bisection steps";
    // Normals at the converged hits against the analytic sphere's: central differences of the
    // interpolant at h = 0.5 and 0.25 beside the tracer's two normal modes at the same points.
    const std::array<double, 4> deg = normal_errors(volume, rays);
    std::printf(
        "  mean normal error (deg) at step 1/16, N 8: central h 0.5 %.3f, h 0.25 %.3f; tracer "
        "gradient %.3f, smooth %.3f\n",
        deg[0], deg[1], deg[2], deg[3]);
    // The one-cell band of this fill facets the interpolant's iso-surface itself: the cast normal
    // is within a degree of what the exact gradient of the same interpolant gives.
    EXPECT_LT(deg[0], deg[2] + 1.0);
    for (double band : {2.0, 3.0}) {
        const std::array<double, 4> wide = normal_errors(sphere_volume<double>(band), rays);
        std::printf("  the same with fill = clamp(0.5 - d / %.0f): %.3f, %.3f; %.3f, %.3f\n", band,
                    wide[0], wide[1], wide[2], wide[3]);
    }

    // Float: the same rays in a float volume, against the double exact roots.
    CastSettings<float> settings_f;
    settings_f.step = 1.0f / 16;
    settings_f.bisection_steps = 8;
    const CastFigures f = cast_against(volume_f, rays, exact, settings_f);
    std::printf("  float, step 1/16, N 8: mean |dt| %.3e (bound 1e-5), max %.3e, diffs %d\n",
                f.mean_dt, f.max_dt, f.disagreements);
    EXPECT_EQ(f.disagreements, 0);
    EXPECT_LT(f.mean_dt, 1e-5);
}

TEST(VolumeCast, RayStartingInsideReportsItAndFindsTheExit) {
    const Volume<double> volume = sphere_volume<double>();
    std::mt19937_64 rng(7);
    CastSettings<double> settings;
    settings.step = 0.25;
    settings.bisection_steps = 8;
    double max_dt = 0;
    for (int n = 0; n < 100; ++n) {
        const DdaRay<double> ray{sphere_centre + glm::dvec3(0.1, -0.2, 0.3), random_unit(rng), 0.0,
                                 100.0};
        const CastHit<double> c = cast_ray(volume, 0.5, ray, settings);
        const ExactHit<double> e = exact_first_hit(volume, 0.5, ray);
        ASSERT_TRUE(c.starts_inside);
        ASSERT_TRUE(e.starts_inside);
        ASSERT_TRUE(c.hit);
        ASSERT_TRUE(e.hit);
        max_dt = std::max(max_dt, std::abs(c.t - e.t));
        // The exit: the outward normal points along the ray.
        EXPECT_GT(glm::dot(c.normal, ray.direction), 0.9);
        EXPECT_NEAR(glm::length(c.position - sphere_centre), sphere_radius, 0.1);
    }
    std::printf("rays from inside the sphere: max |dt| to the exact exit %.3e (bound 1e-4)\n",
                max_dt);
    EXPECT_LT(max_dt, 1e-4);

    // Starting in gas inside the box: not inside; it hits the sphere on its way in.
    const DdaRay<double> gas{{1.0, 16.0, 16.0}, {1.0, 0.0, 0.0}, 0.0, 100.0};
    const CastHit<double> c = cast_ray(volume, 0.5, gas, settings);
    EXPECT_FALSE(c.starts_inside);
    ASSERT_TRUE(c.hit);
    EXPECT_NEAR(c.position.x, 16.0 - sphere_radius, 0.05);
    EXPECT_LT(c.normal.x, -0.99);
    EXPECT_DOUBLE_EQ(c.t_in, 0.0);
}

TEST(VolumeCast, RayMissingTheBoxTakesNoSample) {
    const Volume<float> volume = sphere_volume<float>();
    // Pointing away from the box, passing beside it, and stopping short of it.
    const std::array<DdaRay<float>, 3> rays{
        DdaRay<float>{{-10.0f, 16.0f, 16.0f}, {-1.0f, 0.0f, 0.0f}, 0.0f, 100.0f},
        DdaRay<float>{{-10.0f, 40.0f, 16.0f}, {1.0f, 0.0f, 0.0f}, 0.0f, 100.0f},
        DdaRay<float>{{-10.0f, 16.0f, 16.0f}, {1.0f, 0.0f, 0.0f}, 0.0f, 5.0f}};
    for (const auto& ray : rays) {
        const CastHit<float> c = cast_ray(volume, 0.5f, ray);
        EXPECT_FALSE(c.hit);
        EXPECT_FALSE(c.starts_inside);
        EXPECT_EQ(c.samples, 0);
    }
    // Through the box but clear of the sphere: samples taken, no hit.
    const CastHit<float> c = cast_ray(
        volume, 0.5f, DdaRay<float>{{-10.0f, 1.0f, 1.0f}, {1.0f, 0.0f, 0.0f}, 0.0f, 100.0f});
    EXPECT_FALSE(c.hit);
    EXPECT_GT(c.samples, 30);
}

TEST(VolumeCast, SampleCountAndLastSampleAtExit) {
    // A slab filling x >= 20 of a 32^3 box: a ray along +x from the entry at -0.5 reaches it.
    Volume<double> volume(glm::ivec3(32));
    for (int k = 0; k < 32; ++k)
        for (int j = 0; j < 32; ++j)
            for (int i = 20; i < 32; ++i) volume.set({i, j, k}, 1.0);
    CastSettings<double> settings;
    settings.compute_normal = false;
    // Direction of length 2: t advances by step / 2 per sample.
    const DdaRay<double> ray{{-5.5, 10.3, 10.7}, {2.0, 0.0, 0.0}, 0.0, 100.0};
    const CastHit<double> c = cast_ray(volume, 0.5, ray, settings);
    ASSERT_TRUE(c.hit);
    EXPECT_DOUBLE_EQ(c.t_in, 2.5);
    // Samples at x = -0.5, 0.5, ..., 19.5, 20.5: the interpolant is linear there, so the secant
    // step lands on the exact iso crossing at x = 20 (between cell centres 19.5 and 20.5).
    EXPECT_EQ(c.samples, 22);
    EXPECT_NEAR(c.position.x, 20.0, 1e-12);
    EXPECT_NEAR(c.t_before, (19.5 + 5.5) / 2, 1e-12);
    EXPECT_NEAR(c.t_after, (20.5 + 5.5) / 2, 1e-12);

    // An empty volume: every sample to the exit, the last one exactly on it.
    const Volume<double> empty(glm::ivec3(4));
    const DdaRay<double> across{{-1.0, 1.0, 1.0}, {1.0, 0.0, 0.0}, 0.0, 100.0};
    settings.step = 0.3;
    const CastHit<double> e = cast_ray(empty, 0.5, across, settings);
    EXPECT_FALSE(e.hit);
    EXPECT_DOUBLE_EQ(e.t_out, 5.5);
    EXPECT_EQ(e.samples, 1 + 17);  // ceil(5 / 0.3) = 17 steps after the first sample
}

TEST(VolumeCast, RejectsBadSettings) {
    const Volume<double> volume(glm::ivec3(4));
    const DdaRay<double> ray{{-1.0, 1.0, 1.0}, {1.0, 0.0, 0.0}, 0.0, 100.0};
    CastSettings<double> s;
    s.step = 0;
    EXPECT_THROW(cast_ray(volume, 0.5, ray, s), std::invalid_argument);
    s.step = std::nan("");
    EXPECT_THROW(cast_ray(volume, 0.5, ray, s), std::invalid_argument);
    s = {};
    s.bisection_steps = -1;
    EXPECT_THROW(cast_ray(volume, 0.5, ray, s), std::invalid_argument);
    s = {};
    s.normal_step = -0.5;
    EXPECT_THROW(cast_ray(volume, 0.5, ray, s), std::invalid_argument);
    EXPECT_THROW(cast_ray(volume, 0.5, DdaRay<double>{{0, 0, 0}, {0, 0, 0}, 0, 1}),
                 std::invalid_argument);
}

}  // namespace
}  // namespace lbmtrace::render
