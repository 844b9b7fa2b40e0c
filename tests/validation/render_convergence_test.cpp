// Trace on the sampled initial fill converges to the analytic method's frame (issue 13: the
// representation error): the golden sphere, its volume rescaled to 26, 51 and 102 cells (the
// sphere 16, 32 and 64 cells across; the world kept), first hits of every camera pixel against
// the `analytic` method's (the shapes themselves). Measured 2026-12-17 (64 x 64 pixels):
// - ramp 3, gradient normals: first-hit position error falls as h^2 (observed order 1.9-2.0),
//   the normal error as h (order 0.97-1.03);
// - ramp 5, smooth normals: the normal error falls as h^2 (observed order 1.9-2.0). The frame's
//   RMSE is printed, not gated: at 64 x 64 pixels it stops at 0.0085 from 51 cells on (a few
//   pixels whose refracted paths graze an edge decide it; at 256 x 256 the report sees it
//   fall to 0.002 at 205 cells).
// The bounds on the observed orders are the expected orders less 0.4 (a margin for the
// pixel-sampling noise of a 64 x 64 frame, whose hits change set as the surface moves).
// Also: the report's initial fill (cli::initial_fill_snapshot) is bitwise what
// `render --step 0` renders, and the resampling `bench render --scaling` uses keeps a linear
// fill and averages on halving.
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "common/image_compare.h"
#include "common/render_settings.h"
#include "common/scene.h"
#include "reference/render/tracer.h"
#include "tools/lbmtrace/render_input.h"

