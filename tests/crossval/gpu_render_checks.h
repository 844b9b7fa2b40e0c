#pragma once
// The checks that the GPU renderers (gpu::ClRenderer, gpu::GlRenderer) pass alike against the CPU
// reference, written once with the renderer as a parameter: the golden frames through
// `lbmtrace golden --check --backend B`, the caustic map photon by photon, and ray logs of 100
// pixels per golden trace frame. The bounds are derived where each check says.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "common/ray_log.h"
#include "common/render_settings.h"
#include "common/scene.h"
#include "common/timing.h"
#include "common/vdb_io.h"
#include "reference/render/liquid_intersector.h"
#include "reference/render/photon_map.h"
#include "reference/render/tracer.h"
#include "tests/support/cli.h"
#include "tools/lbmtrace/golden_frames.h"
#include "tools/lbmtrace/render_input.h"

namespace lbmtrace::test {

namespace fs = std::filesystem;

inline fs::path golden_dir(const std::string& scene) {
    return fs::path(LBMTRACE_SOURCE_DIR) / "golden" / scene;
}

/// The golden trace frames' (scene, step), for the parameterised ray log tests, and their names.
inline auto golden_trace_steps() {
    return ::testing::Values(
        std::pair{std::string("drop_splash"), 500}, std::pair{std::string("drop_splash"), 700},
        std::pair{std::string("dam_break"), 600}, std::pair{std::string("gas_bubble"), 600},
        std::pair{std::string("sphere"), 0});
}
inline std::string golden_step_name(
    const ::testing::TestParamInfo<std::pair<std::string, int>>& info) {
    return info.param.first + "_" + std::to_string(info.param.second);
}

/// Two renderers' caustic maps (photons taken by index and in reverse) are bitwise the same.
template <class Renderer>
void check_same_photon_map(const Renderer& first, const Renderer& second, const char* backend) {
    ASSERT_NE(first.caustic_map(), nullptr);
    ASSERT_NE(second.caustic_map(), nullptr);
    std::size_t differ = 0, lit = 0;
    for (std::size_t t = 0; t < first.caustic_map()->values().size(); ++t) {
        differ += first.caustic_map()->values()[t] != second.caustic_map()->values()[t];
        lit += first.caustic_map()->values()[t] != glm::dvec3(0.0);
    }
    std::printf("%s photons by index and reversed: %zu of %zu texels differ (%zu lit; bound 0)\n",
                backend, differ, first.caustic_map()->values().size(), lit);
    EXPECT_GT(lit, 0u);
    EXPECT_EQ(differ, 0u);
    EXPECT_EQ(first.photon_stats().on_floor, second.photon_stats().on_floor);
}

/// `lbmtrace golden --check --backend B SCENE` passes every frame it renders.
inline void check_golden_on(const std::string& backend, const std::string& scene,
                            const std::string& environment = "") {
    // The check's page (every frame against its gate; golden | new | difference for a failure)
    // in the build folder, named first when the check fails.
    const fs::path page = fs::absolute("golden-report") / (backend + "-" + scene);
    const CommandResult r = run_command(
        environment + std::string(LBMTRACE_BINARY) + " golden --check --backend " + backend + " " +
        scene + " --dir " + quoted(fs::path(LBMTRACE_SOURCE_DIR) / "golden") + " --report " +
        quoted(page));
    std::printf("exit %d, output:\n%s", r.status, r.output.c_str());
    EXPECT_EQ(r.status, 0) << "open " << (page / "index.html").string()
                           << " (every frame against its gate, golden | new | difference for "
                              "each failure)";
    EXPECT_NE(r.output.find("all frames pass"), std::string::npos);
    EXPECT_EQ(r.output.find("FAIL"), std::string::npos);
}

/// One golden step's scene, its trace-frame settings and its stored fill levels.
struct GoldenStep {
    Scene scene;
    RenderSettings settings;
    render::Volume<float> volume;
};

inline GoldenStep golden_step(const std::string& name, int step) {
    const fs::path dir = golden_dir(name);
    GoldenStep out{load_scene(dir / "scene.json"), {}, {}};
    out.settings = cli::golden_frame_settings(out.scene, cli::frame_kinds().front());  // trace
    const fs::path volume = dir / ("volume_" + std::to_string(step) + ".vdb");
    out.volume =
        cli::liquid_volume<float>(out.scene, out.settings, read_snapshot(volume), volume.string());
    return out;
}

template <class Renderer>
void check_caustic_map_photon_by_photon(const char* backend) {
    // Photon i draws the same random numbers on both sides (splitmix64 seeded with i; the
    // device's uniforms are the reference's truncated to 24 bits), so the port and the reference
    // in float follow the same paths but where a float rounding decides otherwise (a Russian
    // roulette draw within 2^-24 of R, a grazing hit). A sample of photons is compared path by
    // path, and the maps texel by texel.
    const GoldenStep g = golden_step("drop_splash", 500);
    ASSERT_TRUE(g.settings.with_caustics());
    const render::LiquidVolumeIntersector<float> liquid(
        render::Volume<float>(g.volume), g.settings.volume, float(g.settings.tracer.iso),
        g.settings.tracer.normals);
    Stopwatch reference_watch;
    render::PhotonStats ref_stats;
    const render::CausticMap ref = render::build_photon_map(g.settings, liquid, &ref_stats);
    const double reference_seconds = reference_watch.seconds();
    Renderer renderer(g.settings, g.volume.values());
    ASSERT_NE(renderer.caustic_map(), nullptr) << backend;
    const render::CausticMap& cl = *renderer.caustic_map();
    const render::PhotonStats& cl_stats = renderer.photon_stats();
    ASSERT_EQ(cl.texels(), ref.texels()) << backend;

    const std::int64_t total = g.settings.caustics.photons, sample = 16384;
    std::vector<std::int64_t> indices;
    for (std::int64_t k = 0; k < sample; ++k) indices.push_back(k * (total / sample) + k % 7);
    const std::vector<render::PhotonRecord> r =
        render::record_photons<float>(g.settings, liquid, indices);
    const std::vector<render::PhotonRecord> c = renderer.record_photons(indices);
    std::int64_t parted = 0, deposited = 0, hit = 0;
    double hit_error = 0, deposit_error = 0, power_error = 0;
    const double scale = g.settings.volume.cell_size;  // positions in cells
    for (std::size_t k = 0; k < indices.size(); ++k) {
        if (r[k].outcome != c[k].outcome || r[k].liquid_hits != c[k].liquid_hits) {
            ++parted;
            continue;
        }
        if (r[k].liquid_hits > 0) {
            ++hit;
            const glm::dvec3 d = r[k].first_liquid_hit - c[k].first_liquid_hit;
            hit_error = std::max(hit_error, glm::length(d) / scale);
        }
        if (r[k].outcome == render::PhotonRecord::deposited) {
            ++deposited;
            deposit_error =
                std::max(deposit_error, std::hypot(r[k].x - c[k].x, r[k].z - c[k].z) / scale);
            for (int ch = 0; ch < 3; ++ch)
                if (r[k].power[ch] > 0)
                    power_error = std::max(
                        power_error, std::abs(c[k].power[ch] - r[k].power[ch]) / r[k].power[ch]);
        }
    }
    double diff2 = 0, signal2 = 0;
    int lit = 0;
    for (int j = 0; j < ref.texels().y; ++j)
        for (int i = 0; i < ref.texels().x; ++i) {
            const double e_ref = ref.at(i, j).x, e_cl = cl.at(i, j).x;
            if (!(e_ref > 0 || e_cl > 0)) continue;
            ++lit;
            diff2 += (e_ref - e_cl) * (e_ref - e_cl);
            signal2 += e_ref * e_ref;
        }
    ASSERT_GT(lit, 0) << backend;
    const double relative_rms = std::sqrt(diff2 / signal2);
    const double parted_share = double(parted) / double(sample);
    // Bounds: 10x what this comparison measured on PoCL (2026-12-16, 16384 photons): first
    // hit within 0.0281 cells, deposit within 0.0634 cells (both the worst photon: a grazing
    // hit moves the float root along the ray), power within 1.15e-3 relative, map 7.26e-4
    // relative RMS. No path parted (0 of 16384); the bound allows 16 (1e-3), a margin for
    // devices whose float rounding decides a grazing hit or a roulette draw the other way.
    const double parted_bound = 1e-3, hit_bound = 0.28, deposit_bound = 0.63, power_bound = 1.2e-2,
                 map_bound = 7.3e-3;
    std::printf(
        "caustic map, drop_splash step 500, %lld photons (reference float against %s):\n"
        "  through the box %lld / %lld, on the floor %lld / %lld\n"
        "  %lld sampled photons: paths parted %lld (share %.3g, bound %.3g); of the rest %lld "
        "met the liquid, first hit within %.3g cells (bound %.3g); %lld deposited, within %.3g "
        "cells (bound %.3g), power within %.3g relative (bound %.3g)\n"
        "  maps: relative texel RMS difference %.3g over %d lit texels (bound %.3g)\n"
        "  build: reference %.0f ms, %s %.0f ms\n",
        (long long)total, backend, (long long)ref_stats.through_box,
        (long long)cl_stats.through_box, (long long)ref_stats.on_floor,
        (long long)cl_stats.on_floor, (long long)sample, (long long)parted, parted_share,
        parted_bound, (long long)hit, hit_error, hit_bound, (long long)deposited, deposit_error,
        deposit_bound, power_error, power_bound, relative_rms, lit, map_bound,
        reference_seconds * 1e3, backend, cl_stats.seconds * 1e3);
    EXPECT_GT(hit, sample / 10);
    EXPECT_GT(deposited, sample / 20);
    EXPECT_LE(parted_share, parted_bound);
    EXPECT_LE(hit_error, hit_bound);
    EXPECT_LE(deposit_error, deposit_bound);
    EXPECT_LE(power_error, power_bound);
    EXPECT_LE(relative_rms, map_bound);
}

template <class Renderer>
void check_ray_logs(const std::string& name, int step, const char* backend) {
    GoldenStep g = golden_step(name, step);
    // t within 10x the largest difference PoCL measured on the frame, 2026-12-16 (drop_splash
    // 500 7.63e-6, 700 3.86e-5, dam_break 6.61e-6, gas_bubble 6.07e-6, sphere 3.65e-6 cells), at
    // most 1e-4 cells (the bound before, for every frame).
    const double measured = name == "drop_splash"  ? (step == 500 ? 7.63e-6 : 3.86e-5)
                            : name == "dam_break"  ? 6.61e-6
                            : name == "gas_bubble" ? 6.07e-6
                                                   : 3.65e-6;
    const double tolerance = std::min(1e-4, 10.0 * measured) * g.settings.volume.cell_size;
    Renderer device(g.settings, g.volume.values());
    const render::Tracer<float> tracer(g.settings, render::Volume<float>(g.volume));
    const int w = g.settings.camera.width, h = g.settings.camera.height;
    int agree = 0, pixels = 0;
    std::size_t events = 0, skipped = 0;
    double max_dt = 0;
    const auto line = [](const std::vector<RayEvent>& e, std::size_t k) {
        return k < e.size() ? format_ray_event(e[k]) : std::string("(end of log)");
    };
    for (int row = 0; row < 10; ++row)
        for (int column = 0; column < 10; ++column) {
            const int px = (2 * column + 1) * w / 20, py = (2 * row + 1) * h / 20;
            const RayRecording ref = tracer.record(px, py, 0);
            const RayRecording cl = device.record(px, py, 0);
            const RayLogComparison c = compare_ray_logs(ref.events, cl.events, tolerance);
            ++pixels;
            events += c.matched;
            skipped += c.skipped;
            max_dt = std::max(max_dt, c.max_t_difference);
            if (c.agree) {
                ++agree;
                continue;
            }
            ADD_FAILURE() << name << " step " << step << " pixel (" << px << ", " << py
                          << "): the logs part at reference event " << c.first << ", " << backend
                          << " event " << c.second << ": " << c.reason
                          << "\n  reference: " << line(ref.events, c.first) << "\n  " << backend
                          << ":    " << line(cl.events, c.second)
                          << "\n  (lbmtrace ray --backend both --precision float shows both logs)";
        }
    std::printf(
        "%s step %d on %s: %d of %d pixels follow the reference's path (%zu events alike: kinds, "
        "levels, dual cells, roots, hits; %zu equivalent ones skipped), largest t difference "
        "%.3g (bound %.3g)\n",
        name.c_str(), step, backend, agree, pixels, events, skipped, max_dt, tolerance);
    EXPECT_EQ(agree, pixels);
}

}  // namespace lbmtrace::test
