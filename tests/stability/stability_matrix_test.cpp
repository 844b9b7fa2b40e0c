// The stability matrix holds runs to their expected outcomes, taken from the committed stability
// map (golden/stability/map.csv, measured by `lbmtrace bench stability`):
// - a point inside the stable region (it and its neighbours along the drive axis stable) runs
//   to its last step with the mass drift within mass_bound and max |u| within the scene's
//   plausible bound (common/plausibility.h: twice the drive speed);
// - a point inside the unstable region stops with InstabilityError naming the step, the cell
//   and the values, at most detection_lag steps after the first state that holds a non-finite
//   value, rho <= 0 or a super-sonic |u| (found by scanning every step's snapshot here);
// - no snapshot ever holds NaN or inf: the last good state goes through write_snapshot and back,
//   and write_snapshot refuses the broken state when it holds one.
// A few extreme cases the map does not cover (a one-cell droplet, all-gas and all-liquid boxes)
// are held to the outcomes stated beside them.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <map>
#include <optional>
#include <regex>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "common/cell_flags.h"
#include "common/errors.h"
#include "common/plausibility.h"
#include "common/scene.h"
#include "common/vdb_io.h"
#include "reference/lbm/simulation.h"
#include "reference/lbm/stability_map.h"
#include "tests/support/scenes.h"