namespace lbmtrace::render {
namespace {

constexpr double degrees = 180.0 / std::numbers::pi;

Scene golden(const char* name) {
    return load_scene(std::string(LBMTRACE_SOURCE_DIR) + "/golden/" + name + "/scene.json");
}

struct Frame {
    Image image;
    std::vector<Hit> hits;
};

Frame render_frame(const RenderSettings& settings, std::optional<Volume<double>> volume) {
    const Tracer<double> tracer(settings, std::move(volume));
    Frame f;
    f.image = tracer.render();
    const Camera& camera = tracer.camera();
    for (int y = 0; y < camera.height(); ++y)
        for (int x = 0; x < camera.width(); ++x)
            f.hits.push_back(tracer.first_hit(camera.primary_ray(x, y, 0)));
    return f;
}

struct Errors {
    double position = 0, normal = 0, rmse = 0;
    int both = 0;
};

/// The sphere scene at `cells` with ramp `ramp`, traced with `normals`, against `truth`.
Errors trace_errors(const Scene& base, const RenderSettings& base_settings, int cells, double ramp,
                    NormalMode normals, const Frame& truth) {
    Scene scene = cells == base.cells.x ? base : rescale(base, cells);
    for (Shape& s : scene.liquid) s.ramp = ramp;
    RenderSettings settings = base_settings;
    settings.volume.cells = scene.cells;
    settings.volume.cell_size = base_settings.volume.cell_size * base.cells.x / cells;
    settings.tracer.method = SurfaceMethod::trace;
    settings.tracer.normals = normals;
    const Snapshot snapshot = cli::initial_fill_snapshot(scene);
    const Frame frame =
        render_frame(settings, cli::liquid_volume<double>(scene, settings, snapshot, ""));
    Errors e;
    for (std::size_t i = 0; i < frame.hits.size(); ++i) {
        if (frame.hits[i].kind != HitKind::liquid || truth.hits[i].kind != HitKind::liquid)
            continue;
        ++e.both;
        e.position += glm::length(frame.hits[i].position - truth.hits[i].position) /
                      base_settings.volume.cell_size;
        e.normal +=
            std::acos(std::clamp(glm::dot(frame.hits[i].normal, truth.hits[i].normal), -1.0, 1.0)) *
            degrees;
    }
    e.position /= std::max(e.both, 1);
    e.normal /= std::max(e.both, 1);
    e.rmse = compare_images(frame.image, truth.image).rms_error;
    return e;
}

struct SphereTruth {
    Scene scene = golden("sphere");
    RenderSettings settings;
    Frame truth;
    SphereTruth() {
        settings = parse_render_settings(scene);
        settings.camera.width = settings.camera.height = 64;
        settings.caustics.enabled = false;
        RenderSettings analytic = settings;
        analytic.tracer.method = SurfaceMethod::analytic;
        const Snapshot snapshot = cli::initial_fill_snapshot(scene);
        truth = render_frame(analytic, cli::liquid_volume<double>(scene, analytic, snapshot, ""));
    }
};

constexpr int resolutions[] = {26, 51, 102};

TEST(RenderConvergence, TraceOnTheFillConvergesToTheSphereAsTheGridRefines) {
    const SphereTruth s;
    std::vector<Errors> gradient;
    for (const int cells : resolutions)
        gradient.push_back(
            trace_errors(s.scene, s.settings, cells, 3.0, NormalMode::gradient, s.truth));
    for (std::size_t i = 0; i < gradient.size(); ++i) {
        std::printf(
            "ramp 3 gradient, %d cells: %d hits, position %.5f cells, normal %.3f deg, "
            "RMSE %.4f\n",
            resolutions[i], gradient[i].both, gradient[i].position, gradient[i].normal,
            gradient[i].rmse);
        ASSERT_GT(gradient[i].both, 300);
    }
    for (std::size_t i = 1; i < gradient.size(); ++i) {
        const double h = std::log2(double(resolutions[i]) / resolutions[i - 1]);
        const double position_order =
            std::log2(gradient[i - 1].position / gradient[i].position) / h;
        const double normal_order = std::log2(gradient[i - 1].normal / gradient[i].normal) / h;
        std::printf(
            "%d -> %d cells: observed order of the position error %.2f (bound >= 1.6), "
            "of the normal error %.2f (bound >= 0.6)\n",
            resolutions[i - 1], resolutions[i], position_order, normal_order);
        EXPECT_GE(position_order, 1.6);
        EXPECT_GE(normal_order, 0.6);
    }
}

TEST(RenderConvergence, SmoothNormalsOnAWideRampConvergeAtSecondOrder) {
    const SphereTruth s;
    std::vector<Errors> smooth;
    for (const int cells : resolutions)
        smooth.push_back(
            trace_errors(s.scene, s.settings, cells, 5.0, NormalMode::smooth, s.truth));
    for (std::size_t i = 0; i < smooth.size(); ++i) {
        std::printf(
            "ramp 5 smooth, %d cells: RMSE against the analytic frame %.4f, normal "
            "%.3f deg\n",
            resolutions[i], smooth[i].rmse, smooth[i].normal);
    }
    for (std::size_t i = 1; i < smooth.size(); ++i) {
        const double h = std::log2(double(resolutions[i]) / resolutions[i - 1]);
        const double order = std::log2(smooth[i - 1].normal / smooth[i].normal) / h;
        std::printf("%d -> %d cells: observed order of the normal error %.2f (bound >= 1.6)\n",
                    resolutions[i - 1], resolutions[i], order);
        EXPECT_GE(order, 1.6);
    }
}

TEST(RenderConvergence, TheReportsInitialFillIsWhatRenderStepZeroRenders) {
    for (const char* name : {"sphere", "gas_bubble", "dam_break"}) {
        const Scene scene = golden(name);
        const Snapshot report = cli::initial_fill_snapshot(scene);
        const Snapshot render = cli::fill_snapshot(scene, "", 0);
        ASSERT_EQ(report.fill.size(), render.fill.size()) << name;
        std::size_t differ = 0;
        for (std::size_t i = 0; i < report.fill.size(); ++i)
            differ += report.fill[i] != render.fill[i];
        std::printf("%s: %zu of %zu fill values differ (bound 0)\n", name, differ,
                    report.fill.size());
        EXPECT_EQ(differ, 0u) << name;
    }
}

TEST(RenderConvergence, ResamplingKeepsALinearFillAndAveragesOnHalving) {
    // `bench render --scaling` renders a step's fill resampled over the same world: a linear
    // field must come back as itself wherever the new centre lies between old ones, and
    // halving must average 2 x 2 x 2 cells.
    Snapshot s;
    s.nx = 8;
    s.ny = 6;
    s.nz = 4;
    const auto linear = [](double x, double y, double z) {
        return 0.1 + 0.03 * x + 0.02 * y - 0.01 * z;
    };
    for (int z = 0; z < s.nz; ++z)
        for (int y = 0; y < s.ny; ++y)
            for (int x = 0; x < s.nx; ++x)
                s.fill.push_back(float(linear(x + 0.5, y + 0.5, z + 0.5)));
    const Snapshot twice = cli::resample_fill(s, {16, 12, 8});
    double worst = 0;
    for (int z = 1; z < 7; ++z)  // the centres between old centres (clamping stops at the faces)
        for (int y = 1; y < 11; ++y)
            for (int x = 1; x < 15; ++x)
                worst =
                    std::max(worst, std::abs(double(twice.fill[std::size_t(twice.index(x, y, z))]) -
                                             linear((x + 0.5) / 2, (y + 0.5) / 2, (z + 0.5) / 2)));
    const Snapshot half = cli::resample_fill(s, {4, 3, 2});
    double worst_half = 0;
    for (int z = 0; z < 2; ++z)
        for (int y = 0; y < 3; ++y)
            for (int x = 0; x < 4; ++x) {
                double mean = 0;
                for (int c = 0; c < 8; ++c)
                    mean += s.fill[std::size_t(s.index(2 * x + (c & 1), 2 * y + ((c >> 1) & 1),
                                                       2 * z + (c >> 2)))] /
                            8.0;
                worst_half =
                    std::max(worst_half,
                             std::abs(double(half.fill[std::size_t(half.index(x, y, z))]) - mean));
            }
    // Both are float roundings of values below 0.5: half an ulp there is 2^-25 (3e-8); bound 2^-23.
    const double bound = std::ldexp(1.0, -23);
    std::printf(
        "resampled linear fill: max error %.2e doubled, %.2e halved against the 2x2x2 mean "
        "(bound %.2e)\n",
        worst, worst_half, bound);
    EXPECT_LE(worst, bound);
    EXPECT_LE(worst_half, bound);
}

}  // namespace
}  // namespace lbmtrace::render
