// The renderer against analytic answers (issue 3, section 5, "analytic"):
// - the golden `sphere` scene, filled as `lbmtrace render --step 0` fills it: first hits within
//   0.05 cells of the analytic sphere and (smooth) normals within 2 degrees, for radius 10 and 8,
//   with the gradient normals' and the one-cell fill ramp's figures printed beside for
//   information;
// - a flat liquid slab on the floor shifts checker edges where Snell's law says.
// IOR 1 without absorption rendering as no liquid is tests/unit/tracer_test.cpp's.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>
#include <random>
#include <string>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "common/camera.h"
#include "common/render_settings.h"
#include "common/scene.h"
#include "reference/render/tracer.h"
#include "tests/support/fill_fields.h"
#include "tests/support/scenes.h"
#include "tools/lbmtrace/render_input.h"

namespace lbmtrace::render {
namespace {

constexpr double degrees = 180.0 / std::numbers::pi;

Scene golden_sphere() {
    return load_scene(LBMTRACE_SOURCE_DIR "/golden/sphere/scene.json");
}

/// The scene's initial fill as `lbmtrace render SCENE --step 0` builds it.
Volume<double> initial_volume(const Scene& scene, const RenderSettings& settings) {
    const Snapshot snapshot = cli::fill_snapshot(scene, "", 0);
    return cli::liquid_volume<double>(scene, settings, snapshot, "");
}

TEST(RenderAnalytic, SphereSceneFillFollowsItsRamp) {
    // The golden scene is static: no gravity and no steps, so step 0 is all there is.
    const Scene scene = golden_sphere();
    EXPECT_EQ(scene.steps, 0);
    EXPECT_FALSE(scene.has_gravity());
    const Shape& sphere = scene.liquid.at(0);
    const Snapshot snapshot = cli::fill_snapshot(scene, "", 0);
    // The snapshot stores fill in float: rounding a value in [0.5, 1] costs up to half an ulp,
    // 2^-25 (measured 2.86e-8 of it, 2026-12-16); the bound is one ulp, 2^-24 (it was 1e-6).
    const double fill_bound = std::ldexp(1.0, -24);
    double worst = 0.0;
    int partial = 0;
    for (int z = 0; z < snapshot.nz; ++z)
        for (int y = 0; y < snapshot.ny; ++y)
            for (int x = 0; x < snapshot.nx; ++x) {
                const double d = sphere.signed_distance(glm::dvec3(x, y, z) + 0.5);
                const double expected = std::clamp(0.5 - d / sphere.ramp, 0.0, 1.0);
                const double fill = snapshot.fill[std::size_t(snapshot.index(x, y, z))];
                worst = std::max(worst, std::abs(fill - expected));
                partial += fill > 0.0 && fill < 1.0;
            }
    std::printf(
        "sphere scene at step 0: fill against clamp(0.5 - d / %g, 0, 1): max |difference| %.2e "
        "(bound %.2e, float storage); %d partly filled cells\n",
        sphere.ramp, worst, fill_bound, partial);
    EXPECT_LE(worst, fill_bound);
    EXPECT_GT(partial, 0);
}

/// Distance and normal errors of first hits against the analytic sphere.
struct SphereErrors {
    int hits = 0;
    double max_distance = 0.0, sum_distance = 0.0;
    double max_angle = 0.0, sum_angle = 0.0;
    int starts_inside = 0;

