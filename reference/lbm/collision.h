#pragma once
// Equilibrium and collision operators (BGK, TRT, Smagorinsky) with Guo forcing, written for one
// cell with all 19 directions unrolled, so the stream-collide loop vectorises along x.
//
// Storage convention: the lattice holds deviations f_i - w_i from the rest state at rho = 1.
// In float, every cell of a liquid at rest would otherwise round the same way in every step and
// the total mass would drift coherently; the deviations are small and keep their precision.
// Streaming, bounce-back and the mass exchange are unchanged by the shift (w_i = w_-i).
#include <cmath>
#include <limits>

#include "common/lattice.h"
#include "common/scene.h"
#include "reference/lbm/static_for.h"

namespace lbmtrace::lbm {

/// Relaxation and force constants of one run, in the simulation's scalar type.
template <class T>
struct CollisionParams {
    T omega_plus = 1;   ///< 1 / tau: relaxes the symmetric (even) part
    T omega_minus = 1;  ///< TRT: relaxes the antisymmetric part; BGK: equal to omega_plus
    T tau = 1;
    T smagorinsky_factor = 0;  ///< 18 sqrt(2) C_s^2 (Hou et al. 1996)
    T gx = 0, gy = 0, gz = 0;  ///< body acceleration; the force density is rho g
    T clamp_u2 = std::numeric_limits<T>::infinity();  ///< --clamp-velocity limit, squared
    /// Least net flow along a link that carries liquid into a gas cell (kappa, as for conversion).
    T gas_outflow_threshold = T(1e-3);
    /// plausible_range: beyond these a cell update is flagged (never changed).
    T plausible_u2 = std::numeric_limits<T>::infinity();
    T plausible_rho_min = -std::numeric_limits<T>::infinity();
    T plausible_rho_max = std::numeric_limits<T>::infinity();
};

template <class T>
CollisionParams<T> make_collision_params(const Physics& physics, double clamp_velocity) {
    CollisionParams<T> p;
    const double tau = physics.tau;
    p.tau = T(tau);
    p.omega_plus = T(1.0 / tau);
    if (physics.collision == CollisionModel::trt) {
        // Lambda = (1/omega+ - 1/2)(1/omega- - 1/2), Ginzburg's magic parameter.
        p.omega_minus = T(1.0 / (0.5 + physics.trt_magic / (tau - 0.5)));
    } else {
        p.omega_minus = p.omega_plus;
    }
    const double c = physics.smagorinsky_constant;
    p.smagorinsky_factor = T(18.0 * std::sqrt(2.0) * c * c);
    p.gx = T(physics.gravity.x);
    p.gy = T(physics.gravity.y);
    p.gz = T(physics.gravity.z);
    p.gas_outflow_threshold = T(physics.kappa);
    if (clamp_velocity > 0) p.clamp_u2 = T(clamp_velocity * clamp_velocity);
    return p;
}

/// f_i^eq(rho, u) for direction i.
template <class T>
inline T equilibrium(int i, T rho, T ux, T uy, T uz) {
    const auto& e = d3q19::e[i];
    const T eu = T(e[0]) * ux + T(e[1]) * uy + T(e[2]) * uz;
    const T u2 = ux * ux + uy * uy + uz * uz;
    return T(d3q19::w[i]) * rho * (T(1) + T(3) * eu + T(4.5) * eu * eu - T(1.5) * u2);
}

/// f_i^eq(rho, u) - w_i: the equilibrium as the lattice stores it.
template <class T>
inline T equilibrium_deviation(int i, T rho, T ux, T uy, T uz) {
    const auto& e = d3q19::e[i];
    const T eu = T(e[0]) * ux + T(e[1]) * uy + T(e[2]) * uz;
    const T u2 = ux * ux + uy * uy + uz * uz;
    return T(d3q19::w[i]) * ((rho - T(1)) + rho * (T(3) * eu + T(4.5) * eu * eu - T(1.5) * u2));
}

/// Moments of one cell's stored deviations: rho - 1 and the momentum sum_i f_i e_i.
template <class T>
[[gnu::always_inline]] inline void moment_deviations(const T (&f)[19], T& drho, T& jx, T& jy,
                                                     T& jz) {
    drho = 0, jx = 0, jy = 0, jz = 0;
    static_for<19>([&](auto i) LBMTRACE_UNROLLED {
        constexpr auto e = d3q19::e[i];
        drho += f[i];
        if constexpr (e[0] != 0) jx += T(e[0]) * f[i];
        if constexpr (e[1] != 0) jy += T(e[1]) * f[i];
        if constexpr (e[2] != 0) jz += T(e[2]) * f[i];
    });
}

/// Moments of one cell's stored deviations: rho and the momentum.
template <class T>
[[gnu::always_inline]] inline void moments(const T (&f)[19], T& rho, T& jx, T& jy, T& jz) {
    moment_deviations(f, rho, jx, jy, jz);
    rho += T(1);
}

/// What a collision reports back for the instability check and the clamp count.
template <class T>
struct CollisionResult {
    T rho;
    T u2;  ///< squared velocity used (after any clamp)
    bool clamped;
};

/// Relaxes one cell's distributions in place. u is the physical velocity (j + F/2) / rho.
/// The result goes through a reference: a small struct returned by value is not scalarised
/// for float by GCC 12, which then refuses to vectorise the stream-collide loop.
template <class T, CollisionModel model, bool with_force>
[[gnu::always_inline]] inline void collide(T (&f)[19], const CollisionParams<T>& p,
                                           CollisionResult<T>& result) {
    T drho, jx, jy, jz;
    moment_deviations(f, drho, jx, jy, jz);
    const T rho = T(1) + drho;
    const T inv_rho = T(1) / rho;
    T ux = jx * inv_rho, uy = jy * inv_rho, uz = jz * inv_rho;
    if constexpr (with_force) {
        ux += T(0.5) * p.gx;
        uy += T(0.5) * p.gy;
        uz += T(0.5) * p.gz;
    }
    T u2 = ux * ux + uy * uy + uz * uz;
    const bool clamped = u2 > p.clamp_u2;
    const T scale = clamped ? std::sqrt(p.clamp_u2 / u2) : T(1);
    ux *= scale, uy *= scale, uz *= scale;
    const T u2_used = u2 * scale * scale;

    // Force density F = rho g and u.F for Guo's source term.
    T fx = 0, fy = 0, fz = 0, uf = 0;
    if constexpr (with_force) {
        fx = rho * p.gx, fy = rho * p.gy, fz = rho * p.gz;
        uf = ux * fx + uy * fy + uz * fz;
    }

    // Symmetric non-equilibrium part of each opposite pair (k -> directions 2k+1, 2k+2).
    T neq_plus[9];
    static_for<9>([&](auto k) LBMTRACE_UNROLLED {
        constexpr int i = 2 * k + 1;
        constexpr auto e = d3q19::e[i];
        constexpr T w = T(d3q19::w[i]);
        const T eu = T(e[0]) * ux + T(e[1]) * uy + T(e[2]) * uz;
        const T eq_plus = w * (drho + rho * (T(4.5) * eu * eu - T(1.5) * u2_used));
        neq_plus[k] = T(0.5) * (f[i] + f[i + 1]) - eq_plus;
    });

    T omega_plus = p.omega_plus, omega_minus = p.omega_minus;
    if constexpr (model == CollisionModel::smagorinsky) {
        // |Pi_neq| from the symmetric non-equilibrium parts: Pi_ab = sum 2 neq+ e_a e_b.
        T pxx = 0, pyy = 0, pzz = 0, pxy = 0, pxz = 0, pyz = 0;
        static_for<9>([&](auto k) LBMTRACE_UNROLLED {
            constexpr auto e = d3q19::e[2 * k + 1];
            const T n2 = T(2) * neq_plus[k];
            if constexpr (e[0] != 0) pxx += n2;
            if constexpr (e[1] != 0) pyy += n2;
            if constexpr (e[2] != 0) pzz += n2;
            if constexpr (e[0] * e[1] != 0) pxy += T(e[0] * e[1]) * n2;
            if constexpr (e[0] * e[2] != 0) pxz += T(e[0] * e[2]) * n2;
            if constexpr (e[1] * e[2] != 0) pyz += T(e[1] * e[2]) * n2;
        });
        const T q = std::sqrt(pxx * pxx + pyy * pyy + pzz * pzz +
                              T(2) * (pxy * pxy + pxz * pxz + pyz * pyz));
        const T tau_total =
            T(0.5) * (p.tau + std::sqrt(p.tau * p.tau + p.smagorinsky_factor * q * inv_rho));
        omega_plus = T(1) / tau_total;
        omega_minus = omega_plus;
    }
    const T source_plus = T(1) - T(0.5) * omega_plus;
    const T source_minus = T(1) - T(0.5) * omega_minus;

    {
        constexpr T w0 = T(d3q19::w[0]);
        const T eq0 = w0 * (drho - rho * T(1.5) * u2_used);
        T d = -omega_plus * (f[0] - eq0);
        if constexpr (with_force) d += source_plus * w0 * (T(-3) * uf);
        f[0] += d;
    }
    static_for<9>([&](auto k) LBMTRACE_UNROLLED {
        constexpr int i = 2 * k + 1;
        constexpr auto e = d3q19::e[i];
        constexpr T w = T(d3q19::w[i]);
        const T eu = T(e[0]) * ux + T(e[1]) * uy + T(e[2]) * uz;
        const T eq_minus = w * rho * T(3) * eu;
        const T neq_minus = T(0.5) * (f[i] - f[i + 1]) - eq_minus;
        T d_plus = -omega_plus * neq_plus[k];
        T d_minus = -omega_minus * neq_minus;
        if constexpr (with_force) {
            const T ef = T(e[0]) * fx + T(e[1]) * fy + T(e[2]) * fz;
            d_plus += source_plus * w * (T(9) * eu * ef - T(3) * uf);
            d_minus += source_minus * w * T(3) * ef;
        }
        f[i] += d_plus + d_minus;
        f[i + 1] += d_plus - d_minus;
    });
    result.rho = rho;
    result.u2 = u2_used;
    result.clamped = clamped;
}

}  // namespace lbmtrace::lbm
