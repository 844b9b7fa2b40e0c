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
#include <span>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "common/caustic_map.h"
#include "common/render_settings.h"
#include "reference/render/liquid_intersector.h"

namespace lbmtrace::render {

/// Photons per block of the parallel loop (the unit of deterministic accumulation).
inline constexpr std::int64_t photon_block_size = 4096;

/// Adds `power` at world (x, z) to `map` with the Epanechnikov kernel of `radius` (see
/// "Splatting" above).
void splat(CausticMap& map, double x, double z, const glm::dvec3& power, double radius);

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

/// Follows the photons with the given indices (each draws the random numbers it draws in
/// build_photon_map) and records each one's path: whether it met the box, its first liquid hit,
/// and where and with what power it reached the floor. For comparing another photon tracer
/// photon by photon; runs on the current TBB arena.
template <class T>
std::vector<PhotonRecord> record_photons(const RenderSettings& settings,
                                         const LiquidSurface& liquid,
                                         std::span<const std::int64_t> photons);

extern template std::vector<PhotonRecord> record_photons<float>(const RenderSettings&,
                                                                const LiquidSurface&,
                                                                std::span<const std::int64_t>);
extern template std::vector<PhotonRecord> record_photons<double>(const RenderSettings&,
                                                                 const LiquidSurface&,
                                                                 std::span<const std::int64_t>);

/// The same through the exact tracer's surface, T taken from it.
template <class T>
CausticMap build_photon_map(const RenderSettings& settings,
                            const LiquidVolumeIntersector<T>& liquid,
                            PhotonStats* stats = nullptr) {
    return build_photon_map<T>(settings, static_cast<const LiquidSurface&>(liquid), stats);
}

}  // namespace lbmtrace::render
