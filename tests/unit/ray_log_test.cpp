// The single-ray debugger: every event kind survives a JSON round trip, and a recorded pixel of
// the sphere scene shows its camera ray, dual cells in order of t, a root, the tracer's own first
// hit, Fresnel terms that sum to 1 and the tracer's radiance; a floor pixel shows its floor hit.
#include "common/ray_log.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <stdexcept>

#include <gtest/gtest.h>

#include <glm/geometric.hpp>
#include "tests/support/fill_fields.h"

#include "common/scene.h"
#include "reference/render/tracer.h"

namespace lbmtrace::render {
namespace {

constexpr int n = 32;
constexpr double radius = 10.0;
const glm::dvec3 centre(16.0);

Volume<double> sphere_volume() {
    return test::sphere_fill_volume<double>(glm::ivec3(n), centre, radius);
}

RenderSettings sphere_settings() {
    Scene scene;
    scene.name = "sphere";
    scene.file = "sphere.json";
    scene.cells = glm::ivec3(n);
    scene.render = {{"camera", {{"width", 32}, {"height", 32}}},
                    {"liquid", {{"absorption", {0.01, 0.02, 0.03}}}}};
    return parse_render_settings(scene);
}

RayEvent filled(RayEventKind kind) {
    RayEvent e;
    e.kind = kind;
    e.level = 3;
    for (const std::string& f : ray_event_fields(kind)) {
        if (f == "pixel_x") e.pixel_x = 7;
        if (f == "pixel_y") e.pixel_y = 11;
        if (f == "sample") e.sample = 2;
        if (f == "origin") e.origin = {0.1, -2.5e-17, 1e300};
        if (f == "direction") e.direction = {-0.0, 1.0 / 3.0, std::nextafter(1.0, 2.0)};
        if (f == "cell") e.cell = {-1, 4, 31};
        if (f == "t_in") e.t_in = 0.30000000000000004;
        if (f == "t_out") e.t_out = std::numeric_limits<double>::infinity();
        if (f == "corners")
            for (int i = 0; i < 8; ++i) e.corners[std::size_t(i)] = 0.1 * i + 1e-12;
        if (f == "candidate") e.candidate = true;
        if (f == "t") e.t = 36.831342586712345;
        if (f == "position") e.position = {1.5, 2.25, -3.125};
        if (f == "normal") e.normal = {0.6, 0.0, -0.8};
        if (f == "inside") e.inside = true;
        if (f == "cosine") e.cosine = 0.9321023;
        if (f == "n1") e.n1 = 1.333;
        if (f == "n2") e.n2 = 1.0;
        if (f == "reflectance") e.reflectance = 0.0206080889;
        if (f == "transmittance") e.transmittance = 1 - 0.0206080889;
        if (f == "color") e.color = {0.6, 0.7, 0.85};
        if (f == "box") e.box = 2;
        if (f == "visible") e.visible = true;
        if (f == "throughput") e.throughput = {0.25, 0.5, 0.125};
        if (f == "detail") e.detail = "crossing \"quoted\"";
    }
    return e;
}

TEST(RayLog, EveryKindRoundTripsThroughJson) {
    int kinds = 0;
    for (const RayEventKind kind : all_ray_event_kinds()) {
        const RayEvent e = filled(kind);
        const std::string line = ray_event_json(e);
        EXPECT_EQ(line.find('\n'), std::string::npos);
        const RayEvent back = parse_ray_event_json(line);
        EXPECT_EQ(back, e) << line;
        EXPECT_EQ(ray_event_kind_from_name(ray_event_kind_name(kind)), kind);
        EXPECT_FALSE(format_ray_event(e).empty());
        ++kinds;
    }
    std::printf("%d event kinds round-trip exactly through JSON\n", kinds);
    EXPECT_GE(kinds, 14);
    EXPECT_THROW(parse_ray_event_json("{\"kind\": \"warp\", \"level\": 1}"), std::invalid_argument);
    EXPECT_THROW(parse_ray_event_json("{\"kind\": \"root\", \"level\": 1}"), std::invalid_argument);
    EXPECT_THROW(parse_ray_event_json("not json"), std::invalid_argument);
    // A number past a double's range escaped as nlohmann's out_of_range (ray_log fuzz target,
    // corpus/ray_log/crash_number_overflow.jsonl).
    EXPECT_THROW(parse_ray_event_json(R"({"kind": "depth_limit", "level": 1e999})"),
                 std::invalid_argument);
    // An integer past int's range wrapped silently.
    EXPECT_THROW(parse_ray_event_json(R"({"kind": "depth_limit", "level": 3000000000})"),
                 std::invalid_argument);
    EXPECT_THROW(parse_ray_event_json(R"({"kind": "depth_limit", "level": -2147483649})"),
                 std::invalid_argument);
    // Found by the ray_log fuzz target (corpus/ray_log/crash_level_int_min.jsonl): level
    // INT_MIN overflowed the indentation in format_ray_event. Levels are 1 (camera ray) to one
    // past the deepest tracer.
    EXPECT_THROW(parse_ray_event_json(R"({"kind": "depth_limit", "level": -2147483648})"),
                 std::invalid_argument);
    EXPECT_THROW(parse_ray_event_json(R"({"kind": "depth_limit", "level": 0})"),
                 std::invalid_argument);
    EXPECT_EQ(parse_ray_event_json(R"({"kind": "depth_limit", "level": 33})").level, 33);
    EXPECT_THROW(parse_ray_event_json(R"({"kind": "depth_limit", "level": 34})"),
                 std::invalid_argument);
}

std::optional<glm::ivec2> find_pixel(const Tracer<double>& tracer, HitKind kind) {
    for (int y = 0; y < tracer.camera().height(); ++y)
        for (int x = 0; x < tracer.camera().width(); ++x)
            if (tracer.first_hit(tracer.camera().primary_ray(x, y, 0)).kind == kind)
                return glm::ivec2(x, y);
    return std::nullopt;
}

TEST(TracerRecord, LiquidPixelShowsWalkRootHitAndFresnel) {
    const Tracer<double> tracer(sphere_settings(), sphere_volume());
    const int px = 16, py = 16;
    const Ray ray = tracer.camera().primary_ray(px, py, 0);
    const Hit first = tracer.first_hit(ray);
    ASSERT_EQ(first.kind, HitKind::liquid);
    const RayRecording rec = tracer.record(px, py);
    ASSERT_FALSE(rec.events.empty());
    EXPECT_EQ(rec.events.front().kind, RayEventKind::camera_ray);
    EXPECT_EQ(rec.events.front().pixel_x, px);

    int cells = 0;
    double last_t = -1.0;
    std::optional<RayEvent> root, hit, fresnel;
    for (const RayEvent& e : rec.events) {
        if (e.level != 1) break;
        if (e.kind == RayEventKind::dual_cell) {
            EXPECT_LT(e.t_in, e.t_out);
            EXPECT_GE(e.t_in, last_t);
            last_t = e.t_out;
            ++cells;
        }
        if (e.kind == RayEventKind::root && !root) root = e;
        if (e.kind == RayEventKind::liquid_hit && !hit) hit = e;
        if (e.kind == RayEventKind::fresnel && !fresnel) fresnel = e;
        EXPECT_NE(e.kind, RayEventKind::note) << e.detail;
    }
    ASSERT_TRUE(root && hit && fresnel);
    // The log is the renderer's own path: the recorded hit, root and radiance are the
    // non-recording tracer's, bit for bit. R + T is 1 to double rounding (bound: 4 ulps).
    const double rt = fresnel->reflectance + fresnel->transmittance;
    const double rt_bound = 4 * std::numeric_limits<double>::epsilon();
    RayCounts counts;
    const glm::dvec3 expected = tracer.radiance(ray, 1, counts);
    std::printf(
        "pixel (%d, %d): %zu events, %d level-1 dual cells; hit t %.17g, root t %.17g, "
        "first_hit t %.17g (must be equal); R + T - 1 = %.3g (bound %.3g); radiance "
        "(%.17g, %.17g, %.17g), rendering's (%.17g, %.17g, %.17g) (must be equal)\n",
        px, py, rec.events.size(), cells, hit->t, root->t, first.t, rt - 1, rt_bound,
        rec.radiance.x, rec.radiance.y, rec.radiance.z, expected.x, expected.y, expected.z);
    EXPECT_GT(cells, 0);
    EXPECT_EQ(hit->t, first.t);
    EXPECT_EQ(root->t, hit->t);
    EXPECT_LE(std::abs(rt - 1.0), rt_bound);
    EXPECT_EQ(rec.radiance, expected);
    for (const RayEvent& e : rec.events) EXPECT_EQ(parse_ray_event_json(ray_event_json(e)), e);
}

// The log's capacity is exact: a path of N events records with room for N and is refused with
// room for N - 1, so `lbmtrace ray` stops with a message before a long path exhausts memory.
TEST(TracerRecord, APathPastTheLogCapacityIsRefused) {
    const Tracer<double> tracer(sphere_settings(), sphere_volume());
    const std::size_t events = tracer.record(16, 16).events.size();
    ASSERT_GT(events, 2u);
    std::printf("pixel (16, 16): %zu events; capacity %zu records, %zu is refused\n", events,
                events, events - 1);
    EXPECT_EQ(tracer.record(16, 16, 0, events).events.size(), events);
    try {
        tracer.record(16, 16, 0, events - 1);
        FAIL() << "a log of " << events << " events fitted in " << events - 1;
    } catch (const RayLogFull& full) {
        EXPECT_EQ(full.capacity, events - 1);
    }
}

TEST(TracerRecord, FloorPixelShowsFloorHit) {
    const Tracer<double> tracer(sphere_settings(), sphere_volume());
    const std::optional<glm::ivec2> pixel = find_pixel(tracer, HitKind::floor);
    ASSERT_TRUE(pixel);
    const RayRecording rec = tracer.record(pixel->x, pixel->y);
    const auto floor = std::find_if(rec.events.begin(), rec.events.end(), [](const RayEvent& e) {
        return e.kind == RayEventKind::floor_hit && e.level == 1;
    });
    ASSERT_NE(floor, rec.events.end());
    const Hit first = tracer.first_hit(tracer.camera().primary_ray(pixel->x, pixel->y, 0));
    RayCounts counts;
    const glm::dvec3 expected =
        tracer.radiance(tracer.camera().primary_ray(pixel->x, pixel->y, 0), 1, counts);
    std::printf("floor pixel (%d, %d): floor hit t %.12g vs first_hit %.12g\n", pixel->x, pixel->y,
                floor->t, first.t);
    EXPECT_EQ(floor->t, first.t);
    EXPECT_EQ(rec.radiance, expected);
    EXPECT_THROW(tracer.record(32, 0), std::out_of_range);
    EXPECT_THROW(tracer.record(0, 0, 1), std::out_of_range);
}

}  // namespace
}  // namespace lbmtrace::render
