#pragma once
// The render section of a scene: camera, where the volume stands over the chessboard, boxes,
// light, sky, liquid optics, tracer and caustic settings. Every field has a default, so a scene
// with "render": {} (or none) renders sensibly for its domain. Validated like the rest of the
// scene: an error names the file, the JSON pointer, the value and what was expected.
//
// World space is right-handed with y up; lengths are world units, which are lattice cells
// unless /render/volume/cell_size says otherwise. Colours are linear RGB. The volume's box is
// [origin, origin + cell_size * cells]; the floor is the plane y = chessboard origin y.
//
// clang-format off
// | Key                      | Default                 | Meaning                               |
// |--------------------------|-------------------------|---------------------------------------|
// | camera.position          | 3/4 view, note 1        | eye point [x, y, z]                   |
// | camera.look_at           | centre of the box       | point at the image centre             |
// | camera.up                | [0, 1, 0]               | up in the image, not along the view   |
// | camera.fov_deg           | 40                      | vertical field of view, in (0, 180)   |
// | camera.width             | 256                     | pixels, 1 to 16384                    |
// | camera.height            | 256                     | pixels, 1 to 16384                    |
// | camera.samples_per_pixel | 1 (the pixel centre)    | 1 to 4096, stratified (camera.h)      |
// | camera.seed              | 0                       | jitter seed, 0 to 2^32 - 1            |
// | volume.origin            | note 2                  | world position of cell corner (0,0,0) |
// | volume.cell_size         | 1                       | world size of one cell, > 0           |
// | chessboard.origin        | note 2                  | corner (least x and z); y: the floor  |
// | chessboard.extent        | note 2                  | size [along x, along z], > 0          |
// | chessboard.square_size   | note 2                  | side of one square, > 0               |
// | chessboard.colors        | [[.8,.8,.8],[.1,.1,.1]] | origin's square, the other squares    |
// | chessboard.outside_color | [0.4, 0.4, 0.4]         | the floor plane beyond the board      |
// | chessboard.shading       | "lit"                   | "lit" or "unlit", note 3              |
// | boxes                    | note 4                  | opaque boxes, shaded like the board   |
// | boxes[i].min, .max       | required, note 4        | world corners, max > min              |
// | boxes[i].color           | [0.5, 0.5, 0.5]         | albedo or radiance, note 3            |
// | boxes[i].from_simulation | false                   | true: the scene's box obstacles       |
// | light.type               | "point"                 | "none", "point" or "directional"      |
// | light.position           | note 5                  | where a point light is                |
// | light.direction          | note 5                  | where a directional light travels     |
// | light.color              | [1, 1, 1]               | >= 0 per channel                      |
// | light.intensity          | note 5                  | > 0, note 5                           |
// | sky.color                | [0.6, 0.7, 0.85]        | radiance of rays that escape          |
// | sky.environment_map      | none                    | image file instead of color, note 6   |
// | liquid.ior               | 1.333                   | index of refraction, >= 1             |
// | liquid.absorption        | [0, 0, 0]               | Beer-Lambert, per world unit, >= 0    |
// | tracer.max_depth         | 8                       | 1 to 32, note 7                       |
// | tracer.normals           | "gradient"              | "gradient" or "smooth", note 8        |
// | tracer.iso               | 0.5                     | fill level of the surface, (0, 1)     |
// | tracer.method            | "trace"                 | "trace", "cast" or "mesh", note 10    |
// | tracer.cast_step         | 0.25                    | cast: cells between samples, (0, 4]   |
// | tracer.cast_bisection    | 0                       | cast: bisection steps, 0 to 32        |
// | tracer.mesh_refine       | 1                       | mesh: marching cubes refine 1, 2, 4   |
// | caustics                 | "off"                   | "off" or an object, note 9            |
// | caustics.photons         | 1048576 (2^20)          | photons emitted, 1 to 2^31 - 1        |
// | caustics.resolution      | 512                     | texels along the board, 1 to 8192     |
// | caustics.kernel_radius   | 2 texels                | splat radius, world units, > 0        |
//
// 1. The default camera looks at look_at from azimuth 45 degrees (between +x and +z) and
//    elevation 30 degrees, at the distance where the box's bounding sphere just fits the
//    narrower of the two fields of view.
// 2. The volume's box is [origin, origin + cell_size * cells]; its footprint is its x-z extent.
//    With neither origin given, volume.origin is [0, 0, 0] (world = lattice coordinates) and
//    the board lies centred under the volume at y = 0; with only chessboard.origin, the volume
//    rests on the board's centre; with only volume.origin, the board is centred under it at
//    y = 0. Default squares are 1/8 of the box's longest side (height included); the default
//    extent is the footprint plus a quarter of that side on every edge, in whole squares.
// 3. "lit": colours are albedos in [0, 1], diffuse under the light with shadow rays; "unlit":
//    a colour is the surface's radiance (>= 0), as comparison scenes of other renderers use.
//    Boxes are shaded like the board.
// 4. Default [{"from_simulation": true}]: one box per box obstacle of the scene, clipped to the
//    domain and placed with the volume (sphere obstacles are not drawn); "boxes": [] draws
//    none. A from_simulation entry takes only color; any other needs min and max.
// 5. Default position: the box's bottom centre + L [-0.5, 2, 0.5], L its longest side; default
//    direction: from there to the box centre. Point light: intensity is the radiant intensity I
//    (irradiance I cos / r^2), default pi d^2 with d the distance to the box's bottom centre.
//    Directional light: the irradiance at normal incidence, default pi. Either way a white lit
//    board near the box has radiance about 1. A "none" light takes no other key, a point light
//    no direction, a directional light no position.
// 6. A path relative to the scene file, checked when the scene is read; not with color.
//    Latitude-longitude: direction d maps to u = 0.5 + atan2(d.x, -d.z) / (2 pi),
//    v = acos(d.y) / pi (row 0 is +y).
// 7. Counted as other ray tracers count it: the camera ray is level 1, and a ray past the
//    limit returns black. 0 is an error.
// 8. "gradient": the gradient of the trilinear interpolant at the hit; "smooth": the trilinear
//    blend of central-difference gradients at the 8 corners of the dual cell.
// 9. {"photons": n, "resolution": r, "kernel_radius": r}, each optional. Caustics need a light
//    and a lit board. The map covers the board with square texels; a photon counts when it
//    reaches the floor after at least one specular event.
// 10. How the iso-surface is found: "trace" is the exact DDA and per-cell root; "cast" samples
//    the interpolant every cast_step cells and brackets the first sign change (volume_cast.h);
//    "mesh" traces marching cubes of the dual grid, refined mesh_refine times (marching_cubes.h).
//    The shading is the same for all three (tracer.h); `render --method` overrides it.
// clang-format on
#include <array>
#include <cstdint>
#include <filesystem>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

