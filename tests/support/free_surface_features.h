#pragma once
// The small free-surface features of the physics tests, built in code and measured the same
// way on any simulation with the lbm::Simulation interface (the reference in float or double,
// the OpenCL port): droplets of one to a few cells falling through air onto a pool, a film
// draining down a wall, a bubble rising in a full, closed box.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "common/grid.h"
#include "common/scene.h"

namespace lbmtrace::test {

/// The droplets' and film's gravity (lattice units).
inline constexpr double feature_gravity = 5e-4;

/// A pool 4 cells deep in a 16 x 32 x 16 box, TRT tau 0.6, with `shapes` (JSON) added.
inline Scene pool_scene(const std::string& name, const std::string& shapes) {
    const std::string text = fmt::format(
        R"({{"name": "{}", "domain": {{"cells": [16, 32, 16]}},
            "liquid": [{{"box": {{"min": [0, 0, 0], "max": [16, 4, 16]}}}}, {}],
            "physics": {{"collision": "trt", "tau": 0.6, "gravity": [0, -{}, 0]}}}})",
        name, shapes, feature_gravity);
    return parse_scene(nlohmann::json::parse(text), name);
}

struct Droplet {
    const char* name;
    const char* shape;   ///< JSON of the liquid shape, released at rest
    double bound;        ///< the validation bound on |a / g - 1|
    double spray_bound;  ///< share of its liquid it may lose as spray (0: none, to rounding)
};

/// Cubes of 1, 2 and 3 cells and a sphere of radius 4, their lowest cell at y = 20 or above.
/// Bounds on |a / g - 1|: 10% for the droplets of 2 and more cells (measured 1.4% to 3.5%).
/// A one-cell droplet is at the lattice's limit: donor-cell advection of its interface cells
/// spreads it over a few dozen cells, holds it back at first (measured a = 0.59 g, bound 50%),
/// and the thinnest of those cells empty as spray (measured 16% of its liquid, bound 25%).
inline const std::vector<Droplet>& droplets() {
    static const std::vector<Droplet> list = {
        {"cube 1", R"({"box": {"min": [8, 24, 8], "max": [9, 25, 9]}})", 0.50, 0.25},
        {"cube 2", R"({"box": {"min": [7, 24, 7], "max": [9, 26, 9]}})", 0.10, 0.0},
        {"cube 3", R"({"box": {"min": [7, 24, 7], "max": [10, 27, 10]}})", 0.10, 0.0},
        {"sphere 4", R"({"sphere": {"center": [8, 24, 8], "radius": 4}})", 0.10, 0.0},
    };
    return list;
}

/// Mass-weighted height and mass of the liquid at y >= y_min.
template <class Sim>
void liquid_above(const Sim& sim, int y_min, double& height, double& mass) {
    const GridShape& s = sim.shape();
    height = 0.0, mass = 0.0;
    for (int z = 0; z < s.nz; ++z)
        for (int y = y_min; y < s.ny; ++y)
            for (int x = 0; x < s.nx; ++x) {
                // Negative masses too: a cell that filled without its mass hands the deficit
                // to its neighbours, and leaving them out would count liquid twice.
                const double m = sim.mass(x, y, z);
                height += m * (y + 0.5);
                mass += m;
            }
    if (mass > 0.0) height /= mass;
}

/// Least-squares parabola y = a + b t + c t^2; returns c.
inline double fit_quadratic(const std::vector<double>& t, const std::vector<double>& y) {
    double s[5] = {0, 0, 0, 0, 0}, r[3] = {0, 0, 0};
    for (std::size_t i = 0; i < t.size(); ++i) {
        double p = 1.0;
        for (int k = 0; k < 5; ++k) {
            s[k] += p;
            if (k < 3) r[k] += p * y[i];
            p *= t[i];
        }
    }
    // Normal equations [s0 s1 s2; s1 s2 s3; s2 s3 s4] (a, b, c) = r, by Cramer's rule.
    const auto det3 = [](double a, double b, double c, double d, double e, double f, double g,
                         double h, double i) {
        return a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g);
    };
    const double d = det3(s[0], s[1], s[2], s[1], s[2], s[3], s[2], s[3], s[4]);
    return det3(s[0], s[1], r[0], s[1], s[2], r[1], s[2], s[3], r[2]) / d;
}

