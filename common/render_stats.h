#pragma once
// What a frame counted and measured, whichever renderer made it (the reference's Tracer<T> and
// the OpenCL port's ClRenderer): the rays of every kind, the frame's time and the photon map's
// build.
#include <cstdint>

#include "common/caustic_map.h"

namespace lbmtrace::render {

/// Rays a frame traced, every kind counted.
struct RayCounts {
    std::int64_t camera = 0;     ///< level-1 rays
    std::int64_t secondary = 0;  ///< reflected and refracted rays
    std::int64_t shadow = 0;     ///< shadow rays towards the light
    std::int64_t contact =
        0;  ///< opaque-only queries at liquid exits ("Contact" in reference/render/tracer.h)

    std::int64_t total() const { return camera + secondary + shadow + contact; }
    RayCounts& operator+=(const RayCounts& other) {
        camera += other.camera;
        secondary += other.secondary;
        shadow += other.shadow;
        contact += other.contact;
        return *this;
    }
};

/// What render() measured.
struct RenderStats {
    RayCounts rays;
    double seconds = 0.0;   ///< wall time of the frame's tracing (scene and photon map excluded)
    bool caustics = false;  ///< the tracer has a photon map (then `photons` holds its build)
    /// The photon map's build: photons emitted, photons on the floor, seconds (build time,
    /// once per Tracer, not per frame), powers.
    PhotonStats photons;
};

}  // namespace lbmtrace::render
