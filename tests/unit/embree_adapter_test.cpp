// The Embree scene: floor, boxes and the liquid user geometry in one query; shadow rays; the same
// answers from many threads as from one.
#include <atomic>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <tbb/parallel_for.h>
#include <glm/geometric.hpp>

#include "reference/render/embree_adapter.h"

namespace lbmtrace {
namespace {

// A liquid sphere inside the liquid box, intersected analytically; counts its calls.
struct SphereLiquid {
    glm::dvec3 centre{-1.0, 1.0, -1.0};
    double radius = 0.8;
    std::atomic<long>* calls = nullptr;

    std::optional<LiquidHit> operator()(const glm::dvec3& origin, const glm::dvec3& direction,
                                        double t_near, double t_far) const {
        if (calls) ++*calls;
        const glm::dvec3 oc = origin - centre;
        const double a = glm::dot(direction, direction);
        const double b = glm::dot(oc, direction);
        const double c = glm::dot(oc, oc) - radius * radius;
        const double discriminant = b * b - a * c;
        if (discriminant < 0) return std::nullopt;
        const double root = std::sqrt(discriminant);
        const bool inside = c < 0;
        for (const double t : {(-b - root) / a, (-b + root) / a}) {
            if (t >= t_near && t <= t_far) {
                return LiquidHit{t, glm::normalize(origin + t * direction - centre), inside};
            }
        }
        return std::nullopt;
    }
};

constexpr int table_id = 7, table_color = 3;
constexpr int wall_id = 9, wall_color = 1;

SceneGeometry test_geometry() {
    SceneGeometry geometry;
    geometry.floor = FloorQuad{0.0, {-10.0, -10.0}, {10.0, 10.0}};
    geometry.boxes.push_back({{2.0, 0.0, 2.0}, {4.0, 1.0, 4.0}, table_id, table_color});
    geometry.boxes.push_back({{1.0, 0.0, -2.0}, {1.5, 2.0, 0.0}, wall_id, wall_color});
    geometry.liquid_box = std::pair{glm::dvec3(-2.0, 0.0, -2.0), glm::dvec3(0.0, 2.0, 0.0)};
    return geometry;
}

class EmbreeSceneTest : public ::testing::Test {
  protected:
    EmbreeSceneTest()
        : scene_(device_, test_geometry(), SphereLiquid{{-1.0, 1.0, -1.0}, 0.8, &calls_}) {}

    static SceneRay ray(glm::dvec3 origin, glm::dvec3 direction) {
        return SceneRay{origin, direction};
    }

