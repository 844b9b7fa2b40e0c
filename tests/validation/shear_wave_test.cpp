// Shear-wave decay: u_x(y) = U sin(k y) on a periodic line decays as exp(-nu k^2 t); the
// viscosity fitted from the decay of the amplitude against nu = (tau - 1/2) / 3.
//
// Why continuum k^2 and L = 64: measured at L = 32, 64 and 128 for tau = 0.55, 0.8 and 1.5, the
// relative deviation of the fitted viscosity falls by 4 per doubling of L (second order in k)
// and at L = 64 matches k^2 (1/12 - (tau - 1/2)^2 / 3) for BGK to within 1% of itself (+8.0e-4,
// +5.1e-4 and -2.4e-3; the k^4 terms show most at tau = 1.5), far inside the 1% bound.
// Replacing k^2 by the lattice's 2 (1 - cos k) moves the tau < 1 cases the wrong way (the 1/12 is
// then doubled rather than removed), so the test compares against nu k^2 and prints both.
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "common/lattice.h"
#include "reference/lbm/collision.h"
#include "reference/lbm/simulation.h"
#include "tests/support/scenes.h"
#include "tests/validation/validation_support.h"

namespace lbmtrace {
namespace {

constexpr int length = 64;
constexpr double amplitude0 = 1e-3;  ///< initial U, lattice units
/// Steps skipped before the fit: the distributions start at equilibrium, without the
/// non-equilibrium part of the shear, which relaxes within a few tau.
constexpr int transient = 100;
constexpr int sample_every = 10;

const double wave_number = 2.0 * std::numbers::pi / length;

/// Amplitude of u_x projected on sin(k (j + 1/2)).
double amplitude(const lbm::Simulation<double>& sim) {
    double a = 0.0;
    for (int j = 0; j < length; ++j)
        a += sim.velocity(0, j, 0).x * std::sin(wave_number * (j + 0.5));
    return 2.0 * a / length;
}

struct ShearWaveFit {
    double nu = 0.0;          ///< (tau - 1/2) / 3
    double nu_fit = 0.0;      ///< decay rate / k^2
    double nu_fit_cos = 0.0;  ///< decay rate / (2 (1 - cos k))
    int window = 0;           ///< steps fitted
};

/// Starts the wave at equilibrium, skips the transient, then fits log amplitude against time
/// (least squares) over one e-folding time 1 / (nu k^2).
ShearWaveFit fit_shear_wave(CollisionModel model, double tau) {
    Scene scene = test::box_scene(1, length, 1, BoundaryType::periodic);
    scene.physics.collision = model;
    scene.physics.tau = tau;
    lbm::Simulation<double> sim(scene);
    for (int j = 0; j < length; ++j) {
        const double ux = amplitude0 * std::sin(wave_number * (j + 0.5));
        for (int i = 0; i < d3q19::q; ++i)
            sim.set_distribution(i, 0, j, 0,
                                 lbm::equilibrium_deviation<double>(i, 1.0, ux, 0.0, 0.0));
    }
    ShearWaveFit fit;
    fit.nu = (tau - 0.5) / 3.0;
    const double k2 = wave_number * wave_number;
    fit.window = int(std::ceil(1.0 / (fit.nu * k2) / sample_every)) * sample_every;

    sim.advance(transient);
    std::vector<double> t, log_a;
    for (int s = 0; s <= fit.window; s += sample_every) {
        t.push_back(s);
        log_a.push_back(std::log(amplitude(sim)));
        if (s < fit.window) sim.advance(sample_every);
    }
    const double rate = -test::fit_line(t, log_a).second;
    fit.nu_fit = rate / k2;
    fit.nu_fit_cos = rate / (2.0 * (1.0 - std::cos(wave_number)));
    return fit;
}

/// On |nu_fit / nu - 1| at tau 0.55, 0.8 and 1.5: 10x what each measured (Release,
/// 2026-12-16: BGK +7.95e-4, +5.14e-4, -2.43e-3, TRT -3.94e-4, -1.13e-4, +2.83e-3), or the
/// 1% the test had, whichever is tighter.
void check_viscosities(CollisionModel model, const char* name,
                       const std::array<double, 3>& bounds) {
    const double taus[3] = {0.55, 0.8, 1.5};
    for (int k = 0; k < 3; ++k) {
        const double tau = taus[k], bound = bounds[std::size_t(k)];
        const ShearWaveFit f = fit_shear_wave(model, tau);
        const double deviation = f.nu_fit / f.nu - 1.0;
        const double predicted =
            wave_number * wave_number * (1.0 / 12.0 - (tau - 0.5) * (tau - 0.5) / 3.0);
        std::printf(
            "shear wave %s L=%d tau=%.2f: nu %.6f, fitted %.6f over %d steps, relative "
            "deviation %+.3e (bound %.1e); with 2(1-cos k) instead of k^2: %+.3e",
            name, length, tau, f.nu, f.nu_fit, f.window, deviation, bound,
            f.nu_fit_cos / f.nu - 1.0);
        if (model == CollisionModel::bgk)
            std::printf("; BGK k^2 correction k^2 (1/12 - (tau-1/2)^2/3) = %+.3e", predicted);
        std::printf("\n");
        EXPECT_LE(std::abs(deviation), bound) << name << " tau = " << tau;
    }
}

TEST(ShearWave, BgkViscosityFromDecayWithinTenTimesTheMeasured) {
    const test::Stopwatch clock;
    check_viscosities(CollisionModel::bgk, "BGK", {7.9e-3, 5.1e-3, 1e-2});
    std::printf("  (%.2f s)\n", clock.seconds());
}

TEST(ShearWave, TrtViscosityFromDecayWithinTenTimesTheMeasured) {
    const test::Stopwatch clock;
    check_viscosities(CollisionModel::trt, "TRT", {3.9e-3, 1.1e-3, 1e-2});
    std::printf("  (%.2f s)\n", clock.seconds());
}

}  // namespace
}  // namespace lbmtrace
