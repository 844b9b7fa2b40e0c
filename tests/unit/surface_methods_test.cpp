// The baselines' surfaces (cast, mesh) against the exact tracer on a liquid sphere: camera rays
// hit the same pixels but for a few at the silhouette, their hit points approach the exact ones
// as the step shrinks or the mesh is refined, rays from inside find the exit, an empty volume
// gives an empty mesh that nothing hits, and a Tracer of each method renders the sphere close to
// the exact frame with the same shading code.
#include "reference/render/surface_methods.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include "common/camera.h"
#include "common/scene.h"
#include "reference/render/tracer.h"
#include "tests/support/fill_fields.h"

namespace lbmtrace::render {
namespace {

constexpr int n = 32;
const glm::dvec3 centre(16.0);
constexpr double radius = 10.0;

RenderSettings sphere_settings() {
    Scene scene;
    scene.name = "sphere";
    scene.file = "sphere.json";
    scene.cells = glm::ivec3(n);
    scene.render = {{"camera", {{"width", 64}, {"height", 64}}}};
    return parse_render_settings(scene);
}

struct Agreement {
    int exact_hits = 0;
    int disagree = 0;  ///< pixels where one side hits and the other does not
    /// Between hit points where both hit, along the exact normal (a grazing ray stretches the
    /// distance along itself without the surfaces being further apart), cells.
    double max_distance = 0.0;
    double max_angle = 0.0;  ///< between normals where both hit, degrees
};

Agreement compare_camera_rays(const LiquidSurface& method, const LiquidSurface& exact,
                              const RenderSettings& settings) {
    const Camera camera(settings.camera);
    Agreement a;
    for (int y = 0; y < camera.height(); ++y) {
        for (int x = 0; x < camera.width(); ++x) {
            const Ray ray = camera.primary_ray(x, y, 0);
            const auto e = exact.intersect(ray.origin, ray.direction, 0.0, 1e30);
            const auto m = method.intersect(ray.origin, ray.direction, 0.0, 1e30);
            a.exact_hits += e.has_value();
            if (e.has_value() != m.has_value()) {
                ++a.disagree;
                continue;
            }
            if (!e) continue;
            const glm::dvec3 pe = ray.origin + e->t * ray.direction;
            const glm::dvec3 pm = ray.origin + m->t * ray.direction;
            a.max_distance = std::max(
                a.max_distance, std::abs(glm::dot(pe - pm, e->normal)) / settings.volume.cell_size);
            const double c = std::clamp(glm::dot(e->normal, m->normal), -1.0, 1.0);
            a.max_angle = std::max(a.max_angle, std::acos(c) * 180.0 / 3.141592653589793);
        }
    }
    return a;
}

class SurfaceMethods : public ::testing::Test {
  protected:
    RenderSettings settings = sphere_settings();
    LiquidVolumeIntersector<double> exact{
        test::sphere_fill_volume<double>(glm::ivec3(n), centre, radius), settings.volume, 0.5,
        NormalMode::smooth};
    EmbreeDevice device;
};

TEST_F(SurfaceMethods, CastApproachesTheExactHitsAsTheStepShrinks) {
    double previous = 1e9;
    for (const double step : {1.0, 0.25, 1.0 / 16}) {
        CastSettings<double> cast;
        cast.step = step;
        cast.bisection_steps = 4;
        const CastSurface<double> surface(exact, cast);
        const Agreement a = compare_camera_rays(surface, exact, settings);
        // Its normals are central differences (step 1/2), not the exact gradient: printed, not
        // bounded.
        std::printf(
            "cast step %.4f, 4 bisections: %d of %d exact hits disagree (bound 2), max "
            "hit distance %.2e cells, max normal angle %.2f deg\n",
            step, a.disagree, a.exact_hits, a.max_distance, a.max_angle);
        EXPECT_GT(a.exact_hits, 300);
        EXPECT_LE(a.disagree, 2);  // a smooth sphere: only silhouette rays can split
        EXPECT_LT(a.max_distance, previous);
        previous = a.max_distance;
    }
    EXPECT_LT(previous, 1e-3) << "bound: 1e-3 cells at step 1/16 with 4 bisections";
}

TEST_F(SurfaceMethods, MeshApproachesTheExactHitsWhenRefined) {
    double previous = 1e9, previous_angle = 1e9;
    for (const int refine : {1, 2, 4}) {
        const MeshSurface<double> surface(exact, device, refine, NormalMode::smooth);
        const Agreement a = compare_camera_rays(surface, exact, settings);
        std::printf(
            "mesh refine %d (%zu triangles, extraction %.1f ms, BVH %.1f ms): %d of %d "
            "exact hits disagree (bound 2), max hit distance %.2e cells, max normal "
            "angle %.2f deg\n",
            refine, surface.stats().triangles, surface.stats().extraction.extract_seconds * 1e3,
            surface.stats().bvh_seconds * 1e3, a.disagree, a.exact_hits, a.max_distance,
            a.max_angle);
        EXPECT_LE(a.disagree, 2);
        EXPECT_LT(a.max_distance, previous);
        EXPECT_LT(a.max_angle, previous_angle);
        previous = a.max_distance;
        previous_angle = a.max_angle;
    }
    // Flat triangles on the curved trilinear surface. The one-cell fill ramp bends that surface
    // sharply where cells saturate, so the gap falls more slowly than refine^-2 (measured
    // 0.058, 0.041, 0.013 cells).
    EXPECT_LT(previous, 0.02) << "bound: 0.02 cells at refine 4";
    EXPECT_LT(previous_angle, 1.0) << "bound: 1 degree at refine 4";
}

TEST_F(SurfaceMethods, RaysFromInsideFindTheExit) {
    CastSettings<double> cast;
    cast.step = 0.25;
    cast.bisection_steps = 8;
    const CastSurface<double> cast_surface(exact, cast);
    const MeshSurface<double> mesh_surface(exact, device, 2, NormalMode::smooth);
    const glm::dvec3 origin = settings.volume.origin + centre * settings.volume.cell_size;
    const glm::dvec3 direction = glm::normalize(glm::dvec3(0.3, 0.8, -0.5));
    const auto e = exact.intersect(origin, direction, 0.0, 1e30);
    ASSERT_TRUE(e && e->starts_inside);
    const LiquidSurface* surfaces[] = {&cast_surface, &mesh_surface};
    for (const LiquidSurface* surface : surfaces) {
        const auto hit = surface->intersect(origin, direction, 0.0, 1e30);
        ASSERT_TRUE(hit);
        EXPECT_TRUE(hit->starts_inside);
        EXPECT_NEAR(hit->t, e->t, 0.02 * settings.volume.cell_size);
        EXPECT_GT(glm::dot(hit->normal, direction), 0.9) << "the outward normal at the exit";
        EXPECT_TRUE(surface->contains(origin));
    }
}

TEST_F(SurfaceMethods, AnEmptyVolumeGivesAMeshNothingHits) {
    const LiquidVolumeIntersector<double> empty(
        Volume<double>(glm::ivec3(8)),
        [] {
            VolumePlacement p;
            p.cells = glm::ivec3(8);
            return p;
        }(),
        0.5, NormalMode::smooth);
    const MeshSurface<double> surface(empty, device, 1, NormalMode::smooth);
    EXPECT_TRUE(surface.mesh().empty());
    EXPECT_FALSE(surface.intersect(glm::dvec3(-1, 4, 4), glm::dvec3(1, 0, 0), 0.0, 1e30));
}

TEST_F(SurfaceMethods, EveryMethodRendersTheSphereCloseToTheExactFrame) {
    const auto frame = [&](SurfaceMethod method) {
        RenderSettings s = settings;
        s.tracer.method = method;
        s.tracer.cast_step = 0.125;
        s.tracer.cast_bisection = 4;
        s.tracer.mesh_refine = 2;
        s.tracer.normals = NormalMode::smooth;
        const Tracer<double> tracer(
            s, test::sphere_fill_volume<double>(glm::ivec3(n), centre, radius));
        EXPECT_EQ(tracer.surface_stats().method, method);
        if (method == SurfaceMethod::mesh) {
            EXPECT_GT(tracer.surface_stats().mesh.triangles, 0u);
        }
        return tracer.render();
    };
    const Image exact_frame = frame(SurfaceMethod::trace);
    for (const SurfaceMethod method : {SurfaceMethod::cast, SurfaceMethod::mesh}) {
        const Image image = frame(method);
        double sum = 0.0;
        for (std::size_t i = 0; i < image.pixels.size(); ++i) {
            const double d = double(image.pixels[i]) - double(exact_frame.pixels[i]);
            sum += d * d;
        }
        const double rmse = std::sqrt(sum / double(image.pixels.size()));
        // Silhouettes agree (the same pixels see liquid); what differs is where the surface and
        // its normal are, the cast's central-difference normals most.
        std::printf("%s against trace, 64x64 sphere: RMSE %.4f (bound 0.15)\n",
                    surface_method_name(method), rmse);
        EXPECT_GT(rmse, 0.0) << "a different surface changes something";
        EXPECT_LT(rmse, 0.15);
    }
}

}  // namespace
}  // namespace lbmtrace::render