#include "common/scene.h"

namespace lbmtrace {

inline constexpr int max_image_size = 16384;
inline constexpr int max_samples_per_pixel = 4096;
/// Deepest tracer recursion; the camera ray is level 1.
inline constexpr int max_tracer_depth = 32;

/// Pinhole camera: eye, target, up, vertical field of view, image size and sampling.
struct CameraSettings {
    glm::dvec3 position{0.0};
    glm::dvec3 look_at{0.0};
    glm::dvec3 up{0.0, 1.0, 0.0};
    double fov_deg = 40.0;
    int width = 256;
    int height = 256;
    int samples_per_pixel = 1;
    std::uint32_t seed = 0;
};

/// Where the simulated volume stands in the world.
struct VolumePlacement {
    glm::ivec3 cells{0};     ///< the scene's domain
    glm::dvec3 origin{0.0};  ///< world position of the volume's corner (0, 0, 0)
    double cell_size = 1.0;  ///< world size of one cell

    glm::dvec3 box_min() const { return origin; }
    glm::dvec3 box_max() const { return origin + cell_size * glm::dvec3(cells); }
    /// Lattice position (cells cover [0, n]) to world, and back.
    glm::dvec3 to_world(const glm::dvec3& cell_position) const {
        return origin + cell_size * cell_position;
    }
    glm::dvec3 to_cells(const glm::dvec3& world) const { return (world - origin) / cell_size; }
};

enum class SurfaceShading { lit, unlit };

/// The checkered floor: squares over [origin.xz, origin.xz + extent] at height origin.y.
struct Chessboard {
    glm::dvec3 origin{0.0};
    glm::dvec2 extent{1.0};  ///< along x and along z
    double square_size = 1.0;
    std::array<glm::dvec3, 2> colors{glm::dvec3(0.8), glm::dvec3(0.1)};
    glm::dvec3 outside_color{0.4};
    SurfaceShading shading = SurfaceShading::lit;

