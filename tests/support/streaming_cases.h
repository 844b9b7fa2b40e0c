#pragma once
// Scenes without free surface that exercise every streaming path (periodic wrap, walls, a
// moving wall, obstacles on a periodic face, a body force, the three collision models), and
// helpers that perturb and compare their fluid cells' distributions, for the tests that hold
// in-place streaming against pull streaming's two buffers (reference and OpenCL port); and
// free-surface scenes with the comparison of whole runs.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "common/cell_flags.h"
#include "common/grid.h"
#include "common/lattice.h"
#include "common/scene.h"
#include "tests/support/free_surface_features.h"
#include "tests/support/scenes.h"

namespace lbmtrace::test {

struct StreamingCase {
    std::string name;
    Scene scene;
};

/// The x sizes (12, 16, 8) are multiples of 4, 16 and 8: the OpenCL port's vector kernel, which
/// streams in place, runs at each of those widths.
inline std::vector<StreamingCase> streaming_cases() {
    std::vector<StreamingCase> cases;
    {
        Scene s = box_scene(12, 10, 8, BoundaryType::periodic);
        s.physics.collision = CollisionModel::trt;
        s.physics.tau = 0.6;
        cases.push_back({"periodic box, TRT", s});
    }
    {
        // A lid (moving wall) over a channel periodic in x and z, with an obstacle inside and
        // one on the x = 0 face, so that periodic ghosts of walls are pulled and pushed into.
        Scene s = box_scene(16, 9, 7, BoundaryType::periodic);
        set_axis(s, 1, BoundaryType::wall);
        s.faces[3].type = BoundaryType::moving_wall;
        s.faces[3].velocity = {0.05, 0.0, 0.02};
        s.physics.collision = CollisionModel::smagorinsky;
        s.physics.smagorinsky_constant = 0.17;
        s.physics.tau = 0.55;
        Shape inside, on_face;
        inside.kind = on_face.kind = Shape::Kind::box;
        inside.min = {6.0, 3.0, 2.0}, inside.max = {10.0, 5.0, 4.0};
        on_face.min = {-1.0, 1.0, 3.0}, on_face.max = {2.0, 3.0, 5.0};
        s.obstacles = {inside, on_face};
        cases.push_back({"lid over periodic channel with obstacles, Smagorinsky", s});
    }
    {
        // Poiseuille-like: gravity along the periodic x axis between walls, BGK.
        Scene s = box_scene(8, 8, 6, BoundaryType::wall);
        set_axis(s, 0, BoundaryType::periodic);
        s.physics.gravity = {1e-5, 0.0, 0.0};
        s.physics.tau = 0.8;
        cases.push_back({"forced channel, BGK", s});
    }
    return cases;
}

/// visit(i, x, y, z) for every direction of every fluid cell of `sim`, in index order.
template <class Sim, class Visit>
void for_each_fluid_distribution(const Sim& sim, Visit&& visit) {
    const GridShape& s = sim.shape();
    for (int z = 0; z < s.nz; ++z)
        for (int y = 0; y < s.ny; ++y)
            for (int x = 0; x < s.nx; ++x) {
                if (sim.cell_type(x, y, z) != lbm::cell_fluid) continue;
                for (int i = 0; i < d3q19::q; ++i) visit(i, x, y, z);
            }
}

/// The same pseudo-random perturbation (within 1e-3) of every fluid cell's distributions.
template <class Sim>
void perturb_fluid_distributions(Sim& sim) {
    std::uint32_t h = 12345;
    for_each_fluid_distribution(sim, [&](int i, int x, int y, int z) {
        h = h * 1664525u + 1013904223u;
        const double r = double(h >> 8) / double(1u << 24) - 0.5;
        sim.set_distribution(i, x, y, z, sim.distribution(i, x, y, z) + 2e-3 * r);
    });
}

/// Fluid cells' distributions that differ between two simulations (exact comparison).
template <class Sim>
std::int64_t differing_fluid_distributions(const Sim& a, const Sim& b) {
    std::int64_t differ = 0;
    for_each_fluid_distribution(a, [&](int i, int x, int y, int z) {
        differ += !(a.distribution(i, x, y, z) == b.distribution(i, x, y, z));
    });
    return differ;
}

/// Perturbs both simulations the same way, advances both by 1, 2, 1, 5, 8 and 3 steps (odd and
/// even counts, single steps and runs, each ending settled) and expects the same fluid
/// distributions and mass after each, printing the count beside its bound (0); then that the
/// flow is not trivial (the lid, the force or the perturbation moved it).
template <class Sim>
void expect_same_run(Sim& in_place, Sim& pull, const std::string& what) {
    perturb_fluid_distributions(in_place);
    perturb_fluid_distributions(pull);
    std::int64_t done = 0;
    for (const int steps : {1, 2, 1, 5, 8, 3}) {
        in_place.advance(steps);
        pull.advance(steps);
        done += steps;
        const std::int64_t differ = differing_fluid_distributions(in_place, pull);
        std::printf("%s, after %lld steps: %lld distributions differ (bound 0)\n", what.c_str(),
                    (long long)done, (long long)differ);
        EXPECT_EQ(differ, 0) << what << " after " << done << " steps";
        EXPECT_EQ(in_place.stats().mass, pull.stats().mass) << what;
    }
    EXPECT_GT(in_place.stats().max_velocity, 1e-5) << what;
}

/// Free-surface scenes that run every path of the interface pass and the conversions: a
/// one-cell droplet (interface cells with no fluid neighbour hand liquid to gas, and the
/// conversion reads what they held before the sweep), a pool and a drop periodic in x and z
/// under a moving lid, and a bubble (the bubble pressure model). All 16 cells across x: the
/// OpenCL port's vector kernel, which streams in place, runs on them.
inline std::vector<StreamingCase> free_surface_cases() {
    std::vector<StreamingCase> cases;
    cases.push_back({"one-cell droplet over a pool", pool_scene("droplet", droplets()[0].shape)});
    {
        Scene s = pool_scene("periodic", R"({"sphere": {"center": [3, 9, 14], "radius": 3}})");
        set_axis(s, 0, BoundaryType::periodic);
        set_axis(s, 2, BoundaryType::periodic);
        s.faces[3].type = BoundaryType::moving_wall;
        s.faces[3].velocity = {0.05, 0.0, 0.02};
        s.physics.gravity = {0.0, -5e-3, 0.0};
        cases.push_back({"drop through periodic faces under a lid", s});
    }
    cases.push_back({"bubble", bubble_scene()});
    return cases;
}

/// Cells (x, y, z) whose type, mass or fill differ between two simulations, or, for liquid
/// cells, any of their 19 distributions (exact comparison).
template <class Sim>
std::int64_t differing_cells(const Sim& a, const Sim& b) {
    const GridShape& s = a.shape();
    std::int64_t differ = 0;
    for (int z = 0; z < s.nz; ++z)
        for (int y = 0; y < s.ny; ++y)
            for (int x = 0; x < s.nx; ++x) {
                bool same = a.cell_type(x, y, z) == b.cell_type(x, y, z) &&
                            a.mass(x, y, z) == b.mass(x, y, z) &&
                            a.fill(x, y, z) == b.fill(x, y, z);
                if (lbm::is_liquid(a.cell_type(x, y, z)))
                    for (int i = 0; i < d3q19::q; ++i)
                        same = same && a.distribution(i, x, y, z) == b.distribution(i, x, y, z);
                differ += !same;
            }
    return differ;
}

/// A free-surface run streamed in place against the same scene's run with two buffers: after
/// 1, 2, 1, 5, 8, 3 and then 80 steps (odd and even counts, each ending settled, so conversions
/// run both between the sweeps of a pair and after them) the same types, masses, fill levels
/// and distributions bit for bit, printed beside the bound (0 cells), and the same mass;
/// after_each() is called after each advance. Both runs could be wrong alike, so the mass
/// balance, which the droplets' senders and receivers must keep between them, is held to
/// `drift_bound`, a free-surface run's noise floor (tests/validation/mass_conservation_test.cpp:
/// 3.2e-14 in double, 2.4e-6 in float), and the flow must move.
template <class Sim, class AfterEach>
void expect_same_free_surface_run(Sim& in_place, Sim& pull, const std::string& what,
                                  double drift_bound, AfterEach&& after_each) {
    ASSERT_TRUE(in_place.free_surface()) << what;
    ASSERT_TRUE(in_place.in_place()) << what;
    ASSERT_FALSE(pull.in_place()) << what;
    std::int64_t done = 0;
    for (const int steps : {1, 2, 1, 5, 8, 3, 80}) {
        in_place.advance(steps);
        pull.advance(steps);
        after_each();
        done += steps;
        const std::int64_t differ = differing_cells(in_place, pull);
        std::printf("%s, after %lld steps: %lld cells differ (bound 0)\n", what.c_str(),
                    (long long)done, (long long)differ);
        EXPECT_EQ(differ, 0) << what << " after " << done << " steps";
        EXPECT_EQ(in_place.stats().mass, pull.stats().mass) << what;
    }
    const double drift = in_place.stats().mass_drift;
    std::printf("%s: relative mass drift %.3e (bound %.1e)\n", what.c_str(), drift, drift_bound);
    EXPECT_LE(std::abs(drift), drift_bound) << what;
    EXPECT_GT(in_place.stats().max_velocity, 1e-4) << what;
}

}  // namespace lbmtrace::test
