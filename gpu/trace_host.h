#pragma once
// The host side that the OpenCL and the GL tracer programs share, free of either API: the scene
// as the programs' #defines (in OpenCL C or GLSL literals), how photons leave the light, the
// buffers' contents (boxes, environment map), and the decoding of what the programs write back
// (the fixed-point caustic map, ray log events, photon records, ray counts). The programs
// themselves are gpu/cl/kernels/trace/*.cl and gpu/gl/shaders/trace/*.glsl.
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "common/camera.h"
#include "common/caustic_map.h"
#include "common/image_io.h"
#include "common/ray_log.h"
#include "common/render_settings.h"
#include "common/render_stats.h"

namespace lbmtrace::gpu {

/// Min/max blocks of this many dual cells per axis (dda.h's MinMaxGrid block size).
inline constexpr int trace_block = 8;
/// The view-space method's screen-space march (gl/shaders/trace/viewspace.glsl): its step in
/// cells along the refracted ray, and the halvings that refine the crossing of the back layer
/// (half a cell / 2^8: finer than a pixel of any golden frame).
inline constexpr double viewspace_step_cells = 0.5;
inline constexpr int viewspace_bisections = 8;
/// The ray log buffer, in events; a path with more is truncated and says so.
inline constexpr int trace_log_capacity = 1 << 16;
/// Floats per logged event (ray_log.cl's and ray_log.glsl's LOG_FLOATS).
inline constexpr int trace_log_floats = 48;
/// Floats per photon record (record_photons).
inline constexpr int photon_record_floats = 10;
/// Photons per launch: bounds one dispatch's run time on a GPU with a watchdog.
inline constexpr std::int64_t photons_per_launch = std::int64_t{1} << 20;

/// Floats per triangle in the mesh soup the ports' marching cubes write: 3 positions, then 3 unit
/// outward vertex normals (cells).
inline constexpr int mesh_triangle_floats = 18;

/// A host copy of an extraction, for tests.
struct MeshSoup {
    std::vector<std::int32_t> first, count;  ///< per dual cell
    std::vector<glm::vec3> positions;        ///< 3 per triangle
    std::vector<glm::vec3> normals;          ///< 3 per triangle
    std::int64_t centre_vertices = 0;
    double seconds = 0;  ///< the extraction (pyramid and triangles), the compile excluded

    std::size_t triangles() const { return positions.size() / 3; }
};

/// The HistoPyramid's levels over `base` entries: level 0 the entries, each next one the sums of
/// 8 up to a single top; `at` the offset of each level from 1 on in the sums buffer.
struct PyramidLayout {
    std::vector<std::int64_t> size, at;
    std::int64_t sums = 0;  ///< entries of the sums buffer (levels 1 on)
};
PyramidLayout pyramid_layout(std::int64_t base);

/// Where the tracer's liquid buffer holds what for the mesh method: the fill levels, then from
/// `cells_at` two ints per dual cell, then from `triangles_at` the triangles; InputError (naming
/// `backend`) past 32-bit offsets.
struct MeshBufferLayout {
    std::int64_t cells_at = 0, triangles_at = 0, floats = 0;
};
MeshBufferLayout mesh_buffer_layout(std::int64_t fill_values, std::int64_t dual_cells,
                                    std::int64_t triangles, const std::string& backend);

/// The soup from its buffer as the extractions write it: per dual cell two ints (by their
/// bits), then the triangles.
MeshSoup decode_mesh_soup(std::span<const float> floats, std::int64_t dual_cells,
                          std::int64_t triangles);

/// The literal syntax the #defines are written in.
enum class ShaderDialect { opencl_c, glsl };

/// How photons leave the light (photon_map.h, "Emission"), in double on the host.
struct Emission {
    glm::dvec3 axis{0.0}, u{0.0}, v{0.0};
    double cos_max = 1.0;
    double a_min = 0, b_min = 0, a_size = 0, b_size = 0, s_start = 0;
    glm::dvec3 power{0.0};  ///< per photon
};

/// What the tracer programs are built for, besides the render settings.
struct TraceScene {
    bool liquid = false;    ///< a volume was given
    glm::ivec3 cells{0};    ///< the device's volume (0 without liquid)
    glm::ivec3 blocks{1};   ///< min/max blocks per axis
    bool caustics = false;  ///< the photon map is built
    std::optional<Image> environment;
    std::vector<float> environment_rgb;                 ///< RGB per texel, row by row
    std::vector<float> boxes;                           ///< min, max, colour per box (9 floats)
    std::optional<render::CausticMap> caustic_map;      ///< caustics: the map's frame
    Emission emitted;                                   ///< caustics: how photons leave the light
    double fixed_scale = 1.0, fixed_power_scale = 1.0;  ///< caustics: fixed-point units
    std::int64_t mesh_at = 0, mesh_triangles = 0;       ///< mesh method: offsets in the volume
};

/// The scene for `settings`, with a volume of `values` fill levels (empty: no liquid; else
/// InputError unless it has settings.volume.cells values; `backend` names the renderer in it).
/// Reads the environment map.
TraceScene prepare_trace_scene(const RenderSettings& settings, std::span<const float> values,
                               const std::string& backend);

/// The #defines the tracer programs are built with (base.cl's list), then EV_* for every ray
/// log event kind.
std::string trace_defines(const RenderSettings& settings, const Camera& camera,
                          const TraceScene& scene, ShaderDialect dialect);

/// The caustic map and photon counts from the photon program's fixed-point words (3 x 64-bit
/// per texel) and its counters (through the box, on the floor, the floor's power as three
/// 64-bit words). `irradiance` receives the map as floats for the frame program.
void decode_photon_map(const RenderSettings& settings, TraceScene& scene,
                       std::span<const std::uint64_t> words,
                       std::span<const std::uint32_t, 8> counters, std::vector<float>& irradiance,
                       render::PhotonStats& stats);

/// One sample's path from the log program's output: `count` events (more than
/// trace_log_capacity: the log was truncated), trace_log_floats each, and the radiance.
RayRecording decode_ray_log(int count, std::span<const float> events, const float radiance[3],
                            const std::string& device_kind);

std::vector<render::PhotonRecord> decode_photon_records(std::span<const float> values);

/// An RGB frame of the camera's size for the frame program's read-back.
Image frame_image(const Camera& camera);

/// The frame's stats: `seconds`, the rays summed from the per-pixel counters (camera,
/// secondary, shadow, contact), and the photon map's.
void frame_stats(std::span<const std::int32_t> counts, double seconds, const TraceScene& scene,
                 const render::PhotonStats& photons, render::RenderStats& stats);

/// std::out_of_range unless (px, py) is in the camera's image and `sample` one of its samples.
void check_recorded_pixel(const Camera& camera, int px, int py, int sample);

}  // namespace lbmtrace::gpu