    /// Albedo (lit) or radiance (unlit) of the floor at world (x, z): colors[0] on the square
    /// at the origin and every square an even number of steps from it, outside_color beyond
    /// the board (whose extent is half-open: [origin, origin + extent)).
    glm::dvec3 color_at(double x, double z) const;
};

/// An opaque axis-aligned box in world space, shaded like the board.
struct Box {
    glm::dvec3 min{0.0};
    glm::dvec3 max{0.0};
    glm::dvec3 color{0.5};
};

enum class LightType { none, point, directional };

struct Light {
    LightType type = LightType::point;
    glm::dvec3 position{0.0};              ///< point light
    glm::dvec3 direction{0.0, -1.0, 0.0};  ///< directional light: where it travels; unit length
    glm::dvec3 color{1.0};
    double intensity = 1.0;  ///< point: radiant intensity; directional: irradiance
};

struct Sky {
    glm::dvec3 color{0.6, 0.7, 0.85};
    std::filesystem::path environment_map;  ///< resolved against the scene's folder; empty: color

    bool with_environment_map() const { return !environment_map.empty(); }
};

struct LiquidOptics {
    double ior = 1.333;
    glm::dvec3 absorption{0.0};  ///< per world unit
};

enum class NormalMode { gradient, smooth };

/// How the liquid's iso-surface is found (DESIGN.md, "The pipeline"): `trace` is the exact DDA
/// and per-cell root, `cast` samples at fixed steps (volume_cast.h), `mesh` traces the marching
/// cubes mesh with Embree (marching_cubes.h). All three share the shading.
/// `analytic` (issue 13) renders the scene's shapes themselves (their step-0 liquid) instead of
/// a volume: the truth the others are measured against. It is the reference's only, and no
/// scene key: `render --method analytic --step 0` and `report` ask for it.
/// viewspace: the paper's 2.5D approximation (front and back layers, a screen-space march), the
/// GL port's only; it has no reference counterpart and is measured against trace.
enum class SurfaceMethod { trace, cast, mesh, analytic, viewspace };

struct TracerSettings {
    int max_depth = 8;  ///< the camera ray is level 1; past the limit a ray returns black
    NormalMode normals = NormalMode::gradient;
    double iso = 0.5;
    SurfaceMethod method = SurfaceMethod::trace;
    double cast_step = 0.25;  ///< cast: cells between samples, in (0, 4]
    int cast_bisection = 0;   ///< cast: bisection steps on the bracketing pair, 0 to 32
    int mesh_refine = 1;      ///< mesh: 1, 2 or 4 (marching cubes on a grid refined that much)
};

struct CausticSettings {
    bool enabled = false;
    std::int64_t photons = std::int64_t{1} << 20;
    int resolution = 512;      ///< texels along the board's longer side
    glm::ivec2 texels{0};      ///< map size along x and z (square texels over the board)
    double kernel_radius = 0;  ///< world units
};

/// The whole render section, every default resolved for the scene's domain.
struct RenderSettings {
    CameraSettings camera;
    VolumePlacement volume;
    Chessboard chessboard;
    std::vector<Box> boxes;
    Light light;
    Sky sky;
    LiquidOptics liquid;
    TracerSettings tracer;
    CausticSettings caustics;
    /// --full-pipeline (not a scene key): the reference tracer runs every stage the frame does
    /// not need (common/planner.h, plan_render); the frame is bitwise the lean one's.
    bool full_pipeline = false;
    /// The scene's shapes (not scene render keys; parse_render_settings copies them): what
    /// the analytic method renders.
    std::vector<Shape> liquid_shapes, gas_shapes, obstacle_shapes;

    /// False when the liquid cannot change a ray (IOR 1, no absorption): the planner skips it.
    bool needs_liquid_tracing() const;
    /// Caustics asked for and something to focus them (IOR above 1): build the photon map.
    bool with_caustics() const;
    /// A light shines on lit surfaces: trace shadow rays.
    bool with_shadow_rays() const;
};

/// Validates scene.render and resolves every default against the scene's domain and obstacles;
/// throws InputError naming the scene file, the JSON pointer (/render/...) and the value.
RenderSettings parse_render_settings(const Scene& scene);
/// The settings with every key explicit (boxes listed, not from_simulation); parsing it back
/// into a scene with the same domain gives the same settings.
nlohmann::json render_settings_to_json(const RenderSettings& settings);

/// Names as they appear in scene files ("lit", "point", "smooth", ...).
const char* shading_name(SurfaceShading shading);
const char* light_type_name(LightType type);
const char* normal_mode_name(NormalMode mode);
const char* surface_method_name(SurfaceMethod method);

/// Origins after a hit leave the surface by this many cell sizes (both tracers; the rule is
/// "Origins after a hit" in reference/render/tracer.h).
inline constexpr double tracer_offset_cells = 1e-4;

}  // namespace lbmtrace
