#pragma once
// What an interface cell exchanges with its gas neighbours: the distributions rebuilt from the
// gas pressure (Koerner et al. 2005) and, for cells of a droplet or film (no fluid neighbour),
// the liquid they hand to the gas cells they move into. Both the streaming sweep (the sender)
// and the conversion sweep (the receiver) call these, so the two sides agree to the last bit
// and the total mass is kept to rounding.
#include <cstdint>

#include "common/lattice.h"
#include "reference/lbm/collision.h"
#include "reference/lbm/lattice_state.h"

namespace lbmtrace::lbm {

/// One liquid cell's post-collision distributions and physical velocity
/// u = j / rho - g / 2 (Guo; every liquid cell is forced where the scene has gravity).
template <class T>
struct PostCollision {
    T f[19];
    T ux, uy, uz;
};

/// The same from the 19 values themselves.
template <class T>
[[gnu::always_inline]] inline void post_collision_from(const T* f, const CollisionParams<T>& p,
                                                       bool forced, PostCollision<T>& post) {
    for (int i = 0; i < d3q19::q; ++i) post.f[i] = f[i];
    T rho, jx, jy, jz;
    moments(post.f, rho, jx, jy, jz);
    const T shift = forced ? T(0.5) : T(0);
    post.ux = jx / rho - shift * p.gx;
    post.uy = jy / rho - shift * p.gy;
    post.uz = jz / rho - shift * p.gz;
}

/// The distribution that streams into the cell along direction i from its gas neighbour
/// (cell - e_i) of density rho_gas: f_i = f_i^eq + f_-i^eq - f_-i.
template <class T>
[[gnu::always_inline]] inline T rebuilt_from_gas(const PostCollision<T>& post, int i, T rho_gas) {
    const int o = d3q19::opposite[i];
    return equilibrium_deviation(i, rho_gas, post.ux, post.uy, post.uz) +
           equilibrium_deviation(o, rho_gas, post.ux, post.uy, post.uz) - post.f[o];
}

/// Liquid that an interface cell with no fluid neighbour hands to its gas neighbour (cell - e_i)
/// in one step: the net flow towards it, f_-i(out) - f_i(rebuilt), times the cell's fill level
/// (the upwind share of the link), when that is more than kappa; else 0. Without it such cells
/// could only trade mass among themselves, and a one-cell droplet could never move.
template <class T>
[[gnu::always_inline]] inline T gas_outflow(const PostCollision<T>& post, int i, T rebuilt, T fill,
                                            T threshold) {
    const T out = fill * (post.f[d3q19::opposite[i]] - rebuilt);
    return out > threshold ? out : T(0);
}

}  // namespace lbmtrace::lbm
