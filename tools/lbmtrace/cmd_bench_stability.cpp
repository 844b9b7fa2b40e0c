// lbmtrace bench stability: measures the stability map (reference/lbm/stability_map.h) and
// writes it as map.csv and map.svg (default: golden/stability/ in the source tree). The points
// run in parallel over the threads; each result is the same for any thread count.
#include <algorithm>
#include <filesystem>
#include <map>
#include <memory>
#include <vector>

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include "common/timing.h"
#include "reference/lbm/stability_map.h"
#include "tools/lbmtrace/commands.h"

namespace lbmtrace::cli {

namespace {

struct StabilityBenchOptions {
    std::string out = std::string(LBMTRACE_SOURCE_DIR) + "/golden/stability";
};

int bench_stability(const StabilityBenchOptions& o, const GlobalOptions& g) {
    const std::vector<lbm::MapCase> cases = lbm::map_cases();
    if (!g.quiet)
        fmt::print("lbmtrace bench stability: {} points (lid {} steps, drop {} steps, float)\n",
                   cases.size(), lbm::map_steps(lbm::MapScene::lid),
                   lbm::map_steps(lbm::MapScene::drop));
    std::vector<lbm::MapResult> rows(cases.size());
    Stopwatch watch;
    tbb::parallel_for(std::size_t(0), cases.size(),
                      [&](std::size_t k) { rows[k] = lbm::run_map_case(cases[k]); });
    const double seconds = watch.seconds();

    std::filesystem::create_directories(o.out);
    const std::filesystem::path csv = std::filesystem::path(o.out) / "map.csv";
    const std::filesystem::path svg = std::filesystem::path(o.out) / "map.svg";
    lbm::write_map_csv(csv, rows);
    lbm::write_map_svg(svg, rows);
    if (g.quiet) return 0;

    // Per scene, model and tau: the largest drive of the stable run from the smallest drive up.
    fmt::print("largest drive stable from below (- : none), by tau:\n{:<18}", "");
    for (double tau : lbm::map_taus()) fmt::print(" {:>7}", tau);
    fmt::print("\n");
    int counts[3] = {0, 0, 0};
    for (lbm::MapScene scene : {lbm::MapScene::lid, lbm::MapScene::drop})
        for (CollisionModel model :
             {CollisionModel::bgk, CollisionModel::trt, CollisionModel::smagorinsky}) {
            fmt::print("{:<18}",
                       fmt::format("{} {}", lbm::map_scene_name(scene), collision_name(model)));
            for (double tau : lbm::map_taus()) {
                double largest = 0;
                bool broken = false;
                for (const lbm::MapResult& r : rows)
                    if (r.point.scene == scene && r.point.collision == model &&
                        r.point.tau == tau && !broken) {
                        if (r.outcome == lbm::MapOutcome::stable)
                            largest = r.point.drive;
                        else
                            broken = true;
                    }
                fmt::print(" {:>7}", largest > 0 ? fmt::format("{:g}", largest) : "-");
            }
            fmt::print("\n");
        }
    for (const lbm::MapResult& r : rows) ++counts[int(r.outcome)];
    fmt::print(
        "{} stable, {} implausible (finite garbage), {} unstable; {:.1f} s\nwrote {}\nwrote {}\n",
        counts[0], counts[1], counts[2], seconds, csv.string(), svg.string());
    return 0;
}

}  // namespace

void register_bench_stability(CLI::App& bench, const GlobalOptions& global, CommandAction& action) {
    auto o = std::make_shared<StabilityBenchOptions>();
    CLI::App* sub = bench.add_subcommand(
        "stability",
        "measure the stability map (model x tau x lid speed / gravity) into CSV + SVG");
    sub->add_option("--out", o->out, "folder for map.csv and map.svg (default: golden/stability)");
    sub->fallthrough();
    sub->callback(
        [o, &global, &action] { action = [o, &global] { return bench_stability(*o, global); }; });
}

}  // namespace lbmtrace::cli
