#pragma once
// Caustics by photon mapping (DESIGN.md, "Rendering"): photons leave the light towards the
// volume's box, are traced through the liquid with the tracer's intersection code (the same
// LiquidVolumeIntersector in the same kind of EmbreeScene, the same Fresnel, Snell and
// Beer-Lambert), and the ones that reach the floor after at least one specular event are
// splatted into a floor caustic map over the chessboard, as irradiance (power per floor area).
//
// Emission. A point light sends photons uniformly over the cone around the direction to the
// box's centre that holds the box's bounding sphere (the whole sphere of directions when the
// light is inside it); each carries I * Omega / N (Omega the cone's solid angle). A directional
// light sends them from a plane before the box, uniformly over the rectangle (perpendicular to
// the light) that the box projects onto; each carries E * A / N (A the rectangle's area). The
// power is per channel: the light's colour times that figure.
//
// Tracing. A photon is level 1 when it leaves the light; at each liquid hit it is reflected
// with probability R (exact Fresnel, R = 1 under total internal reflection) and refracted
// otherwise, keeping its power (Russian roulette), one level deeper; past tracer.max_depth it
// is dropped. Segments inside the liquid lose power by Beer-Lambert. Boxes absorb it; a photon
// that escapes is lost; one that meets the floor after a specular event is splatted. Origins
// after a hit and the contact rule (liquid resting on the floor) are the tracer's (tracer.h).
//
// Splatting. An Epanechnikov kernel of radius caustics.kernel_radius, K ~ 1 - r^2 / R^2,
// evaluated at texel centres and normalised over them (texels off the board included, whose
// share is lost), so a splat adds exactly its power to the map's integral; a kernel that
// covers no texel centre puts the power in the texel under the photon.
//
// Determinism. Photon i draws its random numbers from a generator seeded with i alone
// (splitmix64). Photons run on TBB in fixed blocks; each block lists its floor hits, and the
// lists are splatted in block order, so the map is bitwise the same for any thread count.
#include <cstdint>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "common/render_settings.h"
#include "reference/render/liquid_intersector.h"

namespace lbmtrace::render {

/// Photons per block of the parallel loop (the unit of deterministic accumulation).
inline constexpr std::int64_t photon_block_size = 4096;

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
    /// Sets texel (i, j), which must be on the map (a map built elsewhere, the OpenCL port's).
    void set(int i, int j, const glm::dvec3& value) { values_[index(i, j)] = value; }
    const std::vector<glm::dvec3>& values() const { return values_; }
    /// The world (x, z) centre of texel (i, j).
    glm::dvec2 texel_centre(int i, int j) const;

    /// The irradiance at world (x, z): bilinear between texel centres (clamped to the edge
    /// texels), 0 off the map.
    glm::dvec3 irradiance(double x, double z) const;
    /// The map's integral: the sum of texels times the texel area.
    glm::dvec3 total_power() const;

    /// Adds `power` at world (x, z) with the Epanechnikov kernel of `radius` (see above).
    void splat(double x, double z, const glm::dvec3& power, double radius);

  private:
    std::size_t index(int i, int j) const { return std::size_t(j) * texels_.x + std::size_t(i); }

    glm::dvec2 origin_{0.0};
    double texel_ = 1.0;
    glm::ivec2 texels_{0};
    std::vector<glm::dvec3> values_;
};

/// Traces settings.caustics.photons photons from settings.light through `liquid` (whose
/// placement is settings.volume; any SurfaceMethod's surface) in a scene of settings' floor and
/// boxes, and returns the caustic map over the board; the optics run in T. An empty map (all
/// zero) when the light is "none". Runs on the current TBB arena; the result does not depend on
/// its thread count. Throws EmbreeError on Embree failure.
template <class T>
CausticMap build_photon_map(const RenderSettings& settings, const LiquidSurface& liquid,
                            PhotonStats* stats = nullptr);

extern template CausticMap build_photon_map<float>(const RenderSettings&, const LiquidSurface&,
                                                   PhotonStats*);
extern template CausticMap build_photon_map<double>(const RenderSettings&, const LiquidSurface&,
                                                    PhotonStats*);

/// The same through the exact tracer's surface, T taken from it.
template <class T>
CausticMap build_photon_map(const RenderSettings& settings,
                            const LiquidVolumeIntersector<T>& liquid,
                            PhotonStats* stats = nullptr) {
    return build_photon_map<T>(settings, static_cast<const LiquidSurface&>(liquid), stats);
}

}  // namespace lbmtrace::render
