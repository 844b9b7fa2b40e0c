// The Whitted tracer and its liquid intersector on a liquid sphere: IOR 1 without absorption
// renders as no liquid, first hits lie on the analytic sphere, the block skip changes no hit,
// images are bitwise the same for 1 and 2 threads, at depth 1 liquid pixels are black while
// the floor is lit, and the floor beyond the board is the plane in the outside colour.
#include "reference/render/tracer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <tbb/task_arena.h>
#include <glm/geometric.hpp>
#include "tests/support/fill_fields.h"
#include "tests/support/scenes.h"

#include "common/camera.h"
#include "common/scene.h"

namespace lbmtrace::render {
namespace {

constexpr int n = 32;
constexpr double radius = 10.0;
const glm::dvec3 centre(16.0);

/// fill = clamp(0.5 - (|p - c| - r), 0, 1) at the cell centres of a 32^3 grid.
template <class T>
Volume<T> sphere_volume() {
    return test::sphere_fill_volume<T>(glm::ivec3(n), centre, radius);
}

/// A 64 x 64 frame of the default 3/4 view over the 32^3 domain, with `liquid` optics.
RenderSettings sphere_settings(const nlohmann::json& liquid = nlohmann::json::object()) {
    Scene scene;
    scene.name = "sphere";
    scene.file = "sphere.json";
    scene.cells = glm::ivec3(n);
    scene.render = {{"camera", {{"width", 64}, {"height", 64}}}, {"liquid", liquid}};
    return parse_render_settings(scene);
}

double max_abs_difference(const Image& a, const Image& b) {
    double worst = 0.0;
    for (std::size_t i = 0; i < a.pixels.size(); ++i)
        worst = std::max(worst, double(std::abs(a.pixels[i] - b.pixels[i])));
    return worst;
}

int liquid_pixels(const Tracer<double>& tracer) {
    int count = 0;
    for (int y = 0; y < tracer.camera().height(); ++y)
        for (int x = 0; x < tracer.camera().width(); ++x)
            count += tracer.first_hit(tracer.camera().primary_ray(x, y, 0)).kind == HitKind::liquid;
    return count;
}

TEST(Tracer, IorOneWithoutAbsorptionRendersAsNoLiquid) {
    const RenderSettings settings =
        sphere_settings({{"ior", 1.0}, {"absorption", {0.0, 0.0, 0.0}}});
    const Tracer<double> with_liquid(settings, sphere_volume<double>());
    const Tracer<double> without(settings, std::nullopt);
    RenderStats stats_with, stats_without;
    const Image a = with_liquid.render(&stats_with);
    const Image b = without.render(&stats_without);
    const int covered = liquid_pixels(with_liquid);
    const double difference = max_abs_difference(a, b);
    std::printf(
        "IOR 1: %d of %d pixels see the liquid; max |difference| %.3g (bound 1e-6); "
        "rays %lld with liquid, %lld without\n",
        covered, 64 * 64, difference, static_cast<long long>(stats_with.rays.total()),
        static_cast<long long>(stats_without.rays.total()));
    EXPECT_GT(covered, 200);
    EXPECT_LE(difference, 1e-6);
}

void expect_first_hits_on_the_sphere(NormalMode mode) {
    RenderSettings settings = sphere_settings();
    settings.tracer.normals = mode;
    const Tracer<double> tracer(settings, sphere_volume<double>());
    const Camera& camera = tracer.camera();
    double max_error = 0.0, sum_error = 0.0, max_angle = 0.0, sum_angle = 0.0;
    int hits = 0;
    for (int y = 0; y < camera.height(); ++y)
        for (int x = 0; x < camera.width(); ++x) {
            const Hit hit = tracer.first_hit(camera.primary_ray(x, y, 0));
            if (hit.kind != HitKind::liquid) continue;
            EXPECT_FALSE(hit.starts_inside);
            const glm::dvec3 p = settings.volume.to_cells(hit.position);
            const double error = std::abs(glm::length(p - centre) - radius);
            const glm::dvec3 analytic = glm::normalize(p - centre);
            const double angle = std::acos(std::clamp(glm::dot(hit.normal, analytic), -1.0, 1.0)) *
                                 180.0 / std::numbers::pi;
            max_error = std::max(max_error, error);
            sum_error += error;
            max_angle = std::max(max_angle, angle);
            sum_angle += angle;
            ++hits;
        }
    std::printf(
        "sphere r = 10 on 32^3: %d first hits, distance to the sphere max %.4f mean %.4f "
        "cells (bound 0.12); %s normal error max %.3f mean %.3f degrees (printed only)\n",
        hits, max_error, sum_error / std::max(hits, 1), normal_mode_name(mode), max_angle,
        sum_angle / std::max(hits, 1));
    EXPECT_GT(hits, 200);
    EXPECT_LE(max_error, 0.12);
}

TEST(Tracer, FirstHitsLieOnTheSphere) {
    expect_first_hits_on_the_sphere(NormalMode::gradient);
    expect_first_hits_on_the_sphere(NormalMode::smooth);
}

TEST(Tracer, BlockSkipChangesNoHit) {
    const RenderSettings settings = sphere_settings();
    const LiquidVolumeIntersector<double> skipping(sphere_volume<double>(), settings.volume, 0.5,
                                                   NormalMode::gradient, true);
    const LiquidVolumeIntersector<double> plain(sphere_volume<double>(), settings.volume, 0.5,
                                                NormalMode::gradient, false);
    const Camera camera(settings.camera);
    int hits = 0, mismatches = 0;
    for (int y = 0; y < camera.height(); ++y)
        for (int x = 0; x < camera.width(); ++x) {
            const Ray ray = camera.primary_ray(x, y, 0);
            const auto a = skipping.intersect(ray.origin, ray.direction, 0.0, 1e30);
            const auto b = plain.intersect(ray.origin, ray.direction, 0.0, 1e30);
            hits += a.has_value();
            if (a.has_value() != b.has_value() || (a && (a->t != b->t || a->normal != b->normal)))
                ++mismatches;
        }
    std::printf("block skip: %d hits, %d differ from the plain walk (bound 0)\n", hits, mismatches);
    EXPECT_GT(hits, 200);
    EXPECT_EQ(mismatches, 0);
}

template <class T>
void expect_same_for_one_and_two_threads() {
    RenderSettings settings = sphere_settings({{"absorption", {0.05, 0.02, 0.01}}});
    settings.camera.samples_per_pixel = 2;
    const Tracer<T> tracer(settings, sphere_volume<T>());
    Image one, two;
    tbb::task_arena(1).execute([&] { one = tracer.render(); });
    tbb::task_arena(2).execute([&] { two = tracer.render(); });
    const bool equal =
        std::memcmp(one.pixels.data(), two.pixels.data(), one.pixels.size() * sizeof(float)) == 0;
    std::printf("%s tracer, 1 vs 2 threads: bitwise equal %s, max |difference| %.3g (bound 0)\n",
                sizeof(T) == 4 ? "float" : "double", equal ? "yes" : "no",
                max_abs_difference(one, two));
    EXPECT_TRUE(equal);
}

TEST(Tracer, BitwiseSameForOneAndTwoThreads) {
    expect_same_for_one_and_two_threads<double>();
    expect_same_for_one_and_two_threads<float>();
}

TEST(Tracer, DepthOneLeavesLiquidBlackAndLightsTheFloor) {
    RenderSettings settings = sphere_settings();
    settings.tracer.max_depth = 1;
    const Tracer<double> tracer(settings, sphere_volume<double>());
    RenderStats stats;
    const Image image = tracer.render(&stats);
    int liquid = 0, liquid_black = 0, floor = 0, floor_lit = 0;
    double floor_min = 1e30;
    for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < image.width; ++x) {
            const Hit hit = tracer.first_hit(tracer.camera().primary_ray(x, y, 0));
            const float r = image.pixels[image.index(x, y, 0)];
            const float g = image.pixels[image.index(x, y, 1)];
            const float b = image.pixels[image.index(x, y, 2)];
            if (hit.kind == HitKind::liquid) {
                ++liquid;
                liquid_black += r == 0 && g == 0 && b == 0;
            } else if (hit.kind == HitKind::floor) {
                ++floor;
                floor_lit += r > 0 && g > 0 && b > 0;
                floor_min = std::min(floor_min, double(std::min({r, g, b})));
            }
        }
    std::printf(
        "depth 1: %d of %d liquid pixels black, %d of %d floor pixels lit (darkest "
        "channel %.4f); %lld secondary rays (bound 0)\n",
        liquid_black, liquid, floor_lit, floor, floor_min,
        static_cast<long long>(stats.rays.secondary));
    EXPECT_GT(liquid, 200);
    EXPECT_GT(floor, 200);
    EXPECT_EQ(liquid_black, liquid);
    EXPECT_EQ(floor_lit, floor);
    EXPECT_EQ(stats.rays.secondary, 0);
}

using test::beyond_the_board_settings;

TEST(Tracer, FloorBeyondTheBoardHasTheOutsideColor) {
    // chessboard.outside_color is the floor plane beyond the board: rays that miss the board
    // meet the plane there (issue 10, part 7), not the sky.
    const RenderSettings unlit = beyond_the_board_settings("unlit");
    const Tracer<double> tracer(unlit, sphere_volume<double>());
    const Image image = tracer.render();
    const Camera& camera = tracer.camera();
    const glm::dvec3 outside = unlit.chessboard.outside_color;
    int beyond = 0, outside_colored = 0;
    double min_x = 1e30;
    for (int y = 0; y < camera.height(); ++y)
        for (int x = 0; x < camera.width(); ++x) {
            const Hit hit = tracer.first_hit(camera.primary_ray(x, y, 0));
            if (hit.kind == HitKind::floor &&
                hit.position.x > unlit.chessboard.origin.x + unlit.chessboard.extent.x) {
                ++beyond;
                min_x = std::min(min_x, hit.position.x);
            }
            bool same = true;
            for (int c = 0; c < 3; ++c)
                same = same && image.pixels[image.index(x, y, c)] == float(outside[c]);
            outside_colored += same;
        }
    const RayRecording record = tracer.record(8, 8);
    const auto floor_hit =
        std::find_if(record.events.begin(), record.events.end(),
                     [](const RayEvent& e) { return e.kind == RayEventKind::floor_hit; });
    std::printf(
        "beyond the board: %d of 256 first hits on the floor plane beyond it (nearest x %.1f, "
        "the board ends at 32); %d of 256 pixels exactly the outside colour (bound: all)\n",
        beyond, min_x, outside_colored);
    EXPECT_EQ(beyond, 256);
    EXPECT_EQ(outside_colored, 256);
    ASSERT_NE(floor_hit, record.events.end());
    EXPECT_EQ(floor_hit->color, outside);

    // Lit: the plane takes the light as the board does (albedo / pi times the irradiance), so
    // the channels keep the outside colour's ratios 1 : 2 : 3.
    const Tracer<double> lit(beyond_the_board_settings("lit"), sphere_volume<double>());
    const Image shaded = lit.render();
    int lit_pixels = 0;
    double worst = 0.0;
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 16; ++x) {
            const double r = shaded.pixels[shaded.index(x, y, 0)];
            if (!(r > 0)) continue;
            ++lit_pixels;
            for (int c = 1; c < 3; ++c)
                worst = std::max(
                    worst, std::abs(shaded.pixels[shaded.index(x, y, c)] / (r * (c + 1)) - 1.0));
        }
    // The image's floats round each channel by up to 2^-24 relative, so a ratio of two by up to
    // 2^-23: the bound is that noise floor with a margin of 2.
    const double bound = 2 * std::ldexp(1.0, -23);
    std::printf(
        "lit: %d of 256 pixels lit; channel ratios off 1:2:3 by %.3g (bound %.3g: two float "
        "roundings, margin 2)\n",
        lit_pixels, worst, bound);
    EXPECT_GT(lit_pixels, 128);
    EXPECT_LE(worst, bound);
}

}  // namespace
}  // namespace lbmtrace::render