namespace lbmtrace {
namespace {

/// 10x the worst drift measured among the stable cases (2.2e-6, box16 all liquid, gravity 0.01).
constexpr double mass_bound = 2e-5;
/// The sweep checks every cell update for NaN, rho <= 0 and |u| > c_s; a bad value that the
/// cell conversion after the sweep makes is caught by the next step's sweep.
constexpr std::int64_t detection_lag = 1;

enum class Expect { stable, unstable };

struct Case {
    std::string name;
    Scene scene;
    int steps;
    Expect expect;
    std::optional<lbm::MapResult> from_map;  ///< the map row it comes from
};

/// One liquid cell: a sphere of radius 0.5 at the centre of cell (8, 8, 8) in a gas-filled,
/// walled 16^3 box, gravity along -y.
Scene one_cell_droplet(double gravity) {
    Scene s = test::box_scene(16, 16, 16, BoundaryType::wall);
    s.name = "droplet16";
    s.liquid.clear();
    s.physics.collision = CollisionModel::trt;
    s.physics.tau = 0.6;
    s.physics.gravity = {0.0, -gravity, 0.0};
    Shape sphere;
    sphere.kind = Shape::Kind::sphere;
    sphere.center = glm::dvec3(8.5);
    sphere.radius = 0.5;
    s.liquid.push_back(sphere);
    return s;
}

Scene closed_box(bool liquid, double gravity) {
    Scene s = test::box_scene(16, 16, 16, BoundaryType::wall);
    s.name = "box16";
    if (!liquid) s.liquid.clear();
    s.physics.collision = CollisionModel::trt;
    s.physics.tau = 0.6;
    s.physics.gravity = {0.0, -gravity, 0.0};
    return s;
}

/// Map rows whose neighbours along the drive axis (same scene, model and tau) share their
/// outcome: the inside of the stable and unstable regions, away from the edge.
bool inside_region(const std::vector<lbm::MapResult>& map, std::size_t k) {
    const lbm::MapResult& r = map[k];
    for (std::size_t j : {k - 1, k + 1}) {
        if (j >= map.size()) continue;
        const lbm::MapResult& n = map[j];
        if (n.point.scene != r.point.scene || n.point.collision != r.point.collision ||
            n.point.tau != r.point.tau)
            continue;
        if (n.outcome != r.outcome) return false;
    }
    return true;
}

/// Per map scene and model: the stable point inside the region with the largest drive times
/// the smallest tau - 0.5 margin (closest to the edge), and the unstable point inside with the
/// smallest drive; and one plain point of each kind (tau 1).
std::vector<Case> map_cases(const std::vector<lbm::MapResult>& map) {
    std::map<std::string, std::vector<std::size_t>> chosen;
    for (std::size_t k = 0; k < map.size(); ++k) {
        const lbm::MapResult& r = map[k];
        if (r.outcome == lbm::MapOutcome::implausible || !inside_region(map, k)) continue;
        const std::string group =
            fmt::format("{} {} {}", lbm::map_scene_name(r.point.scene),
                        collision_name(r.point.collision), lbm::map_outcome_name(r.outcome));
        auto& picks = chosen[group];
        if (picks.empty()) picks = {k, k};
        // picks[0]: nearest the edge; picks[1]: at tau 1.
        const lbm::MapResult& edge = map[picks[0]];
        const double score = r.point.drive / (r.point.tau - 0.5);
        const double edge_score = edge.point.drive / (edge.point.tau - 0.5);
        if (r.outcome == lbm::MapOutcome::stable ? score > edge_score : score < edge_score)
            picks[0] = k;
        if (r.point.tau == 1.0 && map[picks[1]].point.tau != 1.0) picks[1] = k;
    }
    std::vector<Case> out;
    for (const auto& [group, picks] : chosen)
        for (std::size_t pick = 0; pick < picks.size(); ++pick) {
            if (pick == 1 && picks[1] == picks[0]) break;
            const lbm::MapResult& r = map[picks[pick]];
            const bool stable = r.outcome == lbm::MapOutcome::stable;
            const std::string name =
                fmt::format("{} {} tau {} {} {}", lbm::map_scene_name(r.point.scene),
                            collision_name(r.point.collision), r.point.tau,
                            r.point.scene == lbm::MapScene::lid ? "u" : "g", r.point.drive);
            out.push_back({name, lbm::map_scene(r.point), r.steps,
                           stable ? Expect::stable : Expect::unstable, r});
        }
    return out;
}

std::vector<Case> extra_cases() {
    return {
        {"droplet16 one cell, gravity 1e-3", one_cell_droplet(1e-3), 400, Expect::stable, {}},
        {"box16 all liquid, gravity 1e-3", closed_box(true, 1e-3), 400, Expect::stable, {}},
        {"box16 all liquid, gravity 0.01", closed_box(true, 0.01), 400, Expect::stable, {}},
        {"box16 all gas, gravity 1e-3", closed_box(false, 1e-3), 400, Expect::stable, {}},
    };
}

/// NaNs or infinities among the float fields of a snapshot.
std::int64_t non_finite(const Snapshot& s) {
    std::int64_t n = 0;
    for (float v : s.fill) n += !std::isfinite(v);
    for (float v : s.density) n += !std::isfinite(v);
    for (const auto& v : s.velocity)
        for (float c : v) n += !std::isfinite(c);
    return n;
}

/// A snapshot that holds what the sweep must stop on: a non-finite value, or a liquid cell with
/// rho <= 0 or |u| above the lattice sound speed.
bool holds_unstable_value(const Snapshot& s) {
    if (non_finite(s) > 0) return true;
    for (std::int64_t i = 0; i < s.cells(); ++i) {
        const int type = s.flags[i] & lbm::cell_type_mask;
        if (type != lbm::cell_fluid && type != lbm::cell_interface) continue;
        const auto& u = s.velocity[i];
        if (!(s.density[i] > 0.0f) ||
            !(double(u[0]) * u[0] + double(u[1]) * u[1] + double(u[2]) * u[2] <= 1.0 / 3.0))
            return true;
    }
    return false;
}

/// A per-process scratch folder, removed at the end.
struct TempDir {
    std::filesystem::path path =
        std::filesystem::temp_directory_path() / fmt::format("lbmtrace_stability_{}", ::getpid());
    TempDir() { std::filesystem::create_directories(path); }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(path, ec);
    }
};

struct Outcome {
    bool unstable = false;
    std::int64_t step = 0;       ///< steps done when it stopped (or at the end)
    std::int64_t first_bad = 0;  ///< first step whose state holds an unstable value; 0: none
    std::string message;
    double max_drift = 0, max_velocity = 0, seconds = 0;
    std::int64_t nan_written = 0;  ///< non-finite values read back from written snapshots
    std::string broken_snapshot;   ///< what became of the snapshot of the stopped state
};

Outcome run_case(const Case& c, const std::filesystem::path& dir, int index) {
    Outcome o;
    const auto start = std::chrono::steady_clock::now();
    lbm::Simulation<float> sim(c.scene);
    Snapshot last_good = sim.snapshot();
    for (int i = 0; i < c.steps; ++i) {
        try {
            sim.step();
        } catch (const InstabilityError& e) {
            o.unstable = true;
            o.message = e.what();
            break;
        }
        last_good = sim.snapshot();
        if (o.first_bad == 0 && holds_unstable_value(last_good)) o.first_bad = sim.steps_done();
        const lbm::SimulationStats stats = sim.stats();
        o.max_drift = std::max(o.max_drift, std::abs(stats.mass_drift));
        o.max_velocity = std::max(o.max_velocity, stats.max_velocity);
    }
    o.step = sim.steps_done();

    // The last good state goes through the file and back.
    const std::filesystem::path good = dir / fmt::format("case{:02d}_good.vdb", index);
    try {
        write_snapshot(good, last_good);
        const Snapshot back = read_snapshot(good);
        o.nan_written += non_finite(back);
        EXPECT_EQ(back.cells(), last_good.cells()) << c.name;
        EXPECT_EQ(back.step, last_good.step) << c.name;
    } catch (const InstabilityError& e) {
        // Only a state past the first bad one may be refused; it must hold a NaN.
        EXPECT_GT(non_finite(last_good), 0) << c.name << ": refused a finite snapshot";
        EXPECT_GT(o.first_bad, 0) << c.name << ": " << e.what();
    }

    // The state the run stopped in: write_snapshot must refuse a NaN, or write finite values.
    if (o.unstable) {
        const Snapshot broken = sim.snapshot();
        if (o.first_bad == 0 && holds_unstable_value(broken)) o.first_bad = sim.steps_done();
        const std::int64_t bad = non_finite(broken);
        const std::filesystem::path path = dir / fmt::format("case{:02d}_broken.vdb", index);
        try {
            write_snapshot(path, broken);
            const Snapshot again = read_snapshot(path);
            o.nan_written += non_finite(again);
            o.broken_snapshot = fmt::format("written ({} non-finite in memory)", bad);
            EXPECT_EQ(bad, 0) << c.name << ": a snapshot with NaN was written";
        } catch (const InstabilityError& e) {
            o.broken_snapshot = fmt::format("refused ({} non-finite)", bad);
            EXPECT_GT(bad, 0) << c.name << ": refused a finite snapshot: " << e.what();
            EXPECT_FALSE(std::filesystem::exists(path)) << c.name << ": refused, yet written";
        }
    }
    o.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return o;
}

TEST(StabilityMatrix, EveryCaseMeetsItsExpectedOutcome) {
    const std::filesystem::path map_file = LBMTRACE_SOURCE_DIR "/golden/stability/map.csv";
    const std::vector<lbm::MapResult> map = lbm::read_map_csv(map_file);
    ASSERT_EQ(map.size(), lbm::map_cases().size())
        << map_file << " does not cover the map's grid: run lbmtrace bench stability";
    std::vector<Case> all = map_cases(map);
    const std::size_t from_map = all.size();
    for (Case& c : extra_cases()) all.push_back(std::move(c));

    const TempDir dir;
    const std::regex names_step(R"(at step (\d+))"),
        names_cell(R"(cell \(\d+, \d+, \d+\) \[\w+\]: rho = \S+, u = \(.*\), \|u\| = )");
    std::printf("%-34s %-8s %-18s %10s %8s %8s %6s  %s\n", "case (float)", "expect", "outcome",
                "max drift", "max|u|", "bound", "time", "map / lag / snapshot of stopped state");
    int stable = 0, unstable = 0;
    std::int64_t worst_lag = 0;
    double total = 0, worst_drift = 0, worst_speed_ratio = 0;
    for (std::size_t k = 0; k < all.size(); ++k) {
        const Case& c = all[k];
        Outcome o;
        try {
            o = run_case(c, dir.path, int(k));
        } catch (const std::exception& e) {
            ADD_FAILURE() << c.name << ": unexpected exception: " << e.what();
            continue;
        }
        total += o.seconds;
        const double speed_bound = plausible_range(c.scene).max_speed;
        const std::string outcome =
            o.unstable ? fmt::format("unstable at {}", o.step) : std::string("stable");
        std::string detail;
        if (c.from_map)
            detail = c.from_map->outcome == lbm::MapOutcome::unstable
                         ? fmt::format("map: unstable at {}", c.from_map->stopped_at)
                         : std::string("map: stable");
        if (o.unstable)
            detail += fmt::format(" / lag {} / {}", o.step - o.first_bad, o.broken_snapshot);
        std::printf("%-34s %-8s %-18s %10.2e %8.3g %8.3g %5.2fs  %s\n", c.name.c_str(),
                    c.expect == Expect::stable ? "stable" : "unstable", outcome.c_str(),
                    o.max_drift, o.max_velocity, speed_bound, o.seconds, detail.c_str());
        EXPECT_EQ(o.nan_written, 0) << c.name;
        if (c.expect == Expect::unstable) {
            ++unstable;
            ASSERT_TRUE(o.unstable) << c.name << ": expected to stop with InstabilityError";
            std::printf("    %s\n", o.message.c_str());
            std::smatch m;
            ASSERT_TRUE(std::regex_search(o.message, m, names_step))
                << c.name << ": the message names no step: " << o.message;
            EXPECT_EQ(std::stoll(m[1].str()), o.step) << c.name << ": " << o.message;
            EXPECT_TRUE(std::regex_search(o.message, names_cell))
                << c.name << ": the message names no cell and values: " << o.message;
            ASSERT_GT(o.first_bad, 0) << c.name << ": stopped, yet no state held a bad value";
            EXPECT_LE(o.step - o.first_bad, detection_lag)
                << c.name << ": stopped " << o.step - o.first_bad
                << " steps after the first unstable value";
            worst_lag = std::max(worst_lag, o.step - o.first_bad);
            // Bitwise the same for any thread count: the map's step, give or take a compiler.
            if (c.from_map) {
                EXPECT_NEAR(double(o.step), double(c.from_map->stopped_at),
                            std::max(5.0, 0.1 * double(c.from_map->stopped_at)))
                    << c.name;
            }
        } else {
            ++stable;
            EXPECT_FALSE(o.unstable) << c.name << ": " << o.message;
            EXPECT_EQ(o.step, c.steps) << c.name;
            EXPECT_EQ(o.first_bad, 0)
                << c.name << ": a state held a non-finite or super-sonic value";
            EXPECT_LE(o.max_drift, mass_bound) << c.name << " (stable: mass bound)";
            EXPECT_LE(o.max_velocity, speed_bound) << c.name << " (stable: velocity bound)";
            worst_drift = std::max(worst_drift, o.max_drift);
            if (speed_bound > 0)
                worst_speed_ratio = std::max(worst_speed_ratio, o.max_velocity / speed_bound);
        }
    }
    std::printf(
        "%zu cases (%zu from the map): %d stable, worst mass drift %.2e (bound %.0e, 10x the worst "
        "measured), worst max|u| "
        "%.2f of its plausible bound; %d unstable, worst detection lag %lld steps (bound %lld); "
        "%.1f s\n",
        all.size(), from_map, stable, worst_drift, mass_bound, worst_speed_ratio, unstable,
        static_cast<long long>(worst_lag), static_cast<long long>(detection_lag), total);
}

}  // namespace
}  // namespace lbmtrace
