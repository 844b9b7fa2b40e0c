// The view-space method (`render --backend gl --method viewspace`, gpu/gl/shaders/trace/
// viewspace.glsl): the paper's 2.5D approximation has no reference counterpart, and on a scene
// with more than two interfaces along a path it is not gated against trace (its error there is
// measured by `bench render --backend gl` and the report). What it does claim is checked:
// - its layers: every pixel's front and back t and normals against the reference's exact
//   intersector (float) on the same camera ray, built as the shader defines them (the first hit
//   forward; the first hit of the reversed ray from the liquid box's far side, or from 2 offsets
//   before the floor);
// - on the refracting sphere, where the two layers are all the interfaces a camera ray meets,
//   the frame against the reference's trace at depth 3: the camera ray (1), the ray in the
//   liquid (2) and the exit ray (3), whose internal reflection comes back black at level 4, as
//   the method drops it. What is left is the screen-space march's pixel quantisation;
// - where no liquid lies in front of the opaque scene, its pixels are the GL trace frame's bit
//   for bit (the same shading of the same rays).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "common/camera.h"
#include "common/image_compare.h"
#include "gpu/gl/gl_renderer.h"
#include "reference/render/liquid_intersector.h"
#include "reference/render/tracer.h"
#include "tests/crossval/gpu_render_checks.h"

