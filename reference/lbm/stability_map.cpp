#include "reference/lbm/stability_map.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include <fmt/format.h>

#include "common/atomic_file.h"
#include "common/errors.h"
#include "reference/lbm/simulation.h"

namespace lbmtrace::lbm {

const std::vector<double>& map_taus() {
    static const std::vector<double> taus = {0.5001, 0.501, 0.505, 0.51, 0.55, 0.6,
                                             0.8,    1.0,   1.5,   2.0,  3.0};
    return taus;
}

const std::vector<double>& map_lid_speeds() {
    static const std::vector<double> speeds = {0.02, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
    return speeds;
}

const std::vector<double>& map_gravities() {
    static const std::vector<double> gravities = {1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 2e-2, 5e-2};
    return gravities;
}

int map_steps(MapScene scene) {
    return scene == MapScene::lid ? 600 : 400;
}
int map_size(MapScene scene) {
    return scene == MapScene::lid ? 24 : 20;
}

const char* map_scene_name(MapScene scene) {
    return scene == MapScene::lid ? "lid" : "drop";
}

const char* map_outcome_name(MapOutcome outcome) {
    switch (outcome) {
        case MapOutcome::stable:
            return "stable";
        case MapOutcome::implausible:
            return "implausible";
        case MapOutcome::unstable:
            return "unstable";
    }
    return "unknown";
}

std::vector<MapCase> map_cases() {
    std::vector<MapCase> out;
    for (MapScene scene : {MapScene::lid, MapScene::drop})
        for (CollisionModel model :
             {CollisionModel::bgk, CollisionModel::trt, CollisionModel::smagorinsky})
            for (double tau : map_taus())
                for (double drive : scene == MapScene::lid ? map_lid_speeds() : map_gravities())
                    out.push_back({scene, model, tau, drive});
    return out;
}

namespace {

Shape box(glm::dvec3 min, glm::dvec3 max) {
    Shape s;
    s.kind = Shape::Kind::box;
    s.min = min;
    s.max = max;
    return s;
}

}  // namespace

Scene map_scene(const MapCase& point) {
    Scene s;
    const int n = map_size(point.scene);
    s.physics.collision = point.collision;
    s.physics.tau = point.tau;
    if (point.scene == MapScene::lid) {
        s.name = fmt::format("lid{}", n);
        s.cells = {n, n, 1};
        s.faces[3].type = BoundaryType::moving_wall;
        s.faces[3].velocity = {point.drive, 0.0, 0.0};
        s.faces[4].type = s.faces[5].type = BoundaryType::periodic;
        s.liquid.push_back(box(glm::dvec3(-1.0), glm::dvec3(n + 1.0, n + 1.0, 2.0)));
    } else {
        s.name = fmt::format("drop{}", n);
        s.cells = {n, n, n};
        s.liquid.push_back(box(glm::dvec3(-1.0), glm::dvec3(n + 1.0, 5.0, n + 1.0)));
        Shape drop;
        drop.kind = Shape::Kind::sphere;
        drop.center = glm::dvec3(0.5 * n, 13.0, 0.5 * n);
        drop.radius = 3.0;
        s.liquid.push_back(drop);
        s.physics.gravity = {0.0, -point.drive, 0.0};
    }
    s.steps = map_steps(point.scene);
    s.output_every = s.steps;
    return s;
}

MapResult run_map_case(const MapCase& point, int steps) {
    MapResult r;
    r.point = point;
    r.steps = steps > 0 ? steps : map_steps(point.scene);
    Simulation<float> sim(map_scene(point));
    for (int i = 0; i < r.steps; ++i) {
        try {
            sim.step();
        } catch (const InstabilityError& e) {
            r.outcome = MapOutcome::unstable;
            r.stopped_at = sim.steps_done();
            r.message = e.what();
            return r;
        }
        if (r.first_implausible == 0 && sim.implausible_steps() > 0)
            r.first_implausible = sim.steps_done();
        const SimulationStats stats = sim.stats();
        r.max_velocity = std::max(r.max_velocity, stats.max_velocity);
        r.max_mass_drift = std::max(r.max_mass_drift, std::abs(stats.mass_drift));
    }
    r.stopped_at = sim.steps_done();
    r.outcome = r.first_implausible > 0 ? MapOutcome::implausible : MapOutcome::stable;
    return r;
}

// --- CSV ---------------------------------------------------------------------------------------

namespace {

constexpr const char* csv_header =
    "scene,collision,tau,drive,steps,outcome,stopped_at,first_implausible,max_velocity,"
    "max_mass_drift";

CollisionModel collision_from(const std::string& name, const std::string& where) {
    for (CollisionModel m : {CollisionModel::bgk, CollisionModel::trt, CollisionModel::smagorinsky})
        if (name == collision_name(m)) return m;
    throw InputError(
        fmt::format("{}: collision '{}', expected bgk, trt or smagorinsky", where, name));
}

}  // namespace

void write_map_csv(const std::filesystem::path& file, const std::vector<MapResult>& rows) {
    std::string text = std::string(csv_header) + "\n";
    for (const MapResult& r : rows)
        text += fmt::format("{},{},{},{},{},{},{},{},{:.6g},{:.3e}\n",
                            map_scene_name(r.point.scene), collision_name(r.point.collision),
                            r.point.tau, r.point.drive, r.steps, map_outcome_name(r.outcome),
                            r.stopped_at, r.first_implausible, r.max_velocity, r.max_mass_drift);
    write_file_atomically(file, text);
}

std::vector<MapResult> read_map_csv(const std::filesystem::path& file) {
    std::ifstream in(file);
    if (!in) throw InputError(fmt::format("{}: cannot read the stability map", file.string()));
    std::string line;
    std::getline(in, line);
    if (line != csv_header)
        throw InputError(
            fmt::format("{}: line 1: header '{}', expected '{}'", file.string(), line, csv_header));
    std::vector<MapResult> rows;
    for (int number = 2; std::getline(in, line); ++number) {
        if (line.empty()) continue;
        const std::string where = fmt::format("{}: line {}", file.string(), number);
        std::vector<std::string> field;
        std::stringstream fields(line);
        for (std::string f; std::getline(fields, f, ',');) field.push_back(f);
        if (field.size() != 10)
            throw InputError(fmt::format("{}: {} fields, expected 10", where, field.size()));
        MapResult r;
        try {
            if (field[0] == "lid")
                r.point.scene = MapScene::lid;
            else if (field[0] == "drop")
                r.point.scene = MapScene::drop;
            else
                throw InputError(
                    fmt::format("{}: scene '{}', expected lid or drop", where, field[0]));
            r.point.collision = collision_from(field[1], where);
            r.point.tau = std::stod(field[2]);
            r.point.drive = std::stod(field[3]);
            r.steps = std::stoi(field[4]);
            if (field[5] == "stable")
                r.outcome = MapOutcome::stable;
            else if (field[5] == "implausible")
                r.outcome = MapOutcome::implausible;
            else if (field[5] == "unstable")
                r.outcome = MapOutcome::unstable;
            else
                throw InputError(fmt::format(
                    "{}: outcome '{}', expected stable, implausible or unstable", where, field[5]));
            r.stopped_at = std::stoll(field[6]);
            r.first_implausible = std::stoll(field[7]);
            r.max_velocity = std::stod(field[8]);
            r.max_mass_drift = std::stod(field[9]);
        } catch (const std::logic_error& e) {  // stod / stoi on a non-number
            throw InputError(fmt::format("{}: not a number ({})", where, e.what()));
        }
        rows.push_back(r);
    }
    return rows;
}

// --- SVG ---------------------------------------------------------------------------------------

void write_map_svg(const std::filesystem::path& file, const std::vector<MapResult>& rows) {
    const int cell = 22, left = 58, top = 40, gap = 40;
    const int columns = int(map_taus().size());
    const int panel_w = columns * cell, panel_h = int(map_lid_speeds().size()) * cell;
    const int width = left + 3 * (panel_w + gap), height = 2 * (panel_h + top + gap) + 30;
    std::string svg = fmt::format(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" "
        "font-family=\"sans-serif\" font-size=\"10\">\n<rect width=\"100%\" height=\"100%\" "
        "fill=\"white\"/>\n",
        width, height);
    const char* models[] = {"bgk", "trt", "smagorinsky"};
    for (int s = 0; s < 2; ++s) {
        const MapScene scene = s == 0 ? MapScene::lid : MapScene::drop;
        const std::vector<double>& drives = s == 0 ? map_lid_speeds() : map_gravities();
        const int y0 = top + s * (panel_h + top + gap);
        for (int m = 0; m < 3; ++m) {
            const int x0 = left + m * (panel_w + gap);
            svg += fmt::format(
                "<text x=\"{}\" y=\"{}\" font-size=\"12\">{} {}</text>\n", x0, y0 - 8,
                s == 0 ? "lid cavity 24x24x1, lid speed" : "drop into pool 20^3, gravity",
                models[m]);
            for (std::size_t d = 0; d < drives.size(); ++d) {
                const int y = y0 + int(drives.size() - 1 - d) * cell;
                if (m == 0)
                    svg += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"end\">{}</text>\n",
                                       x0 - 4, y + 15, drives[d]);
                for (int t = 0; t < columns; ++t) {
                    const double tau = map_taus()[t];
                    const char* colour = "#dddddd";  // not measured
                    for (const MapResult& r : rows)
                        if (r.point.scene == scene &&
                            std::string(models[m]) == collision_name(r.point.collision) &&
                            r.point.tau == tau && r.point.drive == drives[d])
                            colour = r.outcome == MapOutcome::stable        ? "#4caf50"
                                     : r.outcome == MapOutcome::implausible ? "#ffb300"
                                                                            : "#e53935";
                    svg += fmt::format(
                        "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"{}\" "
                        "stroke=\"white\"/>\n",
                        x0 + t * cell, y, cell, cell, colour);
                }
            }
            const int yb = y0 + int(drives.size()) * cell;
            for (int t = 0; t < columns; ++t)
                svg += fmt::format(
                    "<text x=\"{}\" y=\"{}\" transform=\"rotate(60 {} {})\">{}</text>\n",
                    x0 + t * cell + 6, yb + 8, x0 + t * cell + 6, yb + 8, map_taus()[t]);
            svg += fmt::format("<text x=\"{}\" y=\"{}\">tau</text>\n", x0 + panel_w + 4, yb + 12);
        }
    }
    svg += fmt::format(
        "<text x=\"{}\" y=\"{}\" font-size=\"11\"><tspan fill=\"#4caf50\">&#9632; stable</tspan> "
        "<tspan fill=\"#ffb300\">&#9632; finite but implausible (garbage)</tspan> <tspan "
        "fill=\"#e53935\">&#9632; unstable (exit 3)</tspan></text>\n</svg>\n",
        left, height - 10);
    write_file_atomically(file, svg);
}

// --- placement ---------------------------------------------------------------------------------

MapPlacement place_on_map(const Scene& scene, const std::vector<MapResult>& map) {
    MapPlacement p;
    const double lid = fastest_wall_speed(scene);
    const glm::dvec3 g = scene.physics.gravity;
    const double g_norm = std::sqrt(g.x * g.x + g.y * g.y + g.z * g.z);
    p.tau = scene.physics.tau;
    if (g_norm > 0 || lid == 0.0) {
        p.scene = MapScene::drop;
        const double height = g_norm > 0
                                  ? (std::abs(g.x) * scene.cells.x + std::abs(g.y) * scene.cells.y +
                                     std::abs(g.z) * scene.cells.z) /
                                        g_norm
                                  : 0.0;
        p.drive = g_norm * height / map_size(MapScene::drop);
    } else {
        p.scene = MapScene::lid;
        p.drive = lid;
    }
    const std::vector<double>& drives =
        p.scene == MapScene::lid ? map_lid_speeds() : map_gravities();
    const auto& taus = map_taus();
    if (p.tau < taus.front()) {
        p.note = fmt::format("tau {:.6g} is below the map's smallest, {}", p.tau, taus.front());
        return p;
    }
    if (p.drive > drives.back()) {
        p.note =
            fmt::format("the drive {:.4g} is beyond the map's largest, {}", p.drive, drives.back());
        return p;
    }
    const double tau = *std::prev(std::upper_bound(taus.begin(), taus.end(), p.tau));
    const double drive = *std::lower_bound(drives.begin(), drives.end(), p.drive);
    for (const MapResult& r : map)
        if (r.point.scene == p.scene && r.point.collision == scene.physics.collision &&
            r.point.tau == tau && r.point.drive == drive)
            p.bounding = r;
    p.note = p.bounding
                 ? fmt::format("bounded by the map point {} {} tau {} {} {}",
                               map_scene_name(p.scene), collision_name(scene.physics.collision),
                               tau, p.scene == MapScene::lid ? "lid speed" : "gravity", drive)
                 : std::string("the map has no such point");
    return p;
}

}  // namespace lbmtrace::lbm