    void add(const glm::dvec3& p, const glm::dvec3& normal, const Shape& sphere) {
        const double distance = std::abs(glm::length(p - sphere.center) - sphere.radius);
        const glm::dvec3 analytic = glm::normalize(p - sphere.center);
        const double angle =
            std::acos(std::clamp(glm::dot(glm::normalize(normal), analytic), -1.0, 1.0)) * degrees;
        max_distance = std::max(max_distance, distance);
        sum_distance += distance;
        max_angle = std::max(max_angle, angle);
        sum_angle += angle;
        ++hits;
    }
    double mean_distance() const { return sum_distance / std::max(hits, 1); }
    double mean_angle() const { return sum_angle / std::max(hits, 1); }
};

/// First hits of the scene's camera (pixel centres, through the tracer's Embree scene) and of
/// random rays aimed at the sphere from every side (the liquid intersector), in double.
SphereErrors sphere_errors(const Scene& scene, NormalMode mode) {
    const Shape& sphere = scene.liquid.at(0);
    RenderSettings settings = parse_render_settings(scene);
    settings.tracer.normals = mode;
    const Tracer<double> tracer(settings, initial_volume(scene, settings));
    SphereErrors errors;
    const Camera& camera = tracer.camera();
    for (int y = 0; y < camera.height(); ++y)
        for (int x = 0; x < camera.width(); ++x) {
            const Hit hit = tracer.first_hit(camera.primary_ray(x, y, 0));
            if (hit.kind != HitKind::liquid) continue;
            errors.starts_inside += hit.starts_inside;
            errors.add(settings.volume.to_cells(hit.position), hit.normal, sphere);
        }
    std::mt19937_64 random(7);
    std::normal_distribution<double> gauss;
    const auto random_unit = [&] {
        const glm::dvec3 v(gauss(random), gauss(random), gauss(random));
        return glm::normalize(v);
    };
    const LiquidVolumeIntersector<double>& liquid = *tracer.liquid();
    for (int i = 0; i < 4000; ++i) {
        const glm::dvec3 origin = sphere.center + 2.5 * sphere.radius * random_unit();
        const glm::dvec3 target = sphere.center + 0.9 * sphere.radius * random_unit();
        const glm::dvec3 direction = glm::normalize(target - origin);
        const std::optional<LiquidHit> hit = liquid.intersect(origin, direction, 0.0, 1e30);
        if (!hit) {
            ADD_FAILURE() << "a ray aimed inside the sphere misses it";
            continue;
        }
        errors.starts_inside += hit->starts_inside;
        errors.add(origin + hit->t * direction, hit->normal, sphere);
    }
    return errors;
}

TEST(RenderAnalytic, SphereFirstHitsAndNormals) {
    // Distances are checked at the golden scene's ramp in both normal modes (the hit does not
    // depend on the mode). Normals are checked in `smooth` mode: the `gradient` mode's normal is
    // the gradient of the trilinear interpolant itself, first-order accurate (its error at a hit
    // off a cell's mid-plane is about h / (2 r) radians, 2.9 degrees at r = 10), so its figures
    // are printed for information.
    const Scene golden = golden_sphere();
    ASSERT_EQ(golden.liquid.size(), 1u);
    ASSERT_EQ(golden.liquid[0].kind, Shape::Kind::sphere);
    EXPECT_EQ(golden.liquid[0].ramp, 3.0);
    for (const double radius : {10.0, 8.0}) {
        for (const double ramp : {3.0, 1.0}) {
            Scene scene = golden;
            scene.liquid[0].radius = radius;
            scene.liquid[0].ramp = ramp;
            const bool golden_ramp = ramp == golden.liquid[0].ramp;
            for (const NormalMode mode : {NormalMode::smooth, NormalMode::gradient}) {
                const bool check_normals = golden_ramp && mode == NormalMode::smooth;
                const SphereErrors e = sphere_errors(scene, mode);
                std::printf(
                    "sphere r = %g, fill ramp %g cells, %s normals: %d first hits; distance to "
                    "the sphere max %.4f mean %.4f cells%s; normal error max %.3f mean %.3f "
                    "degrees%s\n",
                    radius, ramp, normal_mode_name(mode), e.hits, e.max_distance, e.mean_distance(),
                    golden_ramp ? " (bound 0.05)" : " (information)", e.max_angle, e.mean_angle(),
                    check_normals ? " (bound 2)" : " (information)");
                EXPECT_GT(e.hits, 5000);
                EXPECT_EQ(e.starts_inside, 0);
                if (golden_ramp) {
                    EXPECT_LE(e.max_distance, 0.05) << "r = " << radius;
                }
                if (check_normals) {
                    EXPECT_LE(e.max_angle, 2.0) << "r = " << radius;
                }
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Snell's law on a flat slab

constexpr int slab_cells = 32;
constexpr int slab_depth = 4;
constexpr double square = 4.0;
constexpr double ior = 1.333;

/// Liquid cells y < 4 over a 32 x 16 x 32 domain resting on an unlit board of black and white
/// squares of side 4, black sky, no light: a ray's radiance is T times the colour of the floor
/// point its refracted ray reaches (the reflected ray sees the black sky).
RenderSettings slab_settings() {
    return test::render_settings_for(glm::ivec3(slab_cells, 16, slab_cells),
                                     {{"camera", {{"width", 8}, {"height", 8}}},
                                      {"chessboard",
                                       {{"origin", {0, 0, 0}},
                                        {"extent", {slab_cells, slab_cells}},
                                        {"square_size", square},
                                        {"colors", {{1, 1, 1}, {0, 0, 0}}},
                                        {"shading", "unlit"}}},
                                      {"light", {{"type", "none"}}},
                                      {"sky", {{"color", {0, 0, 0}}}},
                                      {"liquid", {{"ior", ior}}}},
                                     "slab");
}

/// The origin x (on the line y = height, z = z) at which a ray of angle theta from the vertical,
/// travelling towards +x and down, has its radiance jump from one square's colour to the other's:
/// bisection on the tracer's radiance between two origins whose rays see different squares.
double edge_origin(const Tracer<double>& tracer, double theta, double height, double z, double lo,
                   double hi) {
    const glm::dvec3 direction(std::sin(theta), -std::cos(theta), 0.0);
    const auto bright = [&](double x) {
        RayCounts counts;
        return tracer.radiance(Ray{{x, height, z}, direction}, 1, counts).x > 0.0;
    };
    const bool bright_lo = bright(lo);
    EXPECT_NE(bright_lo, bright(hi)) << "theta " << theta * degrees << ": no edge in the bracket";
    for (int i = 0; i < 64; ++i) {
        const double mid = 0.5 * (lo + hi);
        (bright(mid) == bright_lo ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
}

TEST(RenderAnalytic, SlabShiftsCheckerEdgesAsSnellSays) {
    const RenderSettings settings = slab_settings();
    const Tracer<double> with_slab(
        settings, test::slab_fill_volume<double>(settings.volume.cells, slab_depth));
    const Tracer<double> without(settings, std::nullopt);
    const double height = slab_depth + 6.0;            // ray origins, above the slab
    const double z = 0.5 * slab_cells + 0.5 * square;  // the middle of a row of squares
    const double edge = 0.5 * slab_cells;              // the checker edge at x = 16
    double worst = 0.0;
    // Per angle, 10x the error measured 2026-12-16 (Release: 5.46e-9, 4.11e-8, 8.51e-8,
    // 5.49e-8, 1.43e-7 cells); the bound was 1e-3 for every angle.
    const double angles[5] = {10.0, 30.0, 45.0, 60.0, 75.0};
    const double bounds[5] = {5.4e-8, 4.1e-7, 8.5e-7, 5.4e-7, 1.4e-6};
    for (int k = 0; k < 5; ++k) {
        const double theta_deg = angles[k], bound = bounds[k];
        const double theta = theta_deg / degrees;
        const double theta_t = std::asin(std::sin(theta) / ior);
        // Analytic: down to the surface at the incident angle, then at the refracted one.
        const double slab_expected =
            edge - (height - slab_depth) * std::tan(theta) - slab_depth * std::tan(theta_t);
        const double bare_expected = edge - height * std::tan(theta);
        const double slab_found =
            edge_origin(with_slab, theta, height, z, slab_expected - 1.0, slab_expected + 1.0);
        const double bare_found =
            edge_origin(without, theta, height, z, bare_expected - 1.0, bare_expected + 1.0);
        const double shift = slab_found - bare_found;
        const double shift_expected = slab_expected - bare_expected;
        const double error =
            std::max(std::abs(slab_found - slab_expected), std::abs(bare_found - bare_expected));
        worst = std::max(worst, error);
        std::printf(
            "slab depth %d, theta %4.1f deg (refracted %5.2f): edge seen from x = %.6f, "
            "Snell %.6f; shift by the slab %.6f, Snell %.6f; error %.2e cells (bound %.1e)\n",
            slab_depth, theta_deg, theta_t * degrees, slab_found, slab_expected, shift,
            shift_expected, error, bound);
        EXPECT_LE(error, bound) << "theta " << theta_deg;
    }
    std::printf("slab: worst edge error %.2e cells (bounds per angle above)\n", worst);
}

}  // namespace
}  // namespace lbmtrace::render
