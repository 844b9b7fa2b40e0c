// Lean equals full (DESIGN.md, "The pipeline and what a scene leaves out"): for each stage the
// planner leaves out of some scene, the lean run's output is bitwise the output of the run with
// every stage on (--full-pipeline). Each case first checks that the plans differ in the stage
// it is about (otherwise the comparison proves nothing), then compares every value's bits:
// snapshots (fill, density, velocity, flags) and the stats mass for the simulation, the frame's
// pixels for the renderer. Small on purpose: 16^3 grids, tens of steps, 24x24 frames.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "common/planner.h"
#include "common/render_settings.h"
#include "common/scene.h"
#include "common/vdb_io.h"
#include "reference/lbm/simulation.h"
#include "reference/render/tracer.h"
#include "reference/render/volume.h"
#include "tests/support/bitwise.h"
#include "tests/support/scenes.h"

namespace lbmtrace {
namespace {

using test::differing;

struct Runs {
    SimulationPlan lean, full;
};

/// Runs `scene` lean and full for `steps` steps and requires bitwise the same snapshot and
/// mass; returns both plans.
template <class T>
Runs lean_equals_full(const Scene& scene, int steps) {
    lbm::SimulationOptions forced;
    forced.full_pipeline = true;
    lbm::Simulation<T> lean(scene);
    lbm::Simulation<T> full(scene, forced);
    lean.advance(steps);
    full.advance(steps);
    const Snapshot a = lean.snapshot(), b = full.snapshot();
    const std::int64_t fill = differing(a.fill, b.fill), density = differing(a.density, b.density),
                       velocity = differing(a.velocity, b.velocity),
                       flags = differing(a.flags, b.flags);
    const double mass_a = lean.stats().mass, mass_b = full.stats().mass;
    std::printf(
        "%s (%s), %d steps: cells differing lean vs full: fill %lld, density %lld, velocity "
        "%lld, flags %lld (bound 0); mass %.17g vs %.17g; max |u| %.3g\n",
        scene.name.c_str(), sizeof(T) == 4 ? "float" : "double", steps, (long long)fill,
        (long long)density, (long long)velocity, (long long)flags, mass_a, mass_b,
        lean.stats().max_velocity);
    EXPECT_EQ(fill, 0);
    EXPECT_EQ(density, 0);
    EXPECT_EQ(velocity, 0);
    EXPECT_EQ(flags, 0);
    EXPECT_EQ(std::memcmp(&mass_a, &mass_b, sizeof(double)), 0);
    // Something moved: a run at rest would equal anything.
    EXPECT_GT(lean.stats().max_velocity, 1e-4);
    return {lean.plan(), full.plan()};
}

/// A lid-driven box without gas or gravity, walls all round: the plan leaves out the
/// free-surface sweeps, the force, the hydrostatic start, the periodic exchange and bubbles.
Scene lid_box() {
    Scene s = test::box_scene(16, 16, 16, BoundaryType::wall);
    s.name = "lid_box";
    s.faces[3].type = BoundaryType::moving_wall;  // y+
    s.faces[3].velocity = glm::dvec3(0.08, 0.0, 0.0);
    return s;
}

TEST(FullPipeline, PlainPathEqualsTheFreeSurfacePathWithAZeroForce) {
    const Scene scene = lid_box();
    for (int pass = 0; pass < 2; ++pass) {
        const Runs r =
            pass == 0 ? lean_equals_full<float>(scene, 60) : lean_equals_full<double>(scene, 30);
        EXPECT_FALSE(r.lean.free_surface);
        EXPECT_FALSE(r.lean.force);
        EXPECT_FALSE(r.lean.hydrostatic);
        EXPECT_FALSE(r.lean.periodic_exchange);
        EXPECT_FALSE(r.lean.bubbles);
        EXPECT_TRUE(r.full.free_surface);
        EXPECT_TRUE(r.full.force);
        EXPECT_TRUE(r.full.hydrostatic);
        EXPECT_TRUE(r.full.periodic_exchange);
        EXPECT_TRUE(r.full.bubbles);
    }
}

/// Liquid below gas with the lid at the bottom (no gravity): free surface, no force, no
/// hydrostatic start; the gas is enclosed (no gravity, no atmosphere), so bubbles run in both.
TEST(FullPipeline, FreeSurfaceWithoutGravityEqualsAZeroForceAndAFlatStart) {
    Scene scene = test::box_scene(16, 16, 16, BoundaryType::wall, 7.5);
    scene.name = "stirred_layer";
    scene.faces[2].type = BoundaryType::moving_wall;  // y-
    scene.faces[2].velocity = glm::dvec3(0.08, 0.0, 0.0);
    const Runs r = lean_equals_full<float>(scene, 60);
    EXPECT_TRUE(r.lean.free_surface);
    EXPECT_FALSE(r.lean.force);
    EXPECT_FALSE(r.lean.hydrostatic);
    EXPECT_TRUE(r.full.force);
    EXPECT_TRUE(r.full.hydrostatic);
}

/// A small dam break under gravity, open at the top: every gas region is the atmosphere, so
/// the plan leaves the bubble tracking out; forced on, it holds every region at rho_G = 1.
TEST(FullPipeline, OpenGasEqualsBubbleTracking) {
    Scene scene = test::box_scene(16, 16, 16, BoundaryType::wall);
    scene.name = "small_dam";
    scene.liquid[0].max = glm::dvec3(6.0, 10.0, 17.0);
    scene.physics.gravity = glm::dvec3(0.0, -2e-4, 0.0);
    const Runs r = lean_equals_full<float>(scene, 80);
    EXPECT_TRUE(r.lean.free_surface);
    EXPECT_FALSE(r.lean.bubbles);
    EXPECT_FALSE(r.lean.periodic_exchange);
    EXPECT_TRUE(r.full.bubbles);
    EXPECT_TRUE(r.full.periodic_exchange);
}

// Rendering

/// Fill levels of a sphere of radius 5 at the centre of a 16^3 volume.
std::vector<float> sphere_fill() {
    std::vector<float> fill(16 * 16 * 16);
    for (int z = 0; z < 16; ++z)
        for (int y = 0; y < 16; ++y)
            for (int x = 0; x < 16; ++x) {
                const double d =
                    std::sqrt((x + 0.5 - 8) * (x + 0.5 - 8) + (y + 0.5 - 7) * (y + 0.5 - 7) +
                              (z + 0.5 - 8) * (z + 0.5 - 8)) -
                    5.0;
                fill[std::size_t((z * 16 + y) * 16 + x)] = float(std::clamp(0.5 - d, 0.0, 1.0));
            }
    return fill;
}

struct Frames {
    RenderPlan lean, full;
    render::RenderStats lean_stats, full_stats;
    bool full_has_min_max = false, lean_has_min_max = false;
    bool full_has_photon_map = false;
};

/// Renders the sphere with `render` (merged into a small camera) lean and full and requires
/// bitwise the same pixels.
Frames frames_equal(const std::string& what, nlohmann::json render) {
    render["camera"] = {{"width", 24}, {"height", 24}};
    RenderSettings lean_settings = test::render_settings_for(glm::ivec3(16), render);
    RenderSettings full_settings = lean_settings;
    full_settings.full_pipeline = true;
    const std::vector<float> fill = sphere_fill();
    const auto volume = [&] {
        return std::optional<render::Volume<float>>(
            render::Volume<float>(glm::ivec3(16), std::span<const float>(fill)));
    };
    const render::Tracer<float> lean(lean_settings, volume());
    const render::Tracer<float> full(full_settings, volume());
    Frames out;
    const Image a = lean.render(&out.lean_stats), b = full.render(&out.full_stats);
    const std::int64_t pixels = differing(a.pixels, b.pixels);
    double sum = 0;
    for (float v : a.pixels) sum += v;
    std::printf(
        "%s: %zu values, %lld differ lean vs full (bound 0); mean %.4f; shadow rays %lld "
        "vs %lld\n",
        what.c_str(), a.pixels.size(), (long long)pixels, sum / double(a.pixels.size()),
        (long long)out.lean_stats.rays.shadow, (long long)out.full_stats.rays.shadow);
    EXPECT_EQ(pixels, 0) << what;
    EXPECT_GT(sum, 0.0) << what;
    out.lean = plan_render(lean_settings, true, false);
    out.full = plan_render(full_settings, true, true);
    out.lean_has_min_max = lean.liquid()->min_max_grid().blocks() != glm::ivec3(0);
    out.full_has_min_max = full.liquid()->min_max_grid().blocks() != glm::ivec3(0);
    out.full_has_photon_map = full.caustic_map() != nullptr;
    return out;
}

TEST(FullPipeline, CastAndMeshFramesEqualWithTheMinMaxGridBuilt) {
    for (const char* method : {"cast", "mesh"}) {
        const Frames f =
            frames_equal(std::string("method ") + method, {{"tracer", {{"method", method}}}});
        EXPECT_FALSE(f.lean.min_max_grid);
        EXPECT_TRUE(f.full.min_max_grid);
        EXPECT_FALSE(f.lean_has_min_max);
        EXPECT_TRUE(f.full_has_min_max);
    }
    const Frames trace = frames_equal("method trace", {{"tracer", {{"method", "trace"}}}});
    EXPECT_TRUE(trace.lean.min_max_grid);
    EXPECT_TRUE(trace.lean_has_min_max);
}

TEST(FullPipeline, ZeroAbsorptionEqualsTheAbsorptionPass) {
    const Frames f = frames_equal("absorption 0", nlohmann::json::object());
    EXPECT_FALSE(f.lean.absorption);
    EXPECT_TRUE(f.full.absorption);
}

TEST(FullPipeline, UnlitBoardEqualsTracedShadowRays) {
    const Frames f = frames_equal("unlit board", {{"chessboard", {{"shading", "unlit"}}}});
    EXPECT_FALSE(f.lean.shadow_rays);
    EXPECT_TRUE(f.full.shadow_rays);
    EXPECT_EQ(f.lean_stats.rays.shadow, 0);
    EXPECT_GT(f.full_stats.rays.shadow, 0);
}

TEST(FullPipeline, IorOneEqualsABuiltPhotonMap) {
    const Frames f = frames_equal("IOR 1, absorbing, caustics asked for",
                                  {{"liquid", {{"ior", 1.0}, {"absorption", {0.2, 0.1, 0.05}}}},
                                   {"caustics", {{"photons", 4096}, {"resolution", 32}}}});
    EXPECT_FALSE(f.lean.photon_map);
    EXPECT_TRUE(f.full.photon_map);
    EXPECT_TRUE(f.full_has_photon_map);
}

}  // namespace
}  // namespace lbmtrace
