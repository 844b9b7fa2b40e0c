// Small features (issue 3, section 5): a one-cell droplet (one cell at fill 1 in gas) is hit by
// the exact tracer on every pixel whose ray meets its analytic iso-surface, and on no other; the
// `cast` baseline misses many of those pixels at step 1 and fewer at 1/4 and 1/16. The truth is
// the closed form of the droplet's interpolant (tests/support/fill_fields.h), not the tracer's
// DDA or root finder.
#include <array>
#include <cmath>
#include <cstdio>
#include <optional>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "common/camera.h"
#include "common/render_settings.h"
#include "reference/render/liquid_intersector.h"
#include "reference/render/volume.h"
#include "reference/render/volume_cast.h"
#include "tests/support/fill_fields.h"

namespace lbmtrace::render {
namespace {

TEST(RenderSmallFeatures, OneCellDropletIsHitWhereverItsSurfaceIs) {
    // The droplet's iso-0.5 surface is a blob of radius 0.36 to 0.5 cells around the cell's
    // centre: shorter along every ray than the step-1 spacing of cast's samples.
    const glm::ivec3 cells(8);
    const glm::ivec3 droplet(2, 3, 1);
    const glm::dvec3 centre = glm::dvec3(droplet) + 0.5;
    const double iso = 0.5;
    Volume<double> volume(cells);
    volume.set(droplet, 1.0);
    const VolumePlacement placement{cells, glm::dvec3(0.0), 1.0};  // world = cell coordinates
    const LiquidVolumeIntersector<double> exact(volume, placement, iso, NormalMode::gradient);

    // A 64 x 64 camera 5 cells off, slightly off-axis so that pixels do not line up with the
    // cell's faces. The eye is outside the volume's box, as a camera is: cast's samples start
    // where each ray enters the box. (From an eye inside the box every ray would sample the
    // spheres of radius 1, 2, ... around the eye, and the one of radius 5 runs through the
    // blob's centre.)
    CameraSettings settings;
    settings.position = centre + 5.0 * glm::normalize(glm::dvec3(-1.0, 0.7, -0.4)) +
                        glm::dvec3(0.013, -0.029, 0.007);
    settings.look_at = centre;
    settings.fov_deg = 13.0;
    settings.width = settings.height = 64;
    const Camera camera(settings);

    // The tangent band: where the peak is this close to iso, either answer is right.
    constexpr double band = 1e-9;
    const std::array<double, 3> steps{1.0, 0.25, 1.0 / 16};
    int covered = 0, tangent = 0, exact_misses = 0, exact_extra = 0;
    double worst_off_surface = 0.0;
    std::array<int, 3> cast_misses{};
    for (int y = 0; y < camera.height(); ++y)
        for (int x = 0; x < camera.width(); ++x) {
            const Ray ray = camera.primary_ray(x, y, 0);
            const test::DropletPeak peak =
                test::droplet_peak_along_ray(centre, ray.origin, ray.direction);
            const std::optional<LiquidHit> hit =
                exact.intersect(ray.origin, ray.direction, 0.0, 1e30);
            if (std::abs(peak.value - iso) <= band) {
                ++tangent;
                continue;
            }
            if (peak.value < iso) {
                exact_extra += hit.has_value();
                continue;
            }
            ++covered;
            if (!hit) {
                ++exact_misses;
            } else {
                // On the analytic surface, and before the peak (it is the entry).
                const glm::dvec3 p = ray.origin + hit->t * ray.direction;
                worst_off_surface =
                    std::max(worst_off_surface, std::abs(test::droplet_fill(centre, p) - iso));
                EXPECT_LE(hit->t, peak.t) << "pixel " << x << "," << y;
            }
            const DdaRay<double> cell_ray{ray.origin, ray.direction, 0.0, 1e30};
            for (std::size_t s = 0; s < steps.size(); ++s) {
                CastSettings<double> cast;
                cast.step = steps[s];
                cast.compute_normal = false;
                cast_misses[s] += !cast_ray(volume, iso, cell_ray, cast).hit;
            }
        }
    EXPECT_LT(settings.position.x, -0.5) << "the eye must be outside the volume's box";
    const int pixels = camera.width() * camera.height();
    std::printf(
        "one-cell droplet in 8^3, %d pixels: %d covered by its analytic surface, %d in the "
        "tangent band (|peak - 0.5| <= %g)\n",
        pixels, covered, tangent, band);
    std::printf(
        "  exact tracer: misses %d covered pixels (bound 0), hits %d uncovered ones (bound 0); "
        "|fill - 0.5| at its hits max %.2e (bound 1e-6)\n",
        exact_misses, exact_extra, worst_off_surface);
    std::printf(
        "  cast misses of covered pixels: step 1: %d (%.1f%%), step 1/4: %d (%.1f%%), "
        "step 1/16: %d (%.1f%%)\n",
        cast_misses[0], 100.0 * cast_misses[0] / covered, cast_misses[1],
        100.0 * cast_misses[1] / covered, cast_misses[2], 100.0 * cast_misses[2] / covered);
    ASSERT_GT(covered, pixels / 4);
    EXPECT_EQ(exact_misses, 0);
    EXPECT_EQ(exact_extra, 0);
    EXPECT_LE(worst_off_surface, 1e-6);
    // What the baseline is kept to show: it misses many at step 1 and few at 1/16.
    EXPECT_GT(cast_misses[0], covered / 10) << "step 1 should miss many";
    EXPECT_LE(cast_misses[2], cast_misses[1]);
    EXPECT_LE(cast_misses[1], cast_misses[0]);
    EXPECT_LT(cast_misses[2], covered / 20) << "step 1/16 should miss few";
}

}  // namespace
}  // namespace lbmtrace::render
