// The tracer with caustics (tracer.h, "Caustics"): a water sphere over a lit floor under a
// directional light focuses a bright spot on the floor under it, at least 10 times the radiance
// of the floor the light reaches directly; the floor's total light with caustics never exceeds what
// it gets when the liquid is transparent to shadow rays (energy: the liquid only redistributes or
// loses what it intercepts; the map's own bound, total power <= power through the box, is
// PhotonMap.FloorPowerNeverExceedsPowerThroughTheBox); images with caustics are bitwise the same
// for 1 and 2 threads; without caustics (off, or asked for but with_caustics() false) the image
// is the plain tracer's, bit for bit.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <optional>

#include <gtest/gtest.h>

#include <tbb/task_arena.h>
#include <glm/geometric.hpp>
#include "tests/support/fill_fields.h"

#include "common/scene.h"
#include "reference/render/tracer.h"

namespace lbmtrace::render {
namespace {

constexpr int n = 32;
constexpr double ior = 1.333;
constexpr double albedo = 0.8;
constexpr double pi = std::numbers::pi;
/// A sphere of radius 8 whose bottom is 8 cells over the floor: the paraxial back focal distance
/// of a water ball lens, n r / (2 (n - 1)) - r = 8.01.
constexpr double radius = 8.0;
const glm::dvec3 centre(16.0, 16.0, 16.0);

Volume<double> sphere_volume() {
    return test::sphere_fill_volume<double>(glm::ivec3(n), centre, radius);
}

/// A uniform white-ish board (both squares `albedo`) under a light straight down (irradiance
/// pi, so the directly lit board has radiance `albedo`), 64 x 64, with `caustics` and `liquid`.
RenderSettings settings_with(const nlohmann::json& caustics,
                             const nlohmann::json& liquid = {{"ior", ior}}) {
    Scene scene;
    scene.name = "caustics";
    scene.file = "caustics.json";
    scene.cells = glm::ivec3(n);
    scene.render = {
        {"camera", {{"width", 64}, {"height", 64}}},
        {"chessboard", {{"colors", {{albedo, albedo, albedo}, {albedo, albedo, albedo}}}}},
        {"light", {{"type", "directional"}, {"direction", {0.0, -1.0, 0.0}}}},
        {"liquid", liquid},
        {"caustics", caustics}};
    return parse_render_settings(scene);
}

const nlohmann::json caustics_on = {
    {"photons", 1 << 18}, {"resolution", 128}, {"kernel_radius", 0.5}};

bool bitwise_equal(const Image& a, const Image& b) {
    return a.pixels.size() == b.pixels.size() &&
           std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(float)) == 0;
}

/// The floor's radiance (red) at world (x, z), seen straight down from just above it.
double floor_radiance(const Tracer<double>& tracer, double x, double z) {
    RayCounts counts;
    const Ray ray{glm::dvec3(x, 1.0, z), glm::dvec3(0.0, -1.0, 0.0)};
    return tracer.radiance(ray, 1, counts).x;
}

TEST(TracerCaustics, SphereFocusesABrightSpotAndCreatesNoEnergy) {
    const RenderSettings on = settings_with(caustics_on);
    const RenderSettings off = settings_with("off");
    ASSERT_TRUE(on.with_caustics());
    const Tracer<double> lit(on, sphere_volume());
    const Tracer<double> plain(off, sphere_volume());
    ASSERT_NE(lit.caustic_map(), nullptr);
    ASSERT_EQ(plain.caustic_map(), nullptr);
    const PhotonStats& photons = lit.photon_stats();

    // Probe the floor over the volume's footprint on a fine grid.
    constexpr int probes = 160;
    constexpr double step = double(n) / probes;
    double peak = 0.0, sum_on = 0.0, sum_off = 0.0, max_on = 0.0;
    glm::dvec2 peak_at(0.0);
    for (int j = 0; j < probes; ++j)
        for (int i = 0; i < probes; ++i) {
            const double x = (i + 0.5) * step, z = (j + 0.5) * step;
            const double l_on = floor_radiance(lit, x, z), l_off = floor_radiance(plain, x, z);
            ASSERT_TRUE(std::isfinite(l_on));
            sum_on += l_on;
            sum_off += l_off;
            max_on = std::max(max_on, l_on);
            if (l_on > peak) {
                peak = l_on;
                peak_at = {x, z};
            }
        }
    // The floor the light reaches directly (not under the sphere), on and off.
    const double direct_on = floor_radiance(lit, 2.0, 2.0);
    const double direct_off = floor_radiance(plain, 2.0, 2.0);
    // Irradiance integrals over the footprint: radiance * pi / albedo * probe area.
    const double to_power = pi / albedo * step * step;
    const double power_on = sum_on * to_power, power_off = sum_off * to_power;
    const double intercepted = pi * radius * radius * pi;  // E pi r^2, E = pi
    std::printf(
        "caustics: %lld photons, %lld on the floor, map built in %.3f s; map power %.2f, power "
        "through the box %.2f, E pi r^2 intercepted by the sphere %.2f\n",
        static_cast<long long>(photons.emitted), static_cast<long long>(photons.on_floor),
        photons.seconds, lit.caustic_map()->total_power().x, photons.box_power.x, intercepted);
    std::printf(
        "caustics: focus radiance %.3f at (%.2f, %.2f) (axis (16, 16)); directly lit floor %.4f "
        "(caustics off %.4f, albedo %.2f; the excess, light the sphere reflects, bound 0.01); "
        "focus / direct = %.2f (bound >= 10)\n",
        peak, peak_at.x, peak_at.y, direct_on, direct_off, albedo, peak / direct_on);
    std::printf(
        "caustics: footprint power with caustics %.2f, with the liquid transparent to shadow "
        "rays %.2f, ratio %.4f (bounds (0.8, 1.02]); max floor radiance %.3f\n",
        power_on, power_off, power_on / power_off, max_on);
    EXPECT_GT(photons.on_floor, 10000);
    // Far from the sphere the floor gets its direct light plus a little light the sphere
    // reflects onto it (photons reflected at the surface count: a specular event).
    EXPECT_NEAR(direct_off, albedo, 1e-12);
    EXPECT_GE(direct_on, direct_off);
    EXPECT_LE(direct_on - direct_off, 0.01);
    EXPECT_GE(peak / direct_on, 10.0);
    EXPECT_LE(glm::length(peak_at - glm::dvec2(16.0)), 1.5);
    EXPECT_LE(lit.caustic_map()->total_power().x, photons.box_power.x * (1 + 1e-12));
    EXPECT_LE(lit.caustic_map()->total_power().x, intercepted * 1.02);
    EXPECT_LE(power_on, power_off * 1.02);
    EXPECT_GT(power_on, power_off * 0.8);
}

TEST(TracerCaustics, BitwiseSameForOneAndTwoThreads) {
    RenderSettings settings = settings_with(caustics_on);
    settings.camera.samples_per_pixel = 2;
    Image one, two;
    RenderStats stats_one, stats_two;
    // The photon map too is built on each arena.
    tbb::task_arena(1).execute([&] {
        const Tracer<double> tracer(settings, sphere_volume());
        one = tracer.render(&stats_one);
    });
    tbb::task_arena(2).execute([&] {
        const Tracer<double> tracer(settings, sphere_volume());
        two = tracer.render(&stats_two);
    });
    const bool equal = bitwise_equal(one, two);
    std::printf(
        "caustics, 1 vs 2 threads: bitwise equal %s; %lld photons on the floor (1 thread), %lld "
        "(2 threads); map %.3f s, frame %.3f s (1 thread)\n",
        equal ? "yes" : "no", static_cast<long long>(stats_one.photons.on_floor),
        static_cast<long long>(stats_two.photons.on_floor), stats_one.photons.seconds,
        stats_one.seconds);
    EXPECT_TRUE(stats_one.caustics);
    EXPECT_EQ(stats_one.photons.on_floor, stats_two.photons.on_floor);
    EXPECT_TRUE(equal);
}

TEST(TracerCaustics, WithoutCausticsTheImageIsUnchanged) {
    // Caustics off against caustics asked for where with_caustics() is false (IOR 1 with
    // absorption: nothing focuses), and against caustics on with no liquid (no map to build):
    // each pair renders bitwise the same image with the same rays.
    const nlohmann::json flat = {{"ior", 1.0}, {"absorption", {0.05, 0.02, 0.01}}};
    const RenderSettings off = settings_with("off", flat);
    const RenderSettings asked = settings_with(caustics_on, flat);
    ASSERT_FALSE(asked.with_caustics());
    const Tracer<double> a(off, sphere_volume()), b(asked, sphere_volume());
    RenderStats sa, sb;
    const Image ia = a.render(&sa), ib = b.render(&sb);
    const RenderSettings on_water = settings_with(caustics_on);
    const RenderSettings off_water = settings_with("off");
    const Tracer<double> c(off_water, std::nullopt), d(on_water, std::nullopt);
    RenderStats sc, sd;
    const Image ic = c.render(&sc), id = d.render(&sd);
    std::printf(
        "caustics off vs asked with IOR 1: bitwise %s (%lld vs %lld rays); off vs on without a "
        "liquid: bitwise %s (%lld vs %lld rays)\n",
        bitwise_equal(ia, ib) ? "equal" : "DIFFERENT", static_cast<long long>(sa.rays.total()),
        static_cast<long long>(sb.rays.total()), bitwise_equal(ic, id) ? "equal" : "DIFFERENT",
        static_cast<long long>(sc.rays.total()), static_cast<long long>(sd.rays.total()));
    EXPECT_EQ(b.caustic_map(), nullptr);
    EXPECT_EQ(d.caustic_map(), nullptr);
    EXPECT_FALSE(sb.caustics);
    EXPECT_TRUE(bitwise_equal(ia, ib));
    EXPECT_TRUE(bitwise_equal(ic, id));
    EXPECT_EQ(sa.rays.total(), sb.rays.total());
    EXPECT_EQ(sc.rays.total(), sd.rays.total());

    // With caustics on, only pixels that see the board change: sky pixels and those on the floor
    // beyond the board (which the map does not cover, with no liquid between them and the light
    // straight above) are bitwise the caustics-off ones.
    const Tracer<double> lit(on_water, sphere_volume()), plain(off_water, sphere_volume());
    const Image with = lit.render(), without = plain.render();
    int sky = 0, sky_same = 0, changed = 0;
    for (int y = 0; y < with.height; ++y)
        for (int x = 0; x < with.width; ++x) {
            bool same = true;
            for (int ch = 0; ch < 3; ++ch)
                same = same &&
                       with.pixels[with.index(x, y, ch)] == without.pixels[without.index(x, y, ch)];
            changed += !same;
            const Hit hit = lit.first_hit(lit.camera().primary_ray(x, y, 0));
            const Chessboard& board = on_water.chessboard;
            const bool beyond_the_board =
                hit.kind == HitKind::floor && !(hit.position.x >= board.origin.x &&
                                                hit.position.x <= board.origin.x + board.extent.x &&
                                                hit.position.z >= board.origin.z &&
                                                hit.position.z <= board.origin.z + board.extent.y);
            if (hit.kind == HitKind::none || beyond_the_board) {
                ++sky;
                sky_same += same;
            }
        }
    std::printf(
        "caustics on vs off: %d of %d pixels change; %d of %d pixels of sky or floor beyond the "
        "board bitwise equal\n",
        changed, with.width * with.height, sky_same, sky);
    EXPECT_GT(changed, 0);
    EXPECT_GT(sky, 0);
    EXPECT_EQ(sky_same, sky);
}

}  // namespace
}  // namespace lbmtrace::render