struct Fall {
    double acceleration = 0;      ///< -2 c of the fitted parabola
    double fall = 0;              ///< cells fallen by the centre of mass in 200 steps
    double airborne_change = 0;   ///< worst relative change of the liquid mass above y = 8
    std::vector<double> heights;  ///< centre of mass at steps 40, 50, ..., 200
};

/// Runs 200 steps; the liquid above y = 8 (the droplet alone while it falls) is followed every
/// 10 steps and its height fitted over steps 40 to 200.
template <class Sim>
Fall measure_fall(Sim& sim) {
    Fall out;
    double height0, mass0;
    liquid_above(sim, 8, height0, mass0);
    std::vector<double> times;
    for (int t = 0; t <= 200; t += 10) {
        double height, mass;
        liquid_above(sim, 8, height, mass);
        out.airborne_change = std::max(out.airborne_change, std::abs(mass / mass0 - 1.0));
        if (t >= 40) {
            times.push_back(t);
            out.heights.push_back(height);
        }
        if (t < 200) sim.advance(10);
    }
    out.acceleration = -2.0 * fit_quadratic(times, out.heights);
    out.fall = height0 - out.heights.back();
    return out;
}

/// A film one cell thick on the x- wall above the pool, from y = 4 to 30.
inline Scene film_scene() {
    return pool_scene("film", R"({"box": {"min": [0, 4, 0], "max": [1, 30, 16]}})");
}
inline constexpr int film_steps = 1500;
/// Share of the film's liquid above y = 8 still there after film_steps.
template <class Sim>
double film_share_left(Sim& sim) {
    double height, mass0, mass;
    liquid_above(sim, 8, height, mass0);
    sim.advance(film_steps);
    liquid_above(sim, 8, height, mass);
    return mass / mass0;
}

/// Liquid fills a closed 16^3 box around a gas sphere of radius 3 (centre y = 6): no gas at
/// the top, so no atmosphere, and the bubble is an enclosed ideal gas.
inline Scene bubble_scene(const std::string& physics_extra = "") {
    const std::string text = R"({"name": "bubble", "domain": {"cells": [16, 16, 16]},
        "liquid": [{"box": {"min": [0, 0, 0], "max": [16, 16, 16]}}],
        "gas": [{"sphere": {"center": [8, 6, 8], "radius": 3}}],
        "physics": {"collision": "trt", "tau": 0.6, "gravity": [0, -1e-3, 0])" +
                             physics_extra + "}}";
    return parse_scene(nlohmann::json::parse(text), "bubble");
}

/// Gas volume (sum of 1 - fill) and the height of its centre.
template <class Sim>
void gas_volume(const Sim& sim, double& volume, double& height) {
    const GridShape& s = sim.shape();
    volume = 0.0, height = 0.0;
    for (int z = 0; z < s.nz; ++z)
        for (int y = 0; y < s.ny; ++y)
            for (int x = 0; x < s.nx; ++x) {
                const double empty = 1.0 - sim.fill(x, y, z);
                volume += empty;
                height += empty * (y + 0.5);
            }
    height /= volume;
}

struct Rise {
    double height0 = 0, height = 0, volume0 = 0, volume = 0;
    double worst_change = 0;  ///< largest |V / V0 - 1| on the way
    int steps = 0;
};

/// Steps in tens until the gas centre is 5 cells below the lid (its top 2 below) (at most 600
/// steps).
template <class Sim>
Rise measure_rise(Sim& sim) {
    Rise r;
    gas_volume(sim, r.volume0, r.height0);
    r.volume = r.volume0, r.height = r.height0;
    while (r.height < 16 - 5.0 && r.steps < 600) {
        sim.advance(10);
        r.steps += 10;
        gas_volume(sim, r.volume, r.height);
        r.worst_change = std::max(r.worst_change, std::abs(r.volume / r.volume0 - 1.0));
    }
    return r;
}

}  // namespace lbmtrace::test
