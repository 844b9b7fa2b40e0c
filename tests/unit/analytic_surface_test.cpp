// The analytic method's surface (reference/render/analytic_surface.h): exact hits and normals of
// single shapes against closed forms, the union's inner boundaries and the gas's holes, the
// domain's clip, and, over random rays through random unions, that the liquid's membership
// between consecutive hits is what contains() says.
#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "reference/render/analytic_surface.h"

namespace lbmtrace::render {
namespace {

Shape sphere(glm::dvec3 c, double r) {
    Shape s;
    s.kind = Shape::Kind::sphere;
    s.center = c;
    s.radius = r;
    return s;
}

Shape box(glm::dvec3 lo, glm::dvec3 hi) {
    Shape s;
    s.kind = Shape::Kind::box;
    s.min = lo;
    s.max = hi;
    return s;
}

VolumePlacement domain(int n, double cell_size = 1.0, glm::dvec3 origin = glm::dvec3(0.0)) {
    VolumePlacement p;
    p.cells = glm::ivec3(n);
    p.cell_size = cell_size;
    p.origin = origin;
    return p;
}

constexpr double inf = 1e300;

TEST(AnalyticSurface, SphereHitAndNormalAreTheClosedForm) {
    const AnalyticSurface s({sphere({16, 16, 16}, 10)}, {}, {}, domain(32));
    const auto hit = s.intersect_cells({16, 16, -5}, {0, 0, 1}, 0, inf);
    ASSERT_TRUE(hit);
    EXPECT_DOUBLE_EQ(hit->t, 11.0);  // z = 6
    EXPECT_FALSE(hit->starts_inside);
    EXPECT_NEAR(glm::length(hit->normal - glm::dvec3(0, 0, -1)), 0.0, 1e-15);
    // A ray from inside leaves at the far side with the outward normal.
    const auto out = s.intersect_cells({16, 16, 16}, {0.6, 0.8, 0}, 0, inf);
    ASSERT_TRUE(out);
    EXPECT_NEAR(out->t, 10.0, 1e-12);
    EXPECT_TRUE(out->starts_inside);
    EXPECT_NEAR(glm::length(out->normal - glm::dvec3(0.6, 0.8, 0)), 0.0, 1e-12);
    // An oblique chord: |o + t d - c| = r at the hit, the normal its radial direction.
    const glm::dvec3 o(1, 3, 2), d = glm::normalize(glm::dvec3(1, 0.9, 1.1));
    const auto chord = s.intersect_cells(o, d, 0, inf);
    ASSERT_TRUE(chord);
    const glm::dvec3 p = o + chord->t * d;
    std::printf("oblique chord: |p - c| - r = %.3g (double rounding)\n",
                glm::length(p - glm::dvec3(16)) - 10);
    EXPECT_NEAR(glm::length(p - glm::dvec3(16)), 10.0, 1e-12);
    EXPECT_NEAR(glm::length(chord->normal - (p - glm::dvec3(16)) / 10.0), 0.0, 1e-12);
    // t_far before the sphere, and a miss.
    EXPECT_FALSE(s.intersect_cells({16, 16, -5}, {0, 0, 1}, 0, 10.9));
    EXPECT_FALSE(s.intersect_cells({16, 27, -5}, {0, 0, 1}, 0, inf));
}

TEST(AnalyticSurface, WorldRaysMapThroughThePlacement) {
    const VolumePlacement p = domain(32, 0.25, {-4, 0, -4});
    const AnalyticSurface s({sphere({16, 16, 16}, 10)}, {}, {}, p);
    // The sphere's world centre (0, 4, 0), world radius 2.5.
    const auto hit = s.intersect({0, 4, -10}, {0, 0, 1}, 0, inf);
    ASSERT_TRUE(hit);
    EXPECT_NEAR(hit->t, 7.5, 1e-12);
    EXPECT_TRUE(s.contains({0, 4, 0}));
    EXPECT_FALSE(s.contains({0, 4, 2.6}));
}

TEST(AnalyticSurface, BoxFacesAndHalfSphereCut) {
    const AnalyticSurface b({box({4, 4, 4}, {8, 6, 10})}, {}, {}, domain(16));
    const auto top = b.intersect_cells({5, 12, 5}, {0, -1, 0}, 0, inf);
    ASSERT_TRUE(top);
    EXPECT_DOUBLE_EQ(top->t, 6.0);
    EXPECT_EQ(top->normal, glm::dvec3(0, 1, 0));
    const auto side = b.intersect_cells({6, 5, 6}, {1, 0, 0}, 0, inf);
    ASSERT_TRUE(side);
    EXPECT_TRUE(side->starts_inside);
    EXPECT_DOUBLE_EQ(side->t, 2.0);
    EXPECT_EQ(side->normal, glm::dvec3(1, 0, 0));

    Shape half;
    half.kind = Shape::Kind::half_sphere;
    half.center = {8, 4, 8};
    half.radius = 3;
    half.axis = 1;
    half.axis_sign = 1;  // the dome above y = 4
    const AnalyticSurface h({half}, {}, {}, domain(16));
    const auto cut = h.intersect_cells({8, 1, 8}, {0, 1, 0}, 0, inf);  // from below: the flat cut
    ASSERT_TRUE(cut);
    EXPECT_DOUBLE_EQ(cut->t, 3.0);
    EXPECT_EQ(cut->normal, glm::dvec3(0, -1, 0));
    const auto dome = h.intersect_cells({8, 12, 8}, {0, -1, 0}, 0, inf);
    ASSERT_TRUE(dome);
    EXPECT_NEAR(dome->t, 5.0, 1e-12);
    EXPECT_NEAR(glm::length(dome->normal - glm::dvec3(0, 1, 0)), 0.0, 1e-12);
    EXPECT_FALSE(h.intersect_cells({8, 1, 8}, {1, 0, 0}, 0, inf));  // below the cut
}

TEST(AnalyticSurface, UnionHasNoInnerBoundaryAndGasMakesHoles) {
    // Two overlapping spheres: a ray along their axis enters once and leaves once.
    const AnalyticSurface pair({sphere({12, 16, 16}, 5), sphere({18, 16, 16}, 5)}, {}, {},
                               domain(32));
    const auto in = pair.intersect_cells({0, 16, 16}, {1, 0, 0}, 0, inf);
    ASSERT_TRUE(in);
    EXPECT_DOUBLE_EQ(in->t, 7.0);
    const auto out = pair.intersect_cells({0, 16, 16}, {1, 0, 0}, in->t + 1e-9, inf);
    ASSERT_TRUE(out);
    EXPECT_TRUE(out->starts_inside);
    EXPECT_DOUBLE_EQ(out->t, 23.0);
    EXPECT_EQ(out->normal, glm::dvec3(1, 0, 0));
    // A bubble in a pool: from the liquid the ray meets the bubble, the normal pointing into it.
    const AnalyticSurface pool({box({0, 0, 0}, {32, 20, 32})}, {sphere({16, 10, 16}, 4)}, {},
                               domain(32));
    const auto bubble = pool.intersect_cells({16, 10, 2}, {0, 0, 1}, 0, inf);
    ASSERT_TRUE(bubble);
    EXPECT_TRUE(bubble->starts_inside);
    EXPECT_DOUBLE_EQ(bubble->t, 10.0);
    EXPECT_EQ(bubble->normal, glm::dvec3(0, 0, 1));  // outward from the liquid, into the gas
    const auto back = pool.intersect_cells({16, 10, 16}, {0, 0, 1}, 0, inf);
    ASSERT_TRUE(back);
    EXPECT_FALSE(back->starts_inside);
    EXPECT_DOUBLE_EQ(back->t, 4.0);
    EXPECT_EQ(back->normal, glm::dvec3(0, 0, -1));
    EXPECT_FALSE(pool.contains_cells({16, 10, 16}));
    EXPECT_TRUE(pool.contains_cells({16, 10, 2}));
}

TEST(AnalyticSurface, TheDomainClipsShapesThatLeaveIt) {
    const AnalyticSurface s({box({-10, -10, -10}, {10, 4, 40})}, {}, {}, domain(16));
    // Along z the box goes on beyond the domain: the liquid ends at z = 16.
    const auto end = s.intersect_cells({2, 2, 2}, {0, 0, 1}, 0, inf);
    ASSERT_TRUE(end);
    EXPECT_TRUE(end->starts_inside);
    EXPECT_DOUBLE_EQ(end->t, 14.0);
    EXPECT_EQ(end->normal, glm::dvec3(0, 0, 1));
    EXPECT_FALSE(s.contains_cells({2, 2, 17}));
}

TEST(AnalyticSurface, MembershipBetweenHitsIsWhatContainsSays) {
    std::mt19937_64 rng(2026);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    int checked = 0, wrong = 0;
    for (int scene = 0; scene < 40; ++scene) {
        std::vector<Shape> liquid, gas;
        for (int i = 0; i < 4; ++i) {
            const glm::dvec3 c(4 + 24 * u(rng), 4 + 24 * u(rng), 4 + 24 * u(rng));
            if (i == 3)
                liquid.push_back(box(c - 6 * u(rng), c + 6 * u(rng)));
            else
                liquid.push_back(sphere(c, 2 + 6 * u(rng)));
        }
        gas.push_back(sphere(liquid[0].center, liquid[0].radius * 0.5));
        const AnalyticSurface s(liquid, gas, {}, domain(32));
        for (int ray = 0; ray < 500; ++ray) {
            const glm::dvec3 o(32 * u(rng), 32 * u(rng), 32 * u(rng));
            const glm::dvec3 d =
                glm::normalize(glm::dvec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5));
            double t = 0;
            bool inside = s.contains_cells(o);
            for (int k = 0; k < 64; ++k) {
                const auto hit = s.intersect_cells(o, d, t, 100.0);
                if (!hit) break;
                ++checked;
                if (hit->starts_inside != inside) ++wrong;
                // Half-way to the hit, the point is on the start's side.
                if (s.contains_cells(o + 0.5 * (t + hit->t) * d) != hit->starts_inside) ++wrong;
                // The normal faces against the ray on entry, along it on exit.
                if ((glm::dot(hit->normal, d) > 0) != hit->starts_inside) ++wrong;
                inside = !hit->starts_inside;
                t = hit->t;
            }
        }
    }
    std::printf("%d hits checked, %d disagree with contains() or the normal's side (bound 0)\n",
                checked, wrong);
    EXPECT_GT(checked, 5000);
    EXPECT_EQ(wrong, 0);
}

TEST(AnalyticSurface, RefusesScenesItCannotRender) {
    EXPECT_THROW(AnalyticSurface({}, {}, {}, domain(8)), std::invalid_argument);
    EXPECT_THROW(
        AnalyticSurface({sphere({4, 4, 4}, 2)}, {}, {box({0, 0, 0}, {1, 1, 1})}, domain(8)),
        std::invalid_argument);
}

}  // namespace
}  // namespace lbmtrace::render
