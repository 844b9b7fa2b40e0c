// Robustness of the reference tracer (issue 3, section 5): a camera inside the liquid, grazing
// rays (tangent to a droplet, a sphere, along a flat surface), every depth from 1 to 32, and an
// empty and a full volume. Every image must be finite; every hit or miss must agree with the
// analytic surface where that answer is known. Depth 0 as an error is checked where it is
// rejected: RenderSettingsErrors.KeysTypesAndRanges (/render/tracer/max_depth), RenderCli
// (--depth 0) and RenderBadInput (a scene asking for it).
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
#include "common/image_io.h"
#include "common/render_settings.h"
#include "common/scene.h"
#include "reference/render/liquid_intersector.h"
#include "reference/render/tracer.h"
#include "tests/support/fill_fields.h"
#include "tests/support/scenes.h"

namespace lbmtrace::render {
namespace {

using nlohmann::json;

constexpr int n = 32;
constexpr double radius = 10.0;
const glm::dvec3 centre(16.0);

/// Pixel channels that are NaN, infinite or negative.
int bad_values(const Image& image) {
    return int(std::count_if(image.pixels.begin(), image.pixels.end(),
                             [](float v) { return !std::isfinite(v) || v < 0.0f; }));
}

double mean_value(const Image& image) {
    double sum = 0.0;
    for (float v : image.pixels) sum += v;
    return sum / double(std::max<std::size_t>(image.pixels.size(), 1));
}

double max_abs_difference(const Image& a, const Image& b) {
    double worst = 0.0;
    for (std::size_t i = 0; i < a.pixels.size(); ++i)
        worst = std::max(worst, double(std::abs(a.pixels[i] - b.pixels[i])));
    return worst;
}

bool finite(const glm::dvec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

glm::dvec3 random_unit(std::mt19937_64& random) {
    std::normal_distribution<double> gauss;
    return glm::normalize(glm::dvec3(gauss(random), gauss(random), gauss(random)));
}

/// A unit vector perpendicular to unit `d`.
glm::dvec3 perpendicular(const glm::dvec3& d, std::mt19937_64& random) {
    const glm::dvec3 v = random_unit(random);
    return glm::normalize(v - glm::dot(v, d) * d);
}

// ---------------------------------------------------------------------------------------------

template <class T>
void expect_camera_inside_sees_the_exit() {
    // Looking from the sphere's centre, with absorption so Beer-Lambert runs inside.
    const RenderSettings settings =
        test::render_settings_for(glm::ivec3(n),
                                  {{"camera",
                                    {{"position", {16, 16, 16}},
                                     {"look_at", {26, 17, 15}},
                                     {"fov_deg", 90},
                                     {"width", 32},
                                     {"height", 32},
                                     {"samples_per_pixel", 2}}},
                                   {"liquid", {{"absorption", {0.05, 0.02, 0.01}}}}},
                                  "inside");
    const Tracer<T> tracer(settings, test::sphere_fill_volume<T>(glm::ivec3(n), centre, radius));
    const Image image = tracer.render();
    const Camera& camera = tracer.camera();
    int exits = 0, pixels = 0;
    double worst_distance = 0.0;
    for (int y = 0; y < camera.height(); ++y)
        for (int x = 0; x < camera.width(); ++x) {
            const Ray ray = camera.primary_ray(x, y, 0);
            const Hit hit = tracer.first_hit(ray);
            ++pixels;
            if (hit.kind != HitKind::liquid || !hit.starts_inside) continue;
            // The exit: on the sphere, the outward normal along the ray.
            if (glm::dot(hit.normal, ray.direction) <= 0.0) continue;
            ++exits;
            worst_distance = std::max(
                worst_distance,
                std::abs(glm::length(settings.volume.to_cells(hit.position) - centre) - radius));
        }
    const int bad = bad_values(image);
    std::printf(
        "%s, camera inside the sphere: %d of %d first hits are the exit (bound all), distance "
        "to the sphere max %.4f cells (bound 0.12); %d bad channels (bound 0), mean %.4f\n",
        sizeof(T) == 4 ? "float" : "double", exits, pixels, worst_distance, bad, mean_value(image));
    EXPECT_EQ(exits, pixels);
    EXPECT_LE(worst_distance, 0.12);
    EXPECT_EQ(bad, 0);
    EXPECT_GT(mean_value(image), 0.0);
}

TEST(RenderRobustness, CameraInsideTheLiquidSeesTheExit) {
    expect_camera_inside_sees_the_exit<double>();
    expect_camera_inside_sees_the_exit<float>();
}

// ---------------------------------------------------------------------------------------------
// Grazing rays

/// Rays whose answer is known (hit or miss) and rays where either is right (closer to tangent
/// than the surface is known); every hit must be a number.
struct Agreement {
    int known = 0;
    int wrong = 0;
    int either = 0;
    int either_hits = 0;
    int not_finite = 0;  ///< hits with a non-finite t or normal

    void expect(const std::optional<LiquidHit>& hit, bool expect_hit) {
        ++known;
        wrong += hit.has_value() != expect_hit;
        count_finite(hit);
    }
    void allow_either(const std::optional<LiquidHit>& hit) {
        ++either;
        either_hits += hit.has_value();
        count_finite(hit);
    }
    void count_finite(const std::optional<LiquidHit>& hit) {
        not_finite += hit && !(std::isfinite(hit->t) && finite(hit->normal));
    }
    /// Prints the counts under `what` and checks them.
    void report(const char* what, const char* known_rays, const char* either_rays) const {
        std::printf(
            "%s: %d rays %s, %d wrong (bound 0); %d rays %s: %d hit; %d non-finite hits "
            "(bound 0)\n",
            what, known, known_rays, wrong, either, either_rays, either_hits, not_finite);
        EXPECT_GT(known, 0);
        EXPECT_EQ(wrong, 0);
        EXPECT_EQ(not_finite, 0);
    }
};

TEST(RenderRobustness, RaysTangentToADropletAgreeWithItsClosedForm) {
    // One cell at fill 1: its interpolant's peak along a line is known in closed form, and it
    // falls off monotonically with the line's distance b from the centre (log-concave and
    // symmetric), so bisection finds the tangent distance b* for any direction.
    const glm::ivec3 droplet(3, 4, 2);
    const glm::dvec3 middle = glm::dvec3(droplet) + 0.5;
    Volume<double> volume(glm::ivec3(8));
    volume.set(droplet, 1.0);
    const LiquidVolumeIntersector<double> exact(
        volume, VolumePlacement{glm::ivec3(8), glm::dvec3(0.0), 1.0}, 0.5, NormalMode::gradient);
    std::mt19937_64 random(11);
    Agreement agreement;
    for (int i = 0; i < 200; ++i) {
        const glm::dvec3 d = random_unit(random);
        const glm::dvec3 u = perpendicular(d, random);
        const auto ray_at = [&](double b) { return middle + b * u - 4.0 * d; };
        const auto peak = [&](double b) {
            return test::droplet_peak_along_ray(middle, ray_at(b), d).value;
        };
        double inside = 0.0, outside = 1.5;
        for (int k = 0; k < 80; ++k) {
            const double b = 0.5 * (inside + outside);
            (peak(b) > 0.5 ? inside : outside) = b;
        }
        const double tangent = 0.5 * (inside + outside);
        agreement.expect(exact.intersect(ray_at(tangent - 1e-6), d, 0.0, 1e30), true);
        agreement.expect(exact.intersect(ray_at(tangent + 1e-6), d, 0.0, 1e30), false);
        for (const double offset : {-1e-9, 0.0, 1e-9})
            agreement.allow_either(exact.intersect(ray_at(tangent + offset), d, 0.0, 1e30));
    }
    agreement.report("droplet tangents", "1e-6 inside or outside", "within 1e-9 of tangent");
}

TEST(RenderRobustness, RaysTangentToASphereAgreeWithIt) {
    // The iso-surface lies within 0.1 cells of the sphere (one-cell fill ramp): a line 0.2
    // inside the sphere must hit, one 0.2 outside must miss, one exactly tangent is either.
    const RenderSettings settings =
        test::render_settings_for(glm::ivec3(n), {{"camera", {{"width", 8}, {"height", 8}}}});
    const LiquidVolumeIntersector<double> exact(
        test::sphere_fill_volume<double>(glm::ivec3(n), centre, radius), settings.volume, 0.5,
        NormalMode::gradient);
    std::mt19937_64 random(12);
    Agreement agreement;
    for (int i = 0; i < 500; ++i) {
        const glm::dvec3 d = random_unit(random);
        const glm::dvec3 u = perpendicular(d, random);
        const auto ray_at = [&](double b) { return centre + b * u - 30.0 * d; };
        agreement.expect(exact.intersect(ray_at(radius - 0.2), d, 0.0, 1e30), true);
        agreement.expect(exact.intersect(ray_at(radius + 0.2), d, 0.0, 1e30), false);
        agreement.allow_either(exact.intersect(ray_at(radius), d, 0.0, 1e30));
    }
    agreement.report("sphere tangents", "0.2 inside or outside", "tangent to the sphere");
}

TEST(RenderRobustness, RaysAlongAFlatSurfaceAgreeWithIt) {
    // A slab whose surface is the plane y = 4 exactly (fill_fields.h).
    constexpr int depth = 4;
    const glm::ivec3 cells(n, 16, n);
    const RenderSettings settings =
        test::render_settings_for(cells, {{"camera",
                                           {{"position", {-10, depth, 16.3}},
                                            {"look_at", {40, depth, 16.1}},
                                            {"width", 16},
                                            {"height", 16}}}});
    const Volume<double> slab = test::slab_fill_volume<double>(cells, depth);
    const LiquidVolumeIntersector<double> exact(slab, settings.volume, 0.5, NormalMode::gradient);

    // Horizontal rays from outside the domain's side: just above the plane they miss, just
    // below they enter the side, in the plane either (there the interpolant is exactly iso).
    Agreement agreement;
    int in_plane_off = 0;
    for (int i = 0; i < 64; ++i) {
        const double phi = 0.1 + 2.0 * std::numbers::pi * i / 64;
        const glm::dvec3 d(std::cos(phi), 0.0, std::sin(phi));
        const glm::dvec3 start = glm::dvec3(16.0, depth, 16.0) - 30.0 * d;
        agreement.expect(exact.intersect(start + glm::dvec3(0, 1e-6, 0), d, 0.0, 1e30), false);
        agreement.expect(exact.intersect(start - glm::dvec3(0, 1e-6, 0), d, 0.0, 1e30), true);
        const std::optional<LiquidHit> hit = exact.intersect(start, d, 0.0, 1e30);
        agreement.allow_either(hit);
        if (hit) in_plane_off += std::abs((start + hit->t * d).y - depth) > 1e-9;
    }
    // Rays at a shallow slope 1e-3 meet the plane 10 cells on: from above (entry) and from
    // below (the exit of a ray starting in the liquid).
    double worst = 0.0;
    for (const double side : {1.0, -1.0}) {
        const glm::dvec3 start(2.0, depth + side * 0.01, 16.0);
        const glm::dvec3 d = glm::normalize(glm::dvec3(1.0, -side * 1e-3, 0.0));
        const std::optional<LiquidHit> hit = exact.intersect(start, d, 0.0, 1e30);
        ASSERT_TRUE(hit.has_value()) << "side " << side;
        EXPECT_EQ(hit->starts_inside, side < 0);
        const glm::dvec3 p = start + hit->t * d;
        worst = std::max(worst, glm::length(p - glm::dvec3(12.0, depth, 16.0)));
    }
    // A camera in the surface plane looking along it.
    const Tracer<double> tracer(settings, slab);
    const Image image = tracer.render();
    const int bad = bad_values(image);
    agreement.report("flat surface", "1e-6 above or below", "in the plane");
    std::printf(
        "flat surface: %d hits in the plane off it by more than 1e-9 (bound 0); slope 1e-3 hits "
        "off by %.2e cells (bound 1e-6); camera in the plane: %d bad channels (bound 0)\n",
        in_plane_off, worst, bad);
    EXPECT_EQ(in_plane_off, 0);
    EXPECT_LE(worst, 1e-6);
    EXPECT_EQ(bad, 0);
}

// ---------------------------------------------------------------------------------------------

TEST(RenderRobustness, EveryDepthFromOneTo32RendersAFiniteImage) {
    RenderSettings settings = test::render_settings_for(
        glm::ivec3(n), {{"camera", {{"width", 16}, {"height", 16}}},
                        {"liquid", {{"absorption", {0.05, 0.02, 0.01}}}}});
    std::int64_t previous_rays = 0;
    int bad_total = 0, fewer_rays = 0;
    for (int depth = 1; depth <= max_tracer_depth; ++depth) {
        settings.tracer.max_depth = depth;
        const Tracer<double> tracer(
            settings, test::sphere_fill_volume<double>(glm::ivec3(n), centre, radius));
        RenderStats stats;
        const Image image = tracer.render(&stats);
        const int bad = bad_values(image);
        bad_total += bad;
        fewer_rays += stats.rays.total() < previous_rays;
        previous_rays = stats.rays.total();
        if (depth <= 2 || depth == 8 || depth == max_tracer_depth)
            std::printf("depth %2d: %lld rays, mean %.5f, %d bad channels (bound 0)\n", depth,
                        static_cast<long long>(stats.rays.total()), mean_value(image), bad);
    }
    std::printf(
        "depths 1 to %d: %d bad channels in all (bound 0), %d depths with fewer rays "
        "than the one before (bound 0)\n",
        max_tracer_depth, bad_total, fewer_rays);
    EXPECT_EQ(bad_total, 0);
    EXPECT_EQ(fewer_rays, 0);
}

template <class T>
void expect_empty_and_full_volumes_render() {
    constexpr int side = 16;
    const RenderSettings settings =
        test::render_settings_for(glm::ivec3(side), {{"camera", {{"width", 32}, {"height", 32}}}});
    const Tracer<T> none(settings, std::nullopt);
    const Image bare = none.render();

    // Empty: nothing to hit, so the frame is the frame without a liquid.
    const Tracer<T> empty(settings, Volume<T>(glm::ivec3(side)));
    const Image empty_image = empty.render();

    // Full: the surface is the domain's box (outside samples are 0), rounded within 0.3 cells
    // of its edges and corners (there the interpolant is a product of two or three ramps).
    Volume<T> all{glm::ivec3(side)};
    for (int k = 0; k < side; ++k)
        for (int j = 0; j < side; ++j)
            for (int i = 0; i < side; ++i) all.set({i, j, k}, T(1));
    const Tracer<T> full(settings, std::move(all));
    const Image full_image = full.render();
    Shape box;
    box.kind = Shape::Kind::box;
    box.max = glm::dvec3(side);
    int hits = 0;
    double worst = 0.0;
    const Camera& camera = full.camera();
    for (int y = 0; y < camera.height(); ++y)
        for (int x = 0; x < camera.width(); ++x) {
            const Hit hit = full.first_hit(camera.primary_ray(x, y, 0));
            if (hit.kind != HitKind::liquid) continue;
            ++hits;
            worst = std::max(worst, std::abs(box.signed_distance(hit.position)));
        }
    const double difference = max_abs_difference(empty_image, bare);
    std::printf(
        "%s: empty volume: %d bad channels (bound 0), max |difference| to no liquid %.3g "
        "(bound 1e-6); full volume: %d bad channels (bound 0), %d first hits at most %.4f "
        "cells off the box (bound 0.3)\n",
        sizeof(T) == 4 ? "float" : "double", bad_values(empty_image), difference,
        bad_values(full_image), hits, worst);
    EXPECT_EQ(bad_values(empty_image), 0);
    EXPECT_LE(difference, 1e-6);
    EXPECT_EQ(bad_values(full_image), 0);
    EXPECT_GT(hits, 100);
    EXPECT_LE(worst, 0.3);
}

TEST(RenderRobustness, EmptyAndFullVolumesRenderFiniteImages) {
    expect_empty_and_full_volumes_render<double>();
    expect_empty_and_full_volumes_render<float>();
}

}  // namespace
}  // namespace lbmtrace::render
