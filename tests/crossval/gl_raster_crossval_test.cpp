// The mesh method's first hits by the raster pipeline (gpu/gl/shaders/raster/first_hits.*, the
// default for one sample per pixel): the GL port draws its marching-cubes mesh with a depth test,
// and the frame pass re-intersects the drawn triangle exactly (trace/mesh_intersect.glsl). What
// the raster claims is checked, on the golden volumes' mesh frames:
// - the drawn triangle of a pixel lies on its camera ray and is the reference mesh's first hit
//   (marching cubes + Embree): the same t; a triangle drawn where the reference's ray
//   meets none, or none drawn where it meets one, is counted;
// - the frame equals the one whose camera rays walk the dual cells (LBMTRACE_GL_FIRST_HITS=
//   traced), pixel by pixel.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "common/camera.h"
#include "common/errors.h"
#include "common/scoped_environment.h"
#include "gpu/gl/gl_renderer.h"
#include "gpu/trace_host.h"
#include "reference/render/embree_adapter.h"
#include "reference/render/liquid_intersector.h"
#include "reference/render/surface_methods.h"
#include "tests/crossval/gpu_render_checks.h"
#include "tools/lbmtrace/golden_frames.h"

namespace lbmtrace {
namespace {

/// The golden step's mesh-frame settings (refine 1, one sample).
test::GoldenStep mesh_step(const std::string& scene, int step) {
    test::GoldenStep g = test::golden_step(scene, step);
    for (const cli::FrameKind& kind : cli::frame_kinds())
        if (kind.method == SurfaceMethod::mesh)
            g.settings = cli::golden_frame_settings(g.scene, kind);
    return g;
}

/// Moller-Trumbore in double: the t at which the ray (cells) meets triangle `k` of `triangles`
/// (gpu::mesh_triangle_floats each, positions first), barycentrics allowed `margin` outside;
/// nullopt if it misses.
std::optional<double> triangle_t(const std::vector<float>& triangles, std::int32_t k,
                                 const glm::dvec3& o, const glm::dvec3& d, double margin) {
    const float* v = &triangles[gpu::mesh_triangle_floats * std::size_t(k)];
    const glm::dvec3 p0(v[0], v[1], v[2]), p1(v[3], v[4], v[5]), p2(v[6], v[7], v[8]);
    const glm::dvec3 e1 = p1 - p0, e2 = p2 - p0, pv = glm::cross(d, e2);
    const double det = glm::dot(e1, pv);
    if (det == 0) return std::nullopt;
    const glm::dvec3 tv = o - p0, qv = glm::cross(tv, e1);
    const double u = glm::dot(tv, pv) / det, w = glm::dot(d, qv) / det;
    if (u < -margin || w < -margin || u + w > 1 + margin) return std::nullopt;
    return glm::dot(e2, qv) / det;
}

class RasterFirstHitsOnGl : public ::testing::TestWithParam<std::pair<std::string, int>> {};

TEST_P(RasterFirstHitsOnGl, DrawTheReferenceMeshsFirstHitsAndLeaveTheFrameAsTraced) {
    const auto [name, step] = GetParam();
    const test::GoldenStep g = mesh_step(name, step);
    const RenderSettings& s = g.settings;
    ASSERT_EQ(s.tracer.method, SurfaceMethod::mesh);
    ASSERT_EQ(s.camera.samples_per_pixel, 1);
    gpu::GlRenderer gl(s, g.volume.values());
    ASSERT_EQ(gl.first_hits(), "raster");
    const Image drawn_frame = gl.render();
    const std::vector<std::int32_t> ids = gl.drawn_triangles();
    const std::vector<float> triangles = gl.mesh_triangles();

    const render::LiquidVolumeIntersector<float> exact(render::Volume<float>(g.volume), s.volume,
                                                       float(s.tracer.iso), s.tracer.normals);
    const EmbreeDevice device;
    const render::MeshSurface<float> mesh(exact, device, s.tracer.mesh_refine, s.tracer.normals);
    const Camera camera(s.camera);
    const double cell = s.volume.cell_size;
    // t to 1e-4 cells: the raster's triangle and the reference's are the same marching cubes
    // triangle (MeshOnGoldenVolumes: vertices equal), met by the same ray in double; 1e-4 cells
    // is the ray logs' bound. Coverage at a pixel centre is the ray's own test but for the
    // projection's float rounding, at the silhouette and on shared edges: at most 0.1% of the
    // pixels may differ in presence (the ray logs' silhouette allowance).
    const double t_bound = 1e-4;
    const std::int64_t pixels = std::int64_t(camera.width()) * camera.height();
    const std::int64_t presence_bound = pixels / 1000;
    std::int64_t drawn = 0, presence_differs = 0, off_ray = 0, t_over = 0;
    double worst_t = 0;
    for (int py = 0; py < camera.height(); ++py)
        for (int px = 0; px < camera.width(); ++px) {
            const std::int32_t id = ids[std::size_t(px) + std::size_t(camera.width()) * py];
            const Ray ray = camera.primary_ray(px, py, 0);
            const auto ref = mesh.intersect(ray.origin, ray.direction, 0.0,
                                            std::numeric_limits<double>::infinity());
            if ((id >= 0) != ref.has_value()) {
                ++presence_differs;
                continue;
            }
            if (id < 0) continue;
            ++drawn;
            const glm::dvec3 o = (ray.origin - s.volume.origin) / cell, d = ray.direction / cell;
            const auto t = triangle_t(triangles, id, o, d, 1e-6);
            if (!t) {
                ++off_ray;
                continue;
            }
            const double error = std::abs(*t - ref->t) / cell;
            worst_t = std::max(worst_t, error);
            t_over += error > t_bound;
        }
    std::printf(
        "%s step %d: %lld of %lld pixels drawn; presence differs in %lld (bound %lld), drawn "
        "triangle off the ray in %lld (bound %lld), t worst %.2e cells (bound %.0e), over it "
        "%lld\n",
        name.c_str(), step, (long long)drawn, (long long)pixels, (long long)presence_differs,
        (long long)presence_bound, (long long)off_ray, (long long)presence_bound, worst_t, t_bound,
        (long long)t_over);
    EXPECT_GT(drawn, pixels / 20) << "the mesh covers a twentieth of the frame at least";
    EXPECT_LE(presence_differs, presence_bound);
    EXPECT_LE(off_ray, presence_bound);
    EXPECT_EQ(t_over, 0);

    // The frame with every camera ray walked: the drawn triangle is re-intersected exactly, and
    // where the raster cannot decide the ray walks, so the frames are the same.
    const ScopedEnvironment traced("LBMTRACE_GL_FIRST_HITS", "traced");
    gpu::GlRenderer walked(s, g.volume.values());
    ASSERT_EQ(walked.first_hits(), "traced");
    const Image walked_frame = walked.render();
    std::int64_t differ = 0;
    for (std::size_t i = 0; i < walked_frame.pixels.size(); ++i)
        differ += drawn_frame.pixels[i] != walked_frame.pixels[i];
    std::printf("%s step %d: %lld of %zu values differ from the walked frame's (bound 0)\n",
                name.c_str(), step, (long long)differ, walked_frame.pixels.size());
    EXPECT_EQ(differ, 0);
}

INSTANTIATE_TEST_SUITE_P(GoldenMeshFrames, RasterFirstHitsOnGl,
                         ::testing::Values(std::make_pair(std::string("drop_splash"), 700),
                                           std::make_pair(std::string("sphere"), 0),
                                           std::make_pair(std::string("dam_break"), 600)),
                         test::golden_step_name);

TEST(RasterFirstHitsOnGl, AreRefusedAsAskedAndLeftOutWhereTheyCannotServe) {
    test::GoldenStep g = mesh_step("sphere", 0);
    {
        const ScopedEnvironment bad("LBMTRACE_GL_FIRST_HITS", "rasterised");
        EXPECT_THROW(gpu::GlRenderer(g.settings, g.volume.values()), InputError);
    }
    // Jittered samples are not pixel centres: walked.
    g.settings.camera.samples_per_pixel = 4;
    EXPECT_EQ(gpu::GlRenderer(g.settings, g.volume.values()).first_hits(), "traced");
    g.settings.camera.samples_per_pixel = 1;
    g.settings.tracer.method = SurfaceMethod::trace;
    EXPECT_EQ(gpu::GlRenderer(g.settings, g.volume.values()).first_hits(), "traced");
}

}  // namespace
}  // namespace lbmtrace
