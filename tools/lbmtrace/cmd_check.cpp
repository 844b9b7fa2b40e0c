// lbmtrace check SCENE: the scene's stability margins before a long run (tau - 0.5, the expected
// max |u| against the lattice sound speed, gravity times height against the density range,
// Reynolds and Froude numbers) and where it sits on the stability map (golden/stability/map.csv
// when present, otherwise rules of thumb), with a warning when the map says it will fail.
// Exit 0 (warnings are text), 2 for a bad scene file.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <string>

#include <fmt/format.h>
#include <glm/geometric.hpp>

#include "common/errors.h"
#include "common/plausibility.h"
#include "common/scene.h"
#include "reference/lbm/stability_map.h"
#include "tools/lbmtrace/commands.h"

namespace lbmtrace::cli {

namespace {

struct CheckOptions {
    std::string scene;
    std::string map = std::string(LBMTRACE_SOURCE_DIR) + "/golden/stability/map.csv";
};

/// Relative density variation above which the weakly compressible LBM stops modelling
/// incompressible flow: about Ma^2 at the Mach limit below (0.3^2 = 0.09).
constexpr double density_variation_limit = 0.1;
/// Mach number above which compressibility errors grow (the common incompressible limit).
constexpr double mach_limit = 0.3;

int check(const CheckOptions& o, const GlobalOptions&) {
    const Scene scene = load_scene(o.scene);
    const Physics& ph = scene.physics;
    const double cs = 1.0 / std::sqrt(3.0);
    const PlausibleRange range = plausible_range(scene);
    const double u = range.drive_speed, mach = u / cs;
    const glm::dvec3 g = ph.gravity;
    const double g_norm = std::sqrt(g.x * g.x + g.y * g.y + g.z * g.z);
    const double height = extent_along_gravity(scene);
    const double density_variation = std::exp(3.0 * g_norm * height) - 1.0;
    const int length = std::max({scene.cells.x, scene.cells.y, scene.cells.z});
    const double nu = ph.viscosity();

    fmt::print("{}: {}x{}x{} cells, {} tau {:.6g}\n", scene.name, scene.cells.x, scene.cells.y,
               scene.cells.z, collision_name(ph.collision), ph.tau);
    fmt::print("  tau - 0.5            {:.4g} (lattice viscosity {:.4g})\n", ph.tau - 0.5, nu);
    fmt::print(
        "  expected max |u|     {:.4g} (walls plus free fall over {:.0f} cells) against the "
        "sound speed c_s = {:.4f}: Mach {:.3f} (limit {} for incompressible flow, 1 unstable)\n",
        u, height, cs, mach, mach_limit);
    fmt::print(
        "  gravity x height     |g| H = {:.4g}: hydrostatic density range [1, {:.4g}], "
        "variation {:.3g} (limit {})\n",
        g_norm * height, 1.0 + density_variation, density_variation, density_variation_limit);
    const auto number = [](double v) {
        return std::isfinite(v) ? fmt::format("{:.4g}", v) : "inf";
    };
    fmt::print("  Reynolds (lattice)   U L / nu = {} (U = {:.4g}, L = {} cells)\n",
               number(u * length / nu), u, length);
    fmt::print("  Froude (lattice)     U / sqrt(|g| L) = {}\n",
               g_norm > 0 ? number(u / std::sqrt(g_norm * length)) : std::string("no gravity"));
    if (scene.units.given) {
        const UnitConversion& un = scene.units;
        const double gp = std::sqrt(glm::dot(un.gravity_m_s2, un.gravity_m_s2));
        fmt::print(
            "  Reynolds (physical)  U L / nu = {} (U = {:.4g} m/s, L = {:.4g} m, nu = "
            "{:.4g} m^2/s; lattice {} with U = {:.4g}, L = {})\n",
            number(un.velocity_m_s * un.domain_length_m / un.viscosity_m2_s), un.velocity_m_s,
            un.domain_length_m, un.viscosity_m2_s, number(un.lattice_velocity * scene.cells.x / nu),
            un.lattice_velocity, scene.cells.x);
        fmt::print("  Froude (physical)    U / sqrt(|g| L) = {}; dx = {:.4g} m, dt = {:.4g} s\n",
                   gp > 0 ? number(un.velocity_m_s / std::sqrt(gp * un.domain_length_m))
                          : std::string("no gravity"),
                   un.cell_size_m, un.time_step_s);
    } else {
        fmt::print("  (no physical units in the scene: lattice figures only)\n");
    }

    std::vector<std::string> warnings;
    if (ph.tau <= 0.5) warnings.push_back("tau <= 0.5: the viscosity is not positive");
    if (mach >= 1.0)
        warnings.push_back(fmt::format("the expected |u| {:.4g} reaches the sound speed", u));
    // Tight margins that need not fail: notes, not warnings.
    std::vector<std::string> notes;
    if (mach < 1.0 && mach > mach_limit)
        notes.push_back(
            fmt::format("Mach {:.3f} above {}: compressibility errors grow", mach, mach_limit));
    if (density_variation > density_variation_limit)
        notes.push_back(fmt::format("hydrostatic density variation {:.3g} above {}",
                                    density_variation, density_variation_limit));

    const bool have_map = std::filesystem::exists(o.map);
    if (have_map) {
        const std::vector<lbm::MapResult> map = lbm::read_map_csv(o.map);
        const lbm::MapPlacement p = lbm::place_on_map(scene, map);
        fmt::print("  on the map           like the map's {} scene at tau {:.6g}, {} {:.4g} ({})\n",
                   lbm::map_scene_name(p.scene), p.tau,
                   p.scene == lbm::MapScene::lid ? "lid speed" : "gravity at 20 cells", p.drive,
                   o.map);
        if (p.bounding) {
            const lbm::MapResult& r = *p.bounding;
            fmt::print("                       {}: {}", p.note, lbm::map_outcome_name(r.outcome));
            if (r.outcome == lbm::MapOutcome::unstable)
                fmt::print(" (exit 3 at step {} of {})", r.stopped_at, r.steps);
            else
                fmt::print(" (max |u| {:.3g}, mass drift {:.2e} over {} steps)", r.max_velocity,
                           r.max_mass_drift, r.steps);
            fmt::print("\n");
            if (r.outcome == lbm::MapOutcome::unstable)
                warnings.push_back("the stability map says this run will fail (unstable)");
            else if (r.outcome == lbm::MapOutcome::implausible)
                warnings.push_back(
                    "the stability map says this run leaves the plausible range (a finite "
                    "result that is not one; simulate --strict stops there)");
        } else {
            fmt::print("                       {}: off the map, rules of thumb only\n", p.note);
            if (p.tau < lbm::map_taus().front())
                warnings.push_back("tau below the map's smallest: expect it to fail");
        }
    } else {
        fmt::print("  on the map           no map at {}: rules of thumb only\n", o.map);
    }
    for (const std::string& n : notes) fmt::print("note: {}: {}\n", scene.name, n);
    for (const std::string& w : warnings) fmt::print("warning: {}: {}\n", scene.name, w);
    if (warnings.empty()) fmt::print("{}: no stability warnings\n", scene.name);
    return 0;
}

}  // namespace

void register_check(CLI::App& app, const GlobalOptions& global, CommandAction& action) {
    auto o = std::make_shared<CheckOptions>();
    CLI::App* sub = app.add_subcommand(
        "check", "print a scene's stability margins and where it sits on the stability map");
    sub->add_option("scene", o->scene, "scene file (JSON)")->required();
    sub->add_option("--map", o->map, "stability map CSV (default: golden/stability/map.csv)");
    sub->callback([o, &global, &action] { action = [o, &global] { return check(*o, global); }; });
}

}  // namespace lbmtrace::cli