namespace lbmtrace {
namespace {

/// A golden step's trace-frame settings for the view-space method: one sample, no caustics.
test::GoldenStep viewspace_step(const std::string& scene, int step) {
    test::GoldenStep g = test::golden_step(scene, step);
    g.settings.camera.samples_per_pixel = 1;
    g.settings.caustics.enabled = false;
    g.settings.tracer.method = SurfaceMethod::viewspace;
    return g;
}

/// The layers as the shader defines them, from the reference's intersector in float.
struct Layers {
    std::optional<LiquidHit> front;
    double back_t = -1;
    glm::dvec3 back_normal{0};
};

Layers reference_layers(const render::LiquidVolumeIntersector<float>& liquid,
                        const RenderSettings& s, const Ray& ray) {
    Layers out;
    const glm::dvec3 o = ray.origin, d = ray.direction;
    const double floor_t =
        d.y != 0 ? (s.chessboard.origin.y - o.y) / d.y : std::numeric_limits<double>::infinity();
    const double t_far = floor_t >= 0 ? floor_t : std::numeric_limits<double>::infinity();
    // The box range (padded by 1e-4 cells, as the shader pads it).
    const double pad = 1e-4 * s.volume.cell_size;
    const glm::dvec3 lo = s.volume.box_min() - pad, hi = s.volume.box_max() + pad;
    double t0 = 0, t1 = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
        if (d[a] == 0) continue;
        const double ta = (lo[a] - o[a]) / d[a], tb = (hi[a] - o[a]) / d[a];
        t0 = std::max(t0, std::min(ta, tb));
        t1 = std::min(t1, std::max(ta, tb));
    }
    if (!(t0 < t1)) return out;
    out.front = liquid.intersect(o, d, 0.0, t_far);
    if (!out.front) return out;
    const double offset = tracer_offset_cells * s.volume.cell_size;
    const double t_start = t_far < t1 ? std::max(out.front->t, t_far - 2 * offset) : t1;
    const glm::dvec3 start = o + t_start * d;
    out.back_t = t_far;
    if (t_start < t1 && liquid.contains(start)) return out;  // the back layer is the floor
    out.back_t = out.front->t;
    out.back_normal = -out.front->normal;
    if (const auto back = liquid.intersect(start, -d, 0.0, t_start - out.front->t)) {
        out.back_t = t_start - back->t;
        out.back_normal = back->normal;
    }
    return out;
}

double angle_degrees(const glm::dvec3& a, const glm::dvec3& b) {
    return std::acos(std::clamp(glm::dot(glm::normalize(a), glm::normalize(b)), -1.0, 1.0)) *
           180.0 / M_PI;
}

class ViewspaceLayersOnGl : public ::testing::TestWithParam<std::pair<std::string, int>> {};

TEST_P(ViewspaceLayersOnGl, AreTheReferenceIntersectorsHits) {
    const auto [name, step] = GetParam();
    const test::GoldenStep g = viewspace_step(name, step);
    ASSERT_TRUE(g.settings.boxes.empty()) << "the reference layers here know the floor only";
    gpu::GlRenderer gl(g.settings, g.volume.values());
    gl.render();
    const std::vector<float> layers = gl.viewspace_layers();
    const render::LiquidVolumeIntersector<float> liquid(
        render::Volume<float>(g.volume), g.settings.volume, float(g.settings.tracer.iso),
        g.settings.tracer.normals);
    const Camera camera(g.settings.camera);
    // t to the ray logs' 1e-4 cells (both find each root to 1e-6 cells in float); normals to
    // 0.01 degrees (float rounding of a gradient, 1e-6 relative, is 6e-5 degrees: 100x margin).
    const double t_bound = 1e-4 * g.settings.volume.cell_size, angle_bound = 0.01;
    // Where the two float walks disagree about a grazing ray, one finds a root the other misses:
    // at most 0.1% of the frame's pixels (the ray logs' silhouette allowance).
    const std::int64_t pixels = std::int64_t(camera.width()) * camera.height();
    const std::int64_t presence_bound = pixels / 1000;
    std::int64_t with_liquid = 0, presence_differs = 0, t_over = 0, normal_over = 0;
    double worst_t = 0, worst_angle = 0;
    for (int py = 0; py < camera.height(); ++py)
        for (int px = 0; px < camera.width(); ++px) {
            const float* l = &layers[8 * (std::size_t(px) + std::size_t(camera.width()) * py)];
            const Layers ref = reference_layers(liquid, g.settings, camera.primary_ray(px, py, 0));
            if ((l[0] >= 0) != ref.front.has_value()) {
                ++presence_differs;
                continue;
            }
            if (!ref.front) continue;
            ++with_liquid;
            const double dt = std::max(std::abs(l[0] - ref.front->t), std::abs(l[4] - ref.back_t));
            const glm::dvec3 back_normal(l[5], l[6], l[7]);
            const bool floor_back = back_normal == glm::dvec3(0.0);
            const double angle =
                std::max(angle_degrees(glm::dvec3(l[1], l[2], l[3]), ref.front->normal),
                         floor_back || ref.back_normal == glm::dvec3(0.0)
                             ? (floor_back == (ref.back_normal == glm::dvec3(0.0)) ? 0.0 : 180.0)
                             : angle_degrees(back_normal, ref.back_normal));
            worst_t = std::max(worst_t, dt);
            worst_angle = std::max(worst_angle, angle);
            t_over += dt > t_bound;
            normal_over += angle > angle_bound;
        }
    std::printf(
        "%s step %d: %lld pixels with liquid; front/back t worst %.3g (bound %.3g), normals "
        "worst %.3g degrees (bound %.3g); over the bounds: t %lld, normals %lld (allowed %lld "
        "with the presence differences); presence differs in %lld pixels (bound %lld)\n",
        name.c_str(), step, (long long)with_liquid, worst_t, t_bound, worst_angle, angle_bound,
        (long long)t_over, (long long)normal_over, (long long)presence_bound,
        (long long)presence_differs, (long long)presence_bound);
    EXPECT_GT(with_liquid, pixels / 20) << "the liquid covers too little of the frame to check";
    EXPECT_LE(presence_differs, presence_bound);
    EXPECT_LE(t_over + normal_over + presence_differs, presence_bound);
}

INSTANTIATE_TEST_SUITE_P(GoldenVolumes, ViewspaceLayersOnGl,
                         ::testing::Values(std::pair<std::string, int>{"sphere", 0},
                                           std::pair<std::string, int>{"drop_splash", 700}),
                         test::golden_step_name);

TEST(ViewspaceOnGl, SphereFrameIsTheTwoInterfaceTrace) {
    const test::GoldenStep g = viewspace_step("sphere", 0);
    gpu::GlRenderer gl(g.settings, g.volume.values());
    const Image viewspace = gl.render();
    RenderSettings two = g.settings;
    two.tracer.method = SurfaceMethod::trace;
    two.tracer.max_depth = 3;
    const render::Tracer<float> reference(two, render::Volume<float>(g.volume));
    const Image trace = reference.render();
    const ImageComparison c = compare_images(trace, viewspace, {}, "trace depth 3", "viewspace");
    // Measured on llvmpipe: RMSE 0.035, 0.71% of pixels over 0.05, all on the sphere where the
    // march's exit pixel (the back normal) is off by one near an edge of the board's squares
    // seen through it. Bounds 1.4x those. Tried: exit rays left unbent give RMSE 0.093 (6.2%
    // over), rays that leave where they entered 0.082 (4.1%).
    const double rmse_bound = 0.05, visible_bound = 0.01;
    std::printf(
        "sphere: viewspace against trace at depth 3: RMSE %.4g (bound %.3g), %.3g%% of "
        "pixels over 0.05 (bound %.3g%%)\n",
        c.rms_error, rmse_bound, 100 * c.visible_fraction, 100 * visible_bound);
    EXPECT_LE(c.rms_error, rmse_bound);
    EXPECT_LE(c.visible_fraction, visible_bound);
}

class ViewspaceFootprintOnGl : public ::testing::TestWithParam<std::pair<std::string, int>> {};

TEST_P(ViewspaceFootprintOnGl, OutsideTheLiquidIsTheTraceFrameBitForBit) {
    const auto [name, step] = GetParam();
    const test::GoldenStep g = viewspace_step(name, step);
    gpu::GlRenderer gl(g.settings, g.volume.values());
    const Image viewspace = gl.render();
    const std::vector<float> layers = gl.viewspace_layers();
    RenderSettings trace_settings = g.settings;
    trace_settings.tracer.method = SurfaceMethod::trace;
    const Image trace = gpu::GlRenderer(trace_settings, g.volume.values()).render();
    std::int64_t dry = 0, differs = 0;
    for (std::size_t p = 0; p < std::size_t(viewspace.width) * viewspace.height; ++p) {
        if (layers[8 * p] >= 0) continue;
        ++dry;
        differs +=
            std::memcmp(&viewspace.pixels[3 * p], &trace.pixels[3 * p], 3 * sizeof(float)) != 0;
    }
    std::printf(
        "%s step %d: %lld pixels with no liquid in front, %lld differ from the GL trace "
        "frame (bound 0)\n",
        name.c_str(), step, (long long)dry, (long long)differs);
    EXPECT_GT(dry, 0);
    EXPECT_EQ(differs, 0);
}

INSTANTIATE_TEST_SUITE_P(GoldenVolumes, ViewspaceFootprintOnGl,
                         ::testing::Values(std::pair<std::string, int>{"sphere", 0},
                                           std::pair<std::string, int>{"drop_splash", 700}),
                         test::golden_step_name);

}  // namespace
}  // namespace lbmtrace
