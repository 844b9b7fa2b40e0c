#pragma once
// What a photon map build produces, whichever backend builds it (the reference's
// build_photon_map, reference/render/photon_map.h, and the OpenCL port's trace_photons): the
// floor caustic map over the chessboard, as irradiance (power per floor area), and the counts.
#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "common/render_settings.h"

namespace lbmtrace::render {

/// What a photon map build counted; powers per RGB channel.
struct PhotonStats {
    std::int64_t emitted = 0;      ///< photons sent (caustics.photons)
    std::int64_t through_box = 0;  ///< photons whose emitted ray meets the volume's box
    std::int64_t on_floor = 0;     ///< photons that reached the floor after a specular event
    glm::dvec3 emitted_power{0.0};
    glm::dvec3 box_power{0.0};    ///< power sent through the volume's box
    glm::dvec3 floor_power{0.0};  ///< power of the photons that reached the floor (splatted)
    double seconds = 0.0;         ///< wall time of the build (scene build included)
};

/// One photon's path as both photon tracers can record it, for comparing them photon by photon
/// (the same index draws the same random numbers on both).
struct PhotonRecord {
    enum Outcome : int {
        missed_box = 0,  ///< the emitted ray does not meet the volume's box
        lost = 1,        ///< escaped, absorbed by a box, unlit floor hit, or past max_depth
        deposited = 2,   ///< reached the floor after a specular event (splatted)
    };
    int outcome = missed_box;
    int liquid_hits = 0;               ///< liquid surfaces met (reflections and refractions)
    glm::dvec3 first_liquid_hit{0.0};  ///< where it first met the liquid (liquid_hits > 0)
    double x = 0, z = 0;               ///< deposited: the floor point
    glm::dvec3 power{0.0};             ///< deposited: its power there
};

/// Irradiance on the floor (RGB, power per area) over a grid of square texels; texel (i, j)
/// covers [origin.x + i h, origin.x + (i + 1) h) x [origin.y + j h, origin.y + (j + 1) h) in
/// world x and z.
class CausticMap {
  public:
    CausticMap() = default;
    /// All zero; texel size h > 0, texels >= 1 each way (std::invalid_argument otherwise).
    CausticMap(const glm::dvec2& origin, double texel_size, const glm::ivec2& texels);
    /// The map over settings.chessboard with settings.caustics' texels (all zero).
    static CausticMap over_board(const RenderSettings& settings);

    glm::dvec2 origin() const { return origin_; }
    double texel_size() const { return texel_; }
    glm::ivec2 texels() const { return texels_; }
    /// Texel (i along x, j along z), which must be on the map.
    const glm::dvec3& at(int i, int j) const { return values_[index(i, j)]; }
    /// Sets texel (i, j), which must be on the map.
    void set(int i, int j, const glm::dvec3& value) { values_[index(i, j)] = value; }
    /// Adds to texel (i, j), which must be on the map.
    void add(int i, int j, const glm::dvec3& value) { values_[index(i, j)] += value; }
    const std::vector<glm::dvec3>& values() const { return values_; }
    /// The world (x, z) centre of texel (i, j).
    glm::dvec2 texel_centre(int i, int j) const;

    /// The irradiance at world (x, z): bilinear between texel centres (clamped to the edge
    /// texels), 0 off the map.
    glm::dvec3 irradiance(double x, double z) const;
    /// The map's integral: the sum of texels times the texel area.
    glm::dvec3 total_power() const;

  private:
    std::size_t index(int i, int j) const { return std::size_t(j) * texels_.x + std::size_t(i); }

    glm::dvec2 origin_{0.0};
    double texel_ = 1.0;
    glm::ivec2 texels_{0};
    std::vector<glm::dvec3> values_;
};

}  // namespace lbmtrace::render
