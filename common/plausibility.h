#pragma once
// What a scene's boundaries and forces can produce: a bound on |u| and a range of densities
// beyond which a run is not a result but garbage (a stiff collision model that stays finite
// while far off, for example Smagorinsky at tau 0.5001). Both backends check against it.
#include <string>

#include "common/scene.h"

namespace lbmtrace {

struct PlausibleRange {
    double drive_speed = 0;  ///< fastest wall plus free fall over the domain, sqrt(2 |g| L)
    double max_speed = 0;    ///< 2 x drive_speed, at least 0.05
    double min_density = 0, max_density = 0;
    /// One line: the bounds and where they come from.
    std::string describe() const;
};

/// The range for a scene: |u| up to twice the drive speed (at least 0.05, for scenes with no
/// drive whose tests start a flow by hand); densities from the hydrostatic range
/// [1, exp(3 |g| L)] widened by sqrt(3) max_speed (an impact's pressure, rho c_s u, in lattice
/// density) plus 0.01.
PlausibleRange plausible_range(const Scene& scene);

}  // namespace lbmtrace