    std::atomic<long> calls_{0};
    EmbreeDevice device_;
    EmbreeScene scene_;
};

void expect_vec_near(const glm::dvec3& actual, const glm::dvec3& expected, double bound) {
    EXPECT_NEAR(actual.x, expected.x, bound);
    EXPECT_NEAR(actual.y, expected.y, bound);
    EXPECT_NEAR(actual.z, expected.z, bound);
}

TEST_F(EmbreeSceneTest, StraightDownHitsFloor) {
    const Hit hit = scene_.intersect(ray({5.0, 3.0, -5.0}, {0.0, -1.0, 0.0}));
    ASSERT_EQ(hit.kind, HitKind::floor);
    std::printf("floor: t %.17g (expected 3), position (%g, %g, %g)\n", hit.t, hit.position.x,
                hit.position.y, hit.position.z);
    EXPECT_EQ(hit.t, 3.0);
    EXPECT_EQ(hit.position, glm::dvec3(5.0, 0.0, -5.0));
    EXPECT_EQ(hit.normal, glm::dvec3(0.0, 1.0, 0.0));
    EXPECT_EQ(hit.box_id, -1);

    // t is the ray's own parameter: a direction of length 2 halves it.
    EXPECT_EQ(scene_.intersect(ray({5.0, 3.0, -5.0}, {0.0, -2.0, 0.0})).t, 1.5);
    // From below, the normal faces the ray.
    const Hit below = scene_.intersect(ray({5.0, -3.0, -5.0}, {0.0, 1.0, 0.0}));
    ASSERT_EQ(below.kind, HitKind::floor);
    EXPECT_EQ(below.normal, glm::dvec3(0.0, -1.0, 0.0));
    // A slanted ray: t in double from the plane, not Embree's float.
    const Hit slanted = scene_.intersect(ray({5.0, 3.0, -5.0}, {0.1, -0.3, 0.2}));
    ASSERT_EQ(slanted.kind, HitKind::floor);
    EXPECT_NEAR(slanted.t, 10.0, 1e-14);
    EXPECT_EQ(slanted.position.y, 0.0);
    // Beyond the board, t_max short of the floor, and a ray going up: nothing.
    EXPECT_FALSE(scene_.intersect(ray({20.0, 3.0, 0.0}, {0.0, -1.0, 0.0})).hit());
    EXPECT_FALSE(scene_.intersect(SceneRay{{5.0, 3.0, -5.0}, {0.0, -1.0, 0.0}, 0.0, 2.9}).hit());
    EXPECT_FALSE(scene_.intersect(ray({5.0, 3.0, -5.0}, {0.0, 1.0, 0.0})).hit());
}

TEST_F(EmbreeSceneTest, RobustOnTheFloorDiagonal) {
    // The quad's two triangles share the diagonal x = z; rays straight down onto it must hit.
    int hits = 0;
    const int rays = 1001;
    for (int i = 0; i < rays; ++i) {
        const double s = -9.0 + 18.0 * i / (rays - 1);
        if (s > -2.5 && s < 4.5) continue;  // the liquid box and the table
        const Hit hit = scene_.intersect(ray({s, 3.0, s}, {0.0, -1.0, 0.0}));
        hits += hit.kind == HitKind::floor;
    }
    int expected = 0;
    for (int i = 0; i < rays; ++i) {
        const double s = -9.0 + 18.0 * i / (rays - 1);
        expected += !(s > -2.5 && s < 4.5);
    }
    std::printf("diagonal: %d of %d rays hit the floor\n", hits, expected);
    EXPECT_EQ(hits, expected);
}

TEST_F(EmbreeSceneTest, BoxFacesWithNormalAndId) {
    struct Case {
        glm::dvec3 origin, direction;
        double t;
        glm::dvec3 normal;
    };
    const Case cases[] = {
        {{3.0, 0.5, -5.0}, {0.0, 0.0, 1.0}, 7.0, {0.0, 0.0, -1.0}},  // z = 2 face
        {{3.0, 0.5, 9.0}, {0.0, 0.0, -1.0}, 5.0, {0.0, 0.0, 1.0}},   // z = 4 face
        {{3.0, 5.0, 3.0}, {0.0, -1.0, 0.0}, 4.0, {0.0, 1.0, 0.0}},   // top
        {{8.0, 0.25, 3.0}, {-2.0, 0.0, 0.0}, 2.0, {1.0, 0.0, 0.0}},  // x = 4 face
        {{-0.5, 0.5, 3.5}, {1.0, 0.0, 0.0}, 2.5, {-1.0, 0.0, 0.0}},  // x = 2 face
        {{3.0, 0.5, 3.0}, {1.0, 0.0, 0.0}, 1.0, {-1.0, 0.0, 0.0}},   // from inside: x = 4
    };
    for (const Case& c : cases) {
        const Hit hit = scene_.intersect(ray(c.origin, c.direction));
        ASSERT_EQ(hit.kind, HitKind::box);
        EXPECT_EQ(hit.t, c.t);
        EXPECT_EQ(hit.normal, c.normal);
        EXPECT_LT(glm::dot(hit.normal, c.direction), 0.0);
        EXPECT_EQ(hit.box_id, table_id);
        EXPECT_EQ(hit.color_index, table_color);
        expect_vec_near(hit.position, c.origin + c.t * c.direction, 0.0);
    }
    // The wall in front of the liquid box wins over the liquid behind it.
    const Hit wall = scene_.intersect(ray({5.0, 1.0, -1.0}, {-1.0, 0.0, 0.0}));
    ASSERT_EQ(wall.kind, HitKind::box);
    EXPECT_EQ(wall.t, 3.5);
    EXPECT_EQ(wall.box_id, wall_id);
    EXPECT_EQ(wall.color_index, wall_color);
    std::printf("boxes: %zu face rays and one wall ray hit with exact t, normal and id\n",
                std::size(cases));
}

TEST_F(EmbreeSceneTest, LiquidNearerThanFloorOrMissed) {
    // Down through the sphere's top (y = 1.8): liquid at t = 3.2, floor at t = 5.
    long before = calls_;
    const Hit liquid = scene_.intersect(ray({-1.0, 5.0, -1.0}, {0.0, -1.0, 0.0}));
    ASSERT_EQ(liquid.kind, HitKind::liquid);
    EXPECT_GT(calls_ - before, 0);
    EXPECT_NEAR(liquid.t, 3.2, 1e-14);
    expect_vec_near(liquid.position, {-1.0, 1.8, -1.0}, 1e-14);
    expect_vec_near(liquid.normal, {0.0, 1.0, 0.0}, 1e-14);
    EXPECT_FALSE(liquid.starts_inside);
    EXPECT_EQ(liquid.box_id, -1);

    // Through the liquid box, past the sphere: the callback runs, misses, the floor is returned.
    before = calls_;
    const Hit floor = scene_.intersect(ray({-1.9, 5.0, -1.9}, {0.0, -1.0, 0.0}));
    const long miss_calls = calls_ - before;
    ASSERT_EQ(floor.kind, HitKind::floor);
    EXPECT_GT(miss_calls, 0);
    EXPECT_EQ(floor.t, 5.0);

    // From the other side the liquid is nearer than the wall.
    const Hit side = scene_.intersect(ray({-5.0, 1.0, -1.0}, {1.0, 0.0, 0.0}));
    ASSERT_EQ(side.kind, HitKind::liquid);
    EXPECT_NEAR(side.t, 3.2, 1e-14);
    expect_vec_near(side.normal, {-1.0, 0.0, 0.0}, 1e-14);

    // A per-query callback replaces the scene's: a liquid that is never there.
    long other_calls = 0;
    const LiquidIntersector nothing = [&other_calls](const glm::dvec3&, const glm::dvec3&, double,
                                                     double) -> std::optional<LiquidHit> {
        ++other_calls;
        return std::nullopt;
    };
    before = calls_;
    const Hit replaced = scene_.intersect(ray({-1.0, 5.0, -1.0}, {0.0, -1.0, 0.0}), nothing);
    EXPECT_EQ(replaced.kind, HitKind::floor);
    EXPECT_EQ(other_calls, 1);
    EXPECT_EQ(calls_ - before, 0);
    std::printf("liquid: hit t %.17g (expected 3.2); miss ray: %ld callback call(s), floor t %g\n",
                liquid.t, miss_calls, floor.t);
}

TEST_F(EmbreeSceneTest, RayStartingInsideTheVolumeReachesTheCallback) {
    // From the sphere's centre, t_min 0: the user geometry's bounds hold the origin.
    std::vector<glm::dvec3> directions = {{1.0, 0.0, 0.0},  {-1.0, 0.0, 0.0},  {0.0, 1.0, 0.0},
                                          {0.0, -1.0, 0.0}, {0.0, 0.0, 1.0},   {0.0, 0.0, -1.0},
                                          {0.6, 0.0, 0.8},  {-0.48, 0.6, 0.64}};
    int inside_hits = 0;
    for (const glm::dvec3& d : directions) {
        const long before = calls_;
        const Hit hit = scene_.intersect(ray({-1.0, 1.0, -1.0}, d));
        EXPECT_GT(calls_ - before, 0);
        ASSERT_EQ(hit.kind, HitKind::liquid);
        EXPECT_TRUE(hit.starts_inside);
        EXPECT_NEAR(hit.t, 0.8, 1e-14);
        inside_hits += hit.starts_inside;
    }
    // Inside the box but outside the sphere, heading away from it: called, then the floor.
    const long before = calls_;
    const Hit hit = scene_.intersect(ray({-1.9, 0.5, -0.1}, {0.0, -1.0, 0.0}));
    EXPECT_GT(calls_ - before, 0);
    EXPECT_EQ(hit.kind, HitKind::floor);
    EXPECT_EQ(hit.t, 0.5);
    // On the box's face exactly.
    const Hit on_face = scene_.intersect(ray({-1.0, 1.0, 0.0}, {0.0, 0.0, -1.0}));
    ASSERT_EQ(on_face.kind, HitKind::liquid);
    EXPECT_NEAR(on_face.t, 0.2, 1e-14);
    std::printf("inside: %d of %zu rays from the liquid's centre hit its surface from inside\n",
                inside_hits, directions.size());
}

TEST_F(EmbreeSceneTest, ShadowRays) {
    // Down onto the table top at t = 4.
    const SceneRay down = ray({3.0, 5.0, 3.0}, {0.0, -1.0, 0.0});
    EXPECT_FALSE(scene_.occluded(down, 3.9));
    EXPECT_TRUE(scene_.occluded(down, 4.1));
    // Floor: occludes past t = 5 away from boxes.
    const SceneRay open = ray({6.0, 5.0, -6.0}, {0.0, -1.0, 0.0});
    EXPECT_FALSE(scene_.occluded(open, 4.9));
    EXPECT_TRUE(scene_.occluded(open, 5.1));
    // Nothing up there.
    EXPECT_FALSE(scene_.occluded(ray({6.0, 5.0, -6.0}, {0.0, 1.0, 0.0}), 1e30));

    // Up from the floor through the sphere (bottom at y = 0.2).
    const SceneRay up = SceneRay{{-1.0, 0.0, -1.0}, {0.0, 1.0, 0.0}, 1e-4};
    long before = calls_;
    EXPECT_FALSE(scene_.occluded(up, 10.0, LiquidShadow::transparent));
    const long transparent_calls = calls_ - before;
    EXPECT_EQ(transparent_calls, 0);
    before = calls_;
    EXPECT_TRUE(scene_.occluded(up, 10.0, LiquidShadow::opaque));
    const long opaque_calls = calls_ - before;
    EXPECT_GT(opaque_calls, 0);
    EXPECT_FALSE(scene_.occluded(up, 0.15, LiquidShadow::opaque));  // stops below the sphere
    // In the liquid box but clear of the sphere: the callback says no.
    EXPECT_FALSE(scene_.occluded(SceneRay{{-1.9, 0.0, -1.9}, {0.0, 1.0, 0.0}, 1e-4}, 10.0,
                                 LiquidShadow::opaque));
    std::printf("shadow: liquid callback calls %ld (transparent), %ld (opaque)\n",
                transparent_calls, opaque_calls);
}

TEST_F(EmbreeSceneTest, ParallelQueriesMatchSerial) {
    constexpr int ray_count = 200000;
    std::mt19937_64 random(12345);
    std::uniform_real_distribution<double> position(-8.0, 8.0), height(0.01, 6.0),
        component(-1.0, 1.0);
    std::vector<SceneRay> rays(ray_count);
    for (SceneRay& r : rays) {
        r.origin = {position(random), height(random), position(random)};
        // Aim a third of the rays at the liquid box so the callback runs often.
        if (random() % 3 == 0) {
            const glm::dvec3 target{-2.0 + 2.0 * (component(random) + 1.0) / 2.0,
                                    2.0 * (component(random) + 1.0) / 2.0,
                                    -2.0 + 2.0 * (component(random) + 1.0) / 2.0};
            r.direction = target - r.origin;
        } else {
            r.direction = {component(random), component(random), component(random)};
        }
    }
    struct Answer {
        Hit hit;
        bool shadow_transparent, shadow_opaque;
    };
    auto answer = [this](const SceneRay& r) {
        return Answer{scene_.intersect(r), scene_.occluded(r, 4.0, LiquidShadow::transparent),
                      scene_.occluded(r, 4.0, LiquidShadow::opaque)};
    };
    std::vector<Answer> serial(ray_count), parallel(ray_count);
    for (int i = 0; i < ray_count; ++i) serial[i] = answer(rays[i]);
    const long serial_calls = calls_;
    tbb::parallel_for(0, ray_count, [&](int i) { parallel[i] = answer(rays[i]); });
    const long parallel_calls = calls_ - serial_calls;

    long counts[4] = {}, shadowed_transparent = 0, shadowed_opaque = 0, inside = 0;
    int mismatches = 0;
    for (int i = 0; i < ray_count; ++i) {
        const Answer& a = serial[i];
        const Answer& b = parallel[i];
        const bool same =
            a.hit.kind == b.hit.kind && a.hit.t == b.hit.t && a.hit.position == b.hit.position &&
            a.hit.normal == b.hit.normal && a.hit.box_id == b.hit.box_id &&
            a.hit.starts_inside == b.hit.starts_inside &&
            a.shadow_transparent == b.shadow_transparent && a.shadow_opaque == b.shadow_opaque;
        mismatches += !same;
        ++counts[static_cast<int>(a.hit.kind)];
        shadowed_transparent += a.shadow_transparent;
        shadowed_opaque += a.shadow_opaque;
        inside += a.hit.starts_inside;
        // The opaque liquid can only add shadows.
        if (a.shadow_transparent) {
            EXPECT_TRUE(a.shadow_opaque);
        }
        if (a.hit.kind == HitKind::floor || a.hit.kind == HitKind::box) {
            EXPECT_LT(glm::dot(a.hit.normal, rays[i].direction), 0.0);
        }
    }
    std::printf(
        "parallel: %d rays, mismatches %d (bound 0); hits none %ld, floor %ld, box %ld, liquid "
        "%ld (%ld from inside); shadowed within t 4: %ld transparent, %ld opaque; callback calls "
        "%ld serial, %ld parallel\n",
        ray_count, mismatches, counts[0], counts[1], counts[2], counts[3], inside,
        shadowed_transparent, shadowed_opaque, serial_calls, parallel_calls);
    EXPECT_EQ(mismatches, 0);
    EXPECT_EQ(serial_calls, parallel_calls);
    EXPECT_GT(counts[1], 0);
    EXPECT_GT(counts[2], 0);
    EXPECT_GT(counts[3], 0);
}

TEST(EmbreeSceneGeometry, FromRenderSettings) {
    RenderSettings settings;
    settings.chessboard.origin = {-4.0, -0.5, -6.0};
    settings.chessboard.extent = {20.0, 24.0};
    settings.boxes = {Box{{0.0, -0.5, 0.0}, {1.0, 1.0, 1.0}, glm::dvec3(0.3)},
                      Box{{2.0, -0.5, 2.0}, {3.0, 3.0, 3.0}, glm::dvec3(0.7)}};
    settings.volume.cells = {8, 4, 6};
    settings.volume.origin = {1.0, 0.0, 2.0};
    settings.volume.cell_size = 0.5;
    const SceneGeometry geometry = scene_geometry(settings);
    ASSERT_TRUE(geometry.floor);
    EXPECT_EQ(geometry.floor->height, -0.5);
    EXPECT_EQ(geometry.floor->min, glm::dvec2(-4.0, -6.0));
    EXPECT_EQ(geometry.floor->max, glm::dvec2(16.0, 18.0));
    ASSERT_EQ(geometry.boxes.size(), 2u);
    EXPECT_EQ(geometry.boxes[1].id, 1);
    EXPECT_EQ(geometry.boxes[1].color_index, 1);
    EXPECT_EQ(geometry.boxes[1].max, glm::dvec3(3.0));
    ASSERT_TRUE(geometry.liquid_box);
    EXPECT_EQ(geometry.liquid_box->first, glm::dvec3(1.0, 0.0, 2.0));
    EXPECT_EQ(geometry.liquid_box->second, glm::dvec3(5.0, 2.0, 5.0));

    // A scene without liquid builds from it too, and a liquid box needs a callback.
    const EmbreeDevice device;
    SceneGeometry dry = geometry;
    dry.liquid_box.reset();
    const EmbreeScene scene(device, dry);
    EXPECT_EQ(scene.intersect(SceneRay{{10.0, 5.0, 10.0}, {0.0, -1.0, 0.0}}).t, 5.5);
    EXPECT_THROW(EmbreeScene(device, geometry), std::invalid_argument);
    SceneGeometry flat = dry;
    flat.boxes[0].max.y = flat.boxes[0].min.y;
    EXPECT_THROW(EmbreeScene(device, flat), std::invalid_argument);
}

TEST(EmbreeSceneGeometry, EmptyScene) {
    const EmbreeDevice device;
    const EmbreeScene scene(device, SceneGeometry{});
    EXPECT_FALSE(scene.intersect(SceneRay{}).hit());
    EXPECT_FALSE(scene.occluded(SceneRay{}, 1e30));
}

}  // namespace
}  // namespace lbmtrace
