#pragma once
// The scene description: domain, initial liquid, walls, physics, run length. Loaded from JSON
// and validated on load; every error names the file, the JSON pointer, the value and what was
// expected.
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

namespace lbmtrace {

/// One analytic shape in lattice cell units (cells cover [0, n] per axis).
struct Shape {
    enum class Kind { box, sphere, half_sphere };
    Kind kind = Kind::box;
    glm::dvec3 min{0.0}, max{0.0};  ///< box corners
    glm::dvec3 center{0.0};         ///< sphere and half-sphere centre
    double radius = 0.0;            ///< sphere and half-sphere radius
    /// Half-sphere: the half on the +axis side of its centre plane; axis is 0, 1 or 2, sign +-1.
    int axis = 1;
    int axis_sign = 1;
    /// Liquid and gas shapes: width in cells of the initial fill's ramp across the surface,
    /// fill = clamp(0.5 - d / ramp, 0, 1) with d the signed distance (finite, >= 1). A wider
    /// ramp puts the 0.5 level of the trilinear interpolant closer to a curved shape.
    double ramp = 1.0;

    /// Signed distance in cells (negative inside); exact for spheres, boxes and half-spheres.
    double signed_distance(const glm::dvec3& p) const;
    /// Axis-aligned bounds of the shape.
    glm::dvec3 bounds_min() const;
    glm::dvec3 bounds_max() const;
};

enum class BoundaryType { wall, moving_wall, periodic };

/// Boundary condition of one domain face.
struct FaceBoundary {
    BoundaryType type = BoundaryType::wall;
    glm::dvec3 velocity{0.0};  ///< moving wall only, lattice units
};

/// Face order: x-, x+, y-, y+, z-, z+ (JSON keys "x-", "x+", ...).
inline constexpr std::array<const char*, 6> face_names = {"x-", "x+", "y-", "y+", "z-", "z+"};

enum class CollisionModel { bgk, trt, smagorinsky };
enum class ExcessMassModel { even, normal };
/// Pressure of the gas that reconstructs interface distributions: `constant` (rho_G = 1
/// everywhere), `bubbles` (each connected gas region is an ideal gas whose density follows its
/// volume, so an enclosed bubble neither collapses nor expands without cause; regions open to
/// the atmosphere stay at rho_G = 1), or `automatic`: bubbles when the initial state holds a gas
/// region that is not open to the atmosphere, constant otherwise.
enum class GasPressureModel { automatic, constant, bubbles };

/// Which face of the domain is open to the outside air, for the gas: a gas region that touches
/// the interior layer next to it is the atmosphere (rho_G = 1 always); every other gas region
/// is enclosed. `atmosphere_auto` takes the face against gravity's dominant axis (the top) when
/// gas touches it at the start; none without gravity, when that face is periodic, or when the
/// liquid fills the top (a closed, full box).
inline constexpr int atmosphere_auto = -2;
/// Spray: an interface cell below this fill that touches no fluid cell and no interface cell
/// of at least spray_attached_fill empties (both backends' cell conversion).
inline constexpr double spray_fill = 0.1;
inline constexpr double spray_attached_fill = 0.5;
inline constexpr int atmosphere_none = -1;

struct Physics {
    CollisionModel collision = CollisionModel::trt;
    double tau = 0.6;                   ///< relaxation time (> 0.5)
    double trt_magic = 3.0 / 16.0;      ///< TRT magic parameter Lambda (Ginzburg)
    double smagorinsky_constant = 0.1;  ///< C_s of the subgrid model
    glm::dvec3 gravity{0.0};            ///< body acceleration, lattice units
    double kappa = 1e-3;                ///< conversion threshold, Thuerey 2007
    ExcessMassModel excess_mass = ExcessMassModel::even;
    GasPressureModel gas_pressure = GasPressureModel::automatic;
    int atmosphere = atmosphere_auto;  ///< face index 0..5 (face_names), or the values above

    double viscosity() const { return (tau - 0.5) / 3.0; }
};

/// Physical units the scene was given in, and what they became in lattice units.
struct UnitConversion {
    bool given = false;
    double domain_length_m = 0.0;  ///< length of the domain along x
    double viscosity_m2_s = 0.0;
    glm::dvec3 gravity_m_s2{0.0};
    double velocity_m_s = 0.0;      ///< characteristic velocity (default sqrt(|g| L))
    double lattice_velocity = 0.0;  ///< what velocity_m_s becomes in lattice units
    double cell_size_m = 0.0;       ///< derived: dx
    double time_step_s = 0.0;       ///< derived: dt
    /// Human-readable account of the conversion (printed by --verbose).
    std::string describe() const;
};

/// The face open to the atmosphere (0..5), or atmosphere_none, with `auto` resolved.
struct Scene;
int atmosphere_face(const Scene& scene);

/// The fastest moving wall's speed |u_wall| (0 without one).
double fastest_wall_speed(const Scene& scene);
/// The box's extent along gravity's direction, in cells: the longest fall it allows (0 without
/// gravity).
double extent_along_gravity(const Scene& scene);

struct Scene {
    std::string name;
    std::filesystem::path file;  ///< where it was loaded from (empty for built-in scenes)
    glm::ivec3 cells{0};
    std::array<FaceBoundary, 6> faces{};
    std::vector<Shape> liquid;     ///< union of these is liquid ...
    std::vector<Shape> gas;        ///< ... minus these (bubbles)
    std::vector<Shape> obstacles;  ///< solid cells (no-slip)
    Physics physics;
    UnitConversion units;
    int steps = 1000;
    int output_every = 100;
    nlohmann::json render = nlohmann::json::object();  ///< validated by the renderer

    bool has_gravity() const { return physics.gravity != glm::dvec3(0.0); }
    bool periodic(int axis) const { return faces[2 * axis].type == BoundaryType::periodic; }
    /// Some face is a moving wall (the lattice then holds each ghost cell's wall face).
    bool moving_walls() const {
        for (const FaceBoundary& f : faces)
            if (f.type == BoundaryType::moving_wall) return true;
        return false;
    }
};

/// Loads and validates a scene file; throws InputError naming file, JSON pointer and value.
/// Duplicate keys in the file are an error too.
Scene load_scene(const std::filesystem::path& file);
/// Validates a parsed document; `source` names it in errors.
Scene parse_scene(const nlohmann::json& document, const std::string& source);
/// The same scene at `cells` cells along its longest axis: geometry scaled, gravity and lattice
/// viscosity scaled so that Froude and Reynolds numbers stay (acoustic scaling). An axis of one
/// cell (quasi-2D, quasi-1D) stays one cell. Throws InputError for a size out of range.
Scene rescale(const Scene& scene, int cells);
/// The scene as a document that parse_scene reads back to the same scene (every key explicit;
/// with units given, physics is written through "units" instead of tau and gravity).
nlohmann::json scene_to_json(const Scene& scene);

/// Names as they appear in scene files ("bgk", "moving_wall", "normal", ...).
const char* collision_name(CollisionModel model);
const char* boundary_name(BoundaryType type);
const char* excess_mass_name(ExcessMassModel model);
const char* gas_pressure_name(GasPressureModel model);

}  // namespace lbmtrace
