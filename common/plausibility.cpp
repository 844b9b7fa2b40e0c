#include "common/plausibility.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace lbmtrace {

PlausibleRange plausible_range(const Scene& scene) {
    const double wall = fastest_wall_speed(scene);
    const glm::dvec3 g = scene.physics.gravity;
    const double g_norm = std::sqrt(g.x * g.x + g.y * g.y + g.z * g.z);
    const double extent = extent_along_gravity(scene);  // the longest fall the box allows
    PlausibleRange range;
    range.drive_speed = wall + std::sqrt(2.0 * g_norm * extent);
    range.max_speed = std::max(2.0 * range.drive_speed, 0.05);
    // An impact (water hammer) raises the density by u / c_s = sqrt(3) u at most.
    const double slack = std::sqrt(3.0) * range.max_speed + 0.01;
    range.min_density = 1.0 - slack;
    range.max_density = std::exp(3.0 * g_norm * extent) + slack;
    return range;
}

std::string PlausibleRange::describe() const {
    return fmt::format(
        "plausible |u| <= {:.4g} (2 x the drive speed {:.4g}: walls plus free fall over the "
        "domain, at least 0.05), density in [{:.4g}, {:.4g}]",
        max_speed, drive_speed, min_density, max_density);
}

}  // namespace lbmtrace
