// D3Q19 free-surface lattice Boltzmann on the device, OpenCL C 1.2, float.
//
// One work-item per interior cell, global range (NX, NY, NZ), x fastest, so neighbouring
// work-items touch neighbouring addresses of every direction's block (structure of arrays,
// direction-major, one ghost layer on every side as in common/grid.h). The host prepends the
// scene's sizes and constants and the lattice tables (generated from common/lattice.h):
//   NX NY NZ SX SY CELLS         interior sizes, storage strides, storage cells per direction
//   PERIODIC_X/Y/Z               axes whose ghost layers mirror the opposite interior layer
//   COLLISION_SMAGORINSKY        0/1; BGK is TRT with OMEGA_MINUS == OMEGA_PLUS
//   OMEGA_PLUS OMEGA_MINUS TAU SMAGORINSKY_FACTOR
//   WITH_FORCE GX GY GZ          body acceleration (Guo forcing)
//   WITH_CLAMP CLAMP_U2          --clamp-velocity
//   MOVING_WALLS WALL_UX/UY/UZ   per face (x-, x+, y-, y+, z-, z+) wall velocities
//   FREE_SURFACE KAPPA EXCESS_NORMAL BUBBLES
//   CELL_FLUID CELL_INTERFACE CELL_GAS CELL_WALL CELL_TYPE_MASK  (common/cell_flags.h)
//   VW IN_PLACE                  cells per work-item of the vector kernel; one buffer in place
//   PREFETCH_NEXT_ROW            1 on CPU devices: the vector kernel prefetches the next row
//
// The distributions are stored as deviations f_i - w_i from the rest state at rho = 1, the
// reference's convention: float keeps its precision on the small part.

// No contraction into fused multiply-adds: the reference is built without them (CMakeLists.txt,
// -ffp-contract=off), and the cross-validation compares conversion decisions that sit on
// thresholds.
#pragma OPENCL FP_CONTRACT OFF

__constant int ex[LATTICE_Q] = LATTICE_EX;
__constant int ey[LATTICE_Q] = LATTICE_EY;
__constant int ez[LATTICE_Q] = LATTICE_EZ;
__constant int opposite[LATTICE_Q] = LATTICE_OPPOSITE;
__constant float weight[LATTICE_Q] = LATTICE_W;

#if MOVING_WALLS
__constant float wall_ux[6] = WALL_UX;
__constant float wall_uy[6] = WALL_UY;
__constant float wall_uz[6] = WALL_UZ;
#endif

// Conversion marks (sweep 4a).
#define MARK_NONE 0
#define MARK_TO_FLUID 1
#define MARK_TO_GAS 2

#define CELL_TYPE(flags) ((flags) & CELL_TYPE_MASK)

inline int storage_index(int x, int y, int z) {
    return (x + 1) + SX * ((y + 1) + SY * (z + 1));
}

// Storage distance to the neighbour in direction i (constant once the loops are unrolled).
inline int direction_offset(int i) {
    return ex[i] + SX * (ey[i] + SY * ez[i]);
}

inline int wrap(int c, int n, int periodic) {
    if (!periodic) return c;
    return c < 0 ? c + n : (c >= n ? c - n : c);
}

inline bool inside(int x, int y, int z) {
    return x >= 0 && y >= 0 && z >= 0 && x < NX && y < NY && z < NZ;
}

// Storage index of the neighbour in direction i, wrapped across periodic faces.
inline int neighbour(int x, int y, int z, int i) {
    return storage_index(wrap(x + ex[i], NX, PERIODIC_X), wrap(y + ey[i], NY, PERIODIC_Y),
                         wrap(z + ez[i], NZ, PERIODIC_Z));
}

// Where the post-collision f_j of the cell at storage index `cell` lies: its own slot, or, in
// place between the sweeps of a pair (`streamed`), slot opp(j) of the neighbour along e_j, as
// the first sweep pushed it (a ghost slot across a periodic face, which the fold copied to the
// interior cell it wraps to).
inline int post_slot(int j, int cell, int streamed) {
    return streamed ? opposite[j] * CELLS + cell + direction_offset(j) : j * CELLS + cell;
}

// The same for an interior cell, wrapped across periodic faces (the interior copy).
inline int post_slot_wrapped(int j, int x, int y, int z, int streamed) {
    return streamed ? opposite[j] * CELLS + neighbour(x, y, z, j)
                    : j * CELLS + storage_index(x, y, z);
}

// Where what streams into the cell at storage index `cell` along e_i lies before a sweep: in
// the first of an in-place pair (and with two buffers) slot i of the neighbour it streams from,
// in the second (`second`) the cell's own slot opp(i) (the stream_collide_vector layouts).
inline int arriving_slot(int i, int cell, int second) {
    return second ? opposite[i] * CELLS + cell : i * CELLS + cell - direction_offset(i);
}

#if FREE_SURFACE
// Velocity of a cell's post-collision state (deviations): u = j / rho - g / 2 (Guo; every
// liquid cell is forced where the scene has gravity).
inline void post_collision_velocity(const float post[LATTICE_Q], float* ux, float* uy,
                                    float* uz) {
    float prho = 0.0f, pjx = 0.0f, pjy = 0.0f, pjz = 0.0f;
#pragma unroll
    for (int i = 0; i < LATTICE_Q; ++i) {
        prho += post[i];
        pjx += ex[i] * post[i];
        pjy += ey[i] * post[i];
        pjz += ez[i] * post[i];
    }
    prho += 1.0f;
    const float shift = WITH_FORCE ? 0.5f : 0.0f;
    *ux = pjx / prho - shift * GX;
    *uy = pjy / prho - shift * GY;
    *uz = pjz / prho - shift * GZ;
}

// The distribution streaming in along direction i from a gas neighbour of density rho_gas,
// f_i = f^eq_i(rho_G, u) + f^eq_-i(rho_G, u) - f_-i (Koerner et al. 2005); in deviations the
// odd parts cancel. post_opposite is the cell's own post-collision f_-i.
inline float rebuilt_from_gas(int i, float rho_gas, float ux, float uy, float uz, float u2,
                              float post_opposite) {
    const float eu = ex[i] * ux + ey[i] * uy + ez[i] * uz;
    return 2.0f * weight[i] * ((rho_gas - 1.0f) + rho_gas * (4.5f * eu * eu - 1.5f * u2)) -
           post_opposite;
}

// Liquid that an interface cell with no fluid neighbour hands to the gas neighbour it flows
// into: the net flow f_-i - f_i(rebuilt) times the cell's fill, when that exceeds kappa. The
// streaming kernels (sender) and convert_cells (receiver) both call it on the same values.
inline float gas_outflow(float post_opposite, float rebuilt, float fill) {
    const float out = fill * (post_opposite - rebuilt);
    return out > KAPPA ? out : 0.0f;
}
#endif

// ---------------------------------------------------------------------------------------------
// Sweeps 1-3: stream (pull, halfway bounce-back), exchange mass, rebuild from gas, collide.

__kernel void stream_collide(__global const float* restrict src, __global float* restrict dst,
                             __global const uchar* restrict flags,
                             __global const uchar* restrict wall_face,
                             __global float* restrict mass, __global float* restrict rho_field,
                             __global const float* restrict fill,
                             __global const int* restrict bubble,
                             __global const float* restrict bubble_rho,
                             __global int* restrict status,
                             __global uchar* restrict near_filling) {
    const int x = get_global_id(0), y = get_global_id(1), z = get_global_id(2);
    const int cell = storage_index(x, y, z);
    const uchar type = CELL_TYPE(flags[cell]);
    if (type != CELL_FLUID && type != CELL_INTERFACE) return;

    float f[LATTICE_Q];     // what streams in
    float post[LATTICE_Q];  // this cell's own state after the last collision
    f[0] = src[cell];
    post[0] = f[0];
#if FREE_SURFACE
    const bool interface = type == CELL_INTERFACE;
    uint from_gas = 0;
    bool fluid_neighbour = false;
    float dm = 0.0f;
    const float own_fill = fill[cell];
#endif
#pragma unroll
    for (int i = 1; i < LATTICE_Q; ++i) {
        const int n = cell - direction_offset(i);
        const uchar neighbour_type = CELL_TYPE(flags[n]);
        const float leaving = src[opposite[i] * CELLS + cell];
        post[opposite[i]] = leaving;
        float arriving = src[i * CELLS + n];
        if (neighbour_type == CELL_WALL) {
            arriving = leaving;
#if MOVING_WALLS
            const int face = wall_face[n];
            if (face > 0)
                arriving += 6.0f * weight[i] *
                            (ex[i] * wall_ux[face - 1] + ey[i] * wall_uy[face - 1] +
                             ez[i] * wall_uz[face - 1]);
#endif
        }
#if FREE_SURFACE
        fluid_neighbour |= neighbour_type == CELL_FLUID;
        if (neighbour_type == CELL_GAS) {
            from_gas |= 1u << i;
        } else if (interface && neighbour_type != CELL_WALL) {
            // dm_i = s_i (f_in - f_out); s = 1 against fluid, against interface the fill of the
            // cell the net flow leaves (donor-cell upwinding).
            const float flow = arriving - leaving;
            const float s = neighbour_type == CELL_FLUID ? 1.0f
                            : flow > 0.0f                ? fill[n]
                                                         : own_fill;
            dm += s * flow;
        }
#endif
        f[i] = arriving;
    }

    // Every liquid cell feels the body force, droplets and films included.
    const bool forced = WITH_FORCE;
#if FREE_SURFACE
    if (interface && from_gas != 0) {
        // Rebuilt from the gas with u of the cell's last post-collision state.
        float ux, uy, uz;
        post_collision_velocity(post, &ux, &uy, &uz);
        const float u2 = ux * ux + uy * uy + uz * uz;
#pragma unroll
        for (int i = 1; i < LATTICE_Q; ++i) {
            if (!(from_gas & (1u << i))) continue;
#if BUBBLES
            const float rho_gas = bubble_rho[bubble[cell - direction_offset(i)]];
#else
            const float rho_gas = 1.0f;
#endif
            f[i] = rebuilt_from_gas(i, rho_gas, ux, uy, uz, u2, post[opposite[i]]);
            if (!fluid_neighbour) {
                const float out = gas_outflow(post[opposite[i]], f[i], own_fill);
                if (out > 0.0f) {
                    dm -= out;
                    near_filling[neighbour(x, y, z, opposite[i])] = 1;  // a receiver
                }
            }
        }
    }
#endif

    // Collision: moments of the deviations, then TRT on each opposite pair.
    float drho = 0.0f, jx = 0.0f, jy = 0.0f, jz = 0.0f;
#pragma unroll
    for (int i = 0; i < LATTICE_Q; ++i) {
        drho += f[i];
        jx += ex[i] * f[i];
        jy += ey[i] * f[i];
        jz += ez[i] * f[i];
    }
    const float rho = 1.0f + drho;
    const float inv_rho = 1.0f / rho;
    float ux = jx * inv_rho, uy = jy * inv_rho, uz = jz * inv_rho;
    if (forced) {
        ux += 0.5f * GX;
        uy += 0.5f * GY;
        uz += 0.5f * GZ;
    }
    float u2 = ux * ux + uy * uy + uz * uz;
#if WITH_CLAMP
    if (u2 > CLAMP_U2) {
        const float scale = sqrt(CLAMP_U2 / u2);
        ux *= scale, uy *= scale, uz *= scale;
        u2 = u2 * scale * scale;
        atomic_inc(&status[1]);
    }
#endif
    const float fx = forced ? rho * GX : 0.0f, fy = forced ? rho * GY : 0.0f,
                fz = forced ? rho * GZ : 0.0f;
    const float uf = ux * fx + uy * fy + uz * fz;

    float omega_plus = OMEGA_PLUS, omega_minus = OMEGA_MINUS;
#if COLLISION_SMAGORINSKY
    {
        // Hou et al. 1996: tau_total from |Pi_neq|, Pi_ab = sum_i e_a e_b (f_i - f_i^eq); only
        // the symmetric part of each pair contributes.
        float pxx = 0.0f, pyy = 0.0f, pzz = 0.0f, pxy = 0.0f, pxz = 0.0f, pyz = 0.0f;
#pragma unroll
        for (int i = 1; i < LATTICE_Q; ++i) {
            if (opposite[i] < i) continue;
            const int o = opposite[i];
            const float eu = ex[i] * ux + ey[i] * uy + ez[i] * uz;
            const float even_eq = weight[i] * (drho + rho * (4.5f * eu * eu - 1.5f * u2));
            const float neq = (f[i] + f[o]) - 2.0f * even_eq;
            pxx += ex[i] * ex[i] * neq;
            pyy += ey[i] * ey[i] * neq;
            pzz += ez[i] * ez[i] * neq;
            pxy += ex[i] * ey[i] * neq;
            pxz += ex[i] * ez[i] * neq;
            pyz += ey[i] * ez[i] * neq;
        }
        const float q = sqrt(pxx * pxx + pyy * pyy + pzz * pzz +
                             2.0f * (pxy * pxy + pxz * pxz + pyz * pyz));
        omega_plus = 2.0f / (TAU + sqrt(TAU * TAU + SMAGORINSKY_FACTOR * q * inv_rho));
        omega_minus = omega_plus;
    }
#endif
    const float source_plus = 1.0f - 0.5f * omega_plus;
    const float source_minus = 1.0f - 0.5f * omega_minus;

    f[0] += -omega_plus * (f[0] - weight[0] * (drho - 1.5f * rho * u2)) +
            source_plus * weight[0] * (-3.0f * uf);
#pragma unroll
    for (int i = 1; i < LATTICE_Q; ++i) {
        if (opposite[i] < i) continue;
        const int o = opposite[i];
        const float eu = ex[i] * ux + ey[i] * uy + ez[i] * uz;
        const float ef = ex[i] * fx + ey[i] * fy + ez[i] * fz;
        const float even = 0.5f * (f[i] + f[o]);
        const float odd = 0.5f * (f[i] - f[o]);
        const float even_eq = weight[i] * (drho + rho * (4.5f * eu * eu - 1.5f * u2));
        const float odd_eq = weight[i] * rho * 3.0f * eu;
        const float d_even = -omega_plus * (even - even_eq) +
                             source_plus * weight[i] * (9.0f * eu * ef - 3.0f * uf);
        const float d_odd = -omega_minus * (odd - odd_eq) + source_minus * weight[i] * 3.0f * ef;
        f[i] += d_even + d_odd;
        f[o] += d_even - d_odd;
    }

#pragma unroll
    for (int i = 0; i < LATTICE_Q; ++i) dst[i * CELLS + cell] = f[i];
#if FREE_SURFACE
    if (interface) {
        mass[cell] += dm;
        rho_field[cell] = rho;
    }
#endif
    if (!(rho > 0.0f) || !(u2 <= LATTICE_CS2)) status[0] = 1;
}

#if VW > 1
// ---------------------------------------------------------------------------------------------
// The same sweeps 1-3 for VW consecutive cells along x per work-item, in explicit vector types
// (chosen when VW divides NX). CPU devices such as PoCL do not vectorise the scalar kernel
// across work-items (its per-cell branches), and this runs several times faster there. Every
// per-cell branch becomes a lane mask.

#define VW_CAT(a, b) a##b
#define VW_TYPE(base, n) VW_CAT(base, n)
typedef VW_TYPE(float, VW) floatv;
typedef VW_TYPE(int, VW) intv;
#define VLOAD(p) VW_TYPE(vload, VW)(0, (p))
#define VSTORE(v, p) VW_TYPE(vstore, VW)((v), 0, (p))
#define TO_INTV(v) VW_TYPE(convert_int, VW)(v)

inline intv load_types(__global const uchar* flags, int at) {
    return TO_INTV(VLOAD(flags + at)) & CELL_TYPE_MASK;
}

// IN_PLACE: src and dst are the one buffer, streamed in place in pairs of sweeps (Bailey et
// al.'s AA pattern, as the reference's stream_collide.h). With x the cell and A_j direction
// j's block:
//   two buffers:           arriving A_i[x - e_i], leaving A_opp(i)[x], store A_i[x] (in dst);
//   first sweep (second 0): arriving A_i[x - e_i], leaving A_opp(i)[x], store A_opp(i)[x + e_i];
//   second sweep (1):       arriving A_opp(i)[x], leaving A_i[x - e_i], store A_i[x].
// A work-item stores only where it loaded, so work-items stay independent. A cell's `leaving`
// slots are its neighbours': the sweep reads them only from walls, which do not run. With a
// free surface the mass exchange, which needs them against liquid neighbours, and the values
// from gas run before the sweep (exchange_interface_mass), and the sweep streams what they
// left in the arriving slots.
// With two buffers the sweep also exchanges mass and rebuilds what streams in from gas.
#define SWEEP_EXCHANGES_MASS (FREE_SURFACE && !IN_PLACE)

// The three in arriving_slot and post_slot: leaving is the cell's own post-collision f_opp(i),
// and the first sweep stores f_i where it lies until the second (post_slot streamed); with two
// buffers every slot is the first layout's (SECOND folds to 0) and the store goes to dst.
#if IN_PLACE
#define F_RESTRICT
#define SECOND second
#else
#define F_RESTRICT restrict
#define SECOND 0
#endif
#define ARRIVING_AT(i) (src + arriving_slot((i), cell, SECOND))
#define ARRIVING(i) VLOAD(ARRIVING_AT(i))
#define LEAVING(i) VLOAD(src + post_slot(opposite[i], cell, SECOND))
#define STORE_AT(i) (dst + post_slot((i), cell, IN_PLACE && !second))

#if FREE_SURFACE
// The interface lanes of VW cells from `cell`: the mass exchange and the values streaming in
// from gas, for the two buffers' sweep and, in place, for the pass before it
// (exchange_interface_mass). in[i] holds what streams in along e_i; the cells' own
// post-collision values lie at post_slot(j, cell, second). dm_i = s_i (f_in - f_out), s = 1
// against fluid, against interface the fill of the cell the net flow leaves (donor-cell
// upwinding), nothing against walls and gas. Each value from gas is rebuilt into in[i] with u
// of the cell's last post-collision state (Koerner et al. 2005); a cell with no fluid neighbour
// also hands liquid to the gas it flows into (gas_outflow, lane by lane) and marks the receiver
// in near_filling. Returns dm; *rebuilt gets per lane the bits of the directions rebuilt.
inline floatv exchange_lanes(__global const float* f, int cell, int second, int x, int y, int z,
                             intv interface, floatv* in, __global const uchar* flags,
                             __global const float* fill, __global const int* bubble,
                             __global const float* bubble_rho, __global uchar* near_filling,
                             intv* rebuilt) {
    const floatv own_fill = VLOAD(fill + cell);
    intv from_gas = (intv)(0), fluid_neighbour = (intv)(0);
    floatv dm = (floatv)(0.0f);
#pragma unroll
    for (int i = 1; i < LATTICE_Q; ++i) {
        const int n = cell - direction_offset(i);
        const intv neighbour_type = load_types(flags, n);
        const intv gas = neighbour_type == CELL_GAS;
        const intv fluid = neighbour_type == CELL_FLUID;
        fluid_neighbour |= fluid;
        from_gas |= select((intv)(0), (intv)(1 << i), gas);
        const floatv flow = in[i] - VLOAD(f + post_slot(opposite[i], cell, second));
        const floatv s =
            select(select(own_fill, VLOAD(fill + n), flow > 0.0f), (floatv)(1.0f), fluid);
        dm += select((floatv)(0.0f), s * flow, interface & (neighbour_type != CELL_WALL) & ~gas);
    }
    from_gas = select((intv)(0), from_gas, interface);
    *rebuilt = from_gas;
    if (!any(from_gas != 0)) return dm;
#define POST(j) VLOAD(f + post_slot((j), cell, second))
    floatv prho = (floatv)(0.0f), pjx = prho, pjy = prho, pjz = prho;
#pragma unroll
    for (int j = 0; j < LATTICE_Q; ++j) {
        const floatv own = POST(j);
        prho += own;
        pjx += ex[j] * own;
        pjy += ey[j] * own;
        pjz += ez[j] * own;
    }
    prho += 1.0f;
    const float shift = WITH_FORCE ? 0.5f : 0.0f;
    const floatv ux = pjx / prho - shift * GX, uy = pjy / prho - shift * GY,
                 uz = pjz / prho - shift * GZ;
    const floatv u2 = ux * ux + uy * uy + uz * uz;
#pragma unroll
    for (int i = 1; i < LATTICE_Q; ++i) {
        const intv take = (from_gas & (1 << i)) != 0;
        if (!any(take)) continue;
#if BUBBLES
        float lanes[VW];
        for (int k = 0; k < VW; ++k) {
            const int label = bubble[cell + k - direction_offset(i)];
            lanes[k] = label >= 0 ? bubble_rho[label] : 1.0f;
        }
        const floatv rho_gas = VLOAD(lanes);
#else
        const floatv rho_gas = (floatv)(1.0f);
#endif
        const floatv eu = ex[i] * ux + ey[i] * uy + ez[i] * uz;
        const floatv post_opposite = POST(opposite[i]);
        const floatv value =
            2.0f * weight[i] * ((rho_gas - 1.0f) + rho_gas * (4.5f * eu * eu - 1.5f * u2)) -
            post_opposite;
        in[i] = select(in[i], value, take);
        const floatv out = own_fill * (post_opposite - value);
        const intv sends = take & ~fluid_neighbour & (out > KAPPA);
        if (any(sends)) {
            dm -= select((floatv)(0.0f), out, sends);
            for (int k = 0; k < VW; ++k)
                if (((int*)&sends)[k] != 0) near_filling[neighbour(x + k, y, z, opposite[i])] = 1;
        }
    }
#undef POST
    return dm;
}
#endif

__kernel void stream_collide_vector(__global const float* F_RESTRICT src,
                                    __global float* F_RESTRICT dst,
                                    __global const uchar* restrict flags,
                                    __global const uchar* restrict wall_face,
                                    __global float* restrict mass,
                                    __global float* restrict rho_field,
                                    __global const float* restrict fill,
                                    __global const int* restrict bubble,
                                    __global const float* restrict bubble_rho,
                                    __global int* restrict status,
                                    __global uchar* restrict near_filling,
                                    const int second) {
    const int x = get_global_id(0) * VW, y = get_global_id(1), z = get_global_id(2);
    const int cell = storage_index(x, y, z);
    const intv own_flags = TO_INTV(VLOAD(flags + cell));
    const intv type = own_flags & CELL_TYPE_MASK;
    const intv liquid = (type == CELL_FLUID) | (type == CELL_INTERFACE);
    if (!any(liquid)) return;

    // This cell's own post-collision values are loaded again where needed (they are in cache)
    // rather than kept: 19 more live vectors would spill.
#define OWN(i) VLOAD(src + (i) * CELLS + cell)
    floatv f[LATTICE_Q];
    f[0] = OWN(0);
#if FREE_SURFACE
    const intv interface = type == CELL_INTERFACE;
#endif
#if SWEEP_EXCHANGES_MASS
    floatv dm = (floatv)(0.0f);
#endif
#if PREFETCH_NEXT_ROW
    // 38 streams a row are more than a CPU's prefetchers follow: ask for the next row's lines
    // while this one is computed, as the reference's sweep does (stream_collide.cpp). On PoCL
    // (bench lbm --backend opencl, two runs each, alternating): plain in place 137 and 180 MLUPs
    // without, 187 and 233 with; two buffers 113 and 132 against 172 and 211.
#pragma unroll
    for (int i = 0; i < LATTICE_Q; ++i) {
        __builtin_prefetch(&ARRIVING_AT(i)[SX]);
        __builtin_prefetch(&STORE_AT(i)[SX]);
    }
#endif
    if (all(own_flags == CELL_FLUID)) {
        // Bulk fluid away from walls and interface (no near-wall bit): pure pull, as the
        // reference's vectorised runs; every test below would pass the value through.
#pragma unroll
        for (int i = 1; i < LATTICE_Q; ++i) f[i] = ARRIVING(i);
    } else {
#pragma unroll
        for (int i = 1; i < LATTICE_Q; ++i) {
            const int n = cell - direction_offset(i);
            const intv neighbour_type = load_types(flags, n);
            const intv wall = neighbour_type == CELL_WALL;
            const floatv leaving = LEAVING(i);
            floatv arriving = select(ARRIVING(i), leaving, wall);
#if MOVING_WALLS
            const intv face = TO_INTV(VLOAD(wall_face + n));
            for (int w = 0; w < 6; ++w) {
                const float term = 6.0f * weight[i] *
                                   (ex[i] * wall_ux[w] + ey[i] * wall_uy[w] + ez[i] * wall_uz[w]);
                arriving += select((floatv)(0.0f), (floatv)(term), wall & (face == w + 1));
            }
#endif
            f[i] = arriving;
        }

#if SWEEP_EXCHANGES_MASS
        if (any(interface)) {
            intv rebuilt;
            dm = exchange_lanes(src, cell, 0, x, y, z, interface, f, flags, fill, bubble,
                                bubble_rho, near_filling, &rebuilt);
        }
#endif
    }
    // Every liquid cell feels the body force, droplets and films included. Without a force the
    // force terms are left out, not added as zeros (as the reference's collision leaves them).

    floatv drho = (floatv)(0.0f), jx = drho, jy = drho, jz = drho;
#pragma unroll
    for (int i = 0; i < LATTICE_Q; ++i) {
        drho += f[i];
        jx += ex[i] * f[i];
        jy += ey[i] * f[i];
        jz += ez[i] * f[i];
    }
    const floatv rho = 1.0f + drho;
    const floatv inv_rho = 1.0f / rho;
#if WITH_FORCE
    const floatv gx = (floatv)(GX), gy = (floatv)(GY), gz = (floatv)(GZ);
    floatv ux = jx * inv_rho + 0.5f * gx, uy = jy * inv_rho + 0.5f * gy,
           uz = jz * inv_rho + 0.5f * gz;
#else
    floatv ux = jx * inv_rho, uy = jy * inv_rho, uz = jz * inv_rho;
#endif
    floatv u2 = ux * ux + uy * uy + uz * uz;
#if WITH_CLAMP
    const intv clamped = liquid & (u2 > CLAMP_U2);
    if (any(clamped)) {
        const floatv scale = select((floatv)(1.0f), sqrt(CLAMP_U2 / u2), clamped);
        ux *= scale, uy *= scale, uz *= scale;
        u2 = u2 * scale * scale;
        int count = 0;
        for (int k = 0; k < VW; ++k) count += ((int*)&clamped)[k] != 0;
        atomic_add(&status[1], count);
    }
#endif
#if WITH_FORCE
    const floatv fx = rho * gx, fy = rho * gy, fz = rho * gz;
    const floatv uf = ux * fx + uy * fy + uz * fz;
#endif

    floatv omega_plus = (floatv)(OMEGA_PLUS), omega_minus = (floatv)(OMEGA_MINUS);
#if COLLISION_SMAGORINSKY
    {
        floatv pxx = (floatv)(0.0f), pyy = pxx, pzz = pxx, pxy = pxx, pxz = pxx, pyz = pxx;
#pragma unroll
        for (int i = 1; i < LATTICE_Q; ++i) {
            if (opposite[i] < i) continue;
            const int o = opposite[i];
            const floatv eu = ex[i] * ux + ey[i] * uy + ez[i] * uz;
            const floatv even_eq = weight[i] * (drho + rho * (4.5f * eu * eu - 1.5f * u2));
            const floatv neq = (f[i] + f[o]) - 2.0f * even_eq;
            pxx += (float)(ex[i] * ex[i]) * neq;
            pyy += (float)(ey[i] * ey[i]) * neq;
            pzz += (float)(ez[i] * ez[i]) * neq;
            pxy += (float)(ex[i] * ey[i]) * neq;
            pxz += (float)(ex[i] * ez[i]) * neq;
            pyz += (float)(ey[i] * ez[i]) * neq;
        }
        const floatv q = sqrt(pxx * pxx + pyy * pyy + pzz * pzz +
                              2.0f * (pxy * pxy + pxz * pxz + pyz * pyz));
        omega_plus = 2.0f / (TAU + sqrt(TAU * TAU + SMAGORINSKY_FACTOR * q * inv_rho));
        omega_minus = omega_plus;
    }
#endif
#if WITH_FORCE
    const floatv source_plus = 1.0f - 0.5f * omega_plus;
    const floatv source_minus = 1.0f - 0.5f * omega_minus;
#endif

#if WITH_FORCE
    f[0] += -omega_plus * (f[0] - weight[0] * (drho - 1.5f * rho * u2)) +
            source_plus * weight[0] * (-3.0f * uf);
#else
    f[0] += -omega_plus * (f[0] - weight[0] * (drho - 1.5f * rho * u2));
#endif
#pragma unroll
    for (int i = 1; i < LATTICE_Q; ++i) {
        if (opposite[i] < i) continue;
        const int o = opposite[i];
        const floatv eu = ex[i] * ux + ey[i] * uy + ez[i] * uz;
        const floatv even = 0.5f * (f[i] + f[o]);
        const floatv odd = 0.5f * (f[i] - f[o]);
        const floatv even_eq = weight[i] * (drho + rho * (4.5f * eu * eu - 1.5f * u2));
        const floatv odd_eq = weight[i] * rho * 3.0f * eu;
#if WITH_FORCE
        const floatv ef = ex[i] * fx + ey[i] * fy + ez[i] * fz;
        const floatv d_even = -omega_plus * (even - even_eq) +
                              source_plus * weight[i] * (9.0f * eu * ef - 3.0f * uf);
        const floatv d_odd =
            -omega_minus * (odd - odd_eq) + source_minus * weight[i] * 3.0f * ef;
#else
        const floatv d_even = -omega_plus * (even - even_eq);
        const floatv d_odd = -omega_minus * (odd - odd_eq);
#endif
        f[i] += d_even + d_odd;
        f[o] += d_even - d_odd;
    }

    // Lanes of gas and wall cells keep what they held.
    if (all(liquid)) {
#pragma unroll
        for (int i = 0; i < LATTICE_Q; ++i) VSTORE(f[i], STORE_AT(i));
    } else {
#pragma unroll
        for (int i = 0; i < LATTICE_Q; ++i) {
#if IN_PLACE
            const floatv held = VLOAD(STORE_AT(i));
#else
            const floatv held = OWN(i);
#endif
            VSTORE(select(held, f[i], liquid), STORE_AT(i));
        }
    }
#undef OWN
#if FREE_SURFACE
    if (any(interface)) {
#if SWEEP_EXCHANGES_MASS
        const floatv m = VLOAD(mass + cell);
        VSTORE(select(m, m + dm, interface), mass + cell);
#endif
        const floatv r = VLOAD(rho_field + cell);
        VSTORE(select(r, rho, interface), rho_field + cell);
    }
#endif
    if (any(liquid & (~(rho > 0.0f) | ~(u2 <= LATTICE_CS2)))) status[0] = 1;
}
#endif

// ---------------------------------------------------------------------------------------------
// Periodic faces: ghost cells of a periodic axis copy the opposite interior layer. Launched per
// periodic axis in the order x, y, z over (the other two storage extents, the face's pulled
// directions), so that edges and corners pick up what the earlier axes wrote.
//
// A work-item copies one value. Global ids 0 and 1 are the face's other two coordinates, -1
// based, the one nearer to x first; id 2 picks the side and one of the five directions that
// cross it (the reference's pulled_sides). A work-group then walks one block along a row (y and
// z faces: neighbouring addresses; x faces: one stride), as the reference's copy does. With the
// side first, the slower coordinate across the group and all 19 directions in each work-item,
// the two copies took half the time of the sweep on PoCL (a fifth of the reference's share).
// The directions that cross each face into the interior, PULLED_PER_FACE each, faces x-, x+,
// y-, ...: what a cell pulls from the low ghost layer moves up the axis (e_i > 0), from the high
// one down (generated from common/lattice.h).
#define PULLED_PER_FACE LATTICE_PULLED_PER_FACE
__constant int pulled[6 * PULLED_PER_FACE] = LATTICE_PULLED;

// The work-item's direction (returned), side (0: layer -1, 1: layer N along `axis`), ghost cell
// and the interior cell that ghost mirrors (layer N - 1 or 0); -1 for a work-item past the end
// of its row (the host rounds the rows up to whole groups).
inline int ghost_pair(const int axis, int* side, int* ghost, int* interior) {
    const int a = (int)get_global_id(0) - 1, b = (int)get_global_id(1) - 1;
    if (a + 1 >= (axis == 0 ? SY : SX)) return -1;
    const int slot = get_global_id(2), k = slot % PULLED_PER_FACE;
    *side = slot / PULLED_PER_FACE;
    if (axis == 0) {
        *ghost = storage_index(*side ? NX : -1, a, b);
        *interior = storage_index(*side ? 0 : NX - 1, a, b);
    } else if (axis == 1) {
        *ghost = storage_index(a, *side ? NY : -1, b);
        *interior = storage_index(a, *side ? 0 : NY - 1, b);
    } else {
        *ghost = storage_index(a, b, *side ? NZ : -1);
        *interior = storage_index(a, b, *side ? 0 : NZ - 1);
    }
    return pulled[(2 * axis + *side) * PULLED_PER_FACE + k];
}

// Only the directions pulled across the face: the sweeps read a ghost cell's f_i only when
// streaming it into the interior along e_i, and the free-surface kernels find distributions by
// wrapping; flags and fill are read from every neighbour (the first direction's work-items copy
// them). In place between the sweeps of a pair the fold has just made each ghost slot agree
// with its interior cell, and the interface pass reads there what the first sweep pushed
// across the face: only flags and fill are copied then (`distributions` 0).
__kernel void refresh_periodic_ghosts(const int axis, __global float* restrict f,
                                      __global uchar* restrict flags,
                                      __global float* restrict fill, const int distributions) {
    int side, ghost, source;
    const int i = ghost_pair(axis, &side, &ghost, &source);
    if (i < 0) return;
    if (distributions) f[i * CELLS + ghost] = f[i * CELLS + source];
#if FREE_SURFACE
    if (get_global_id(2) % PULLED_PER_FACE == 0) {
        flags[ghost] = flags[source];
        fill[ghost] = fill[source];
    }
#endif
}

#if IN_PLACE
// After the first in-place sweep: what it pushed across a periodic face into a ghost layer goes
// to the interior cell it belongs to. Block j holds values moving along -e_j, so the low ghost
// layer of an axis holds those of the blocks with e_j > 0 along it, the high one those with
// e_j < 0: the directions pulled across it. Launched per periodic axis in the order z, y, x
// (edges reach their cell last).
__kernel void fold_periodic_ghosts(const int axis, __global float* f) {
    int side, ghost, target;
    const int j = ghost_pair(axis, &side, &ghost, &target);
    if (j < 0) return;
    f[j * CELLS + target] = f[j * CELLS + ghost];
}

// After an odd number of in-place sweeps, the post-collision f_j of x sits in A_opp(j)[x + e_j].
// settle_hold copies blocks j and opp(j) aside (over every storage cell), settle_pair puts each
// back into its own cell (interior cells).
__kernel void settle_hold(const int j, __global const float* f, __global float* held) {
    const int cell = get_global_id(0);
    held[cell] = f[j * CELLS + cell];
    held[CELLS + cell] = f[opposite[j] * CELLS + cell];
}

__kernel void settle_pair(const int j, __global float* f, __global const float* held) {
    const int cell = storage_index(get_global_id(0), get_global_id(1), get_global_id(2));
    const int o = opposite[j];
    f[o * CELLS + cell] = held[cell + direction_offset(o)];
    f[j * CELLS + cell] = held[CELLS + cell + direction_offset(j)];
}
#endif

#if FREE_SURFACE
// ---------------------------------------------------------------------------------------------
// Sweeps 4-6 (Koerner et al. 2005, Thuerey 2007). Each reads what the sweep before it left and
// writes only its own cell; neighbours are found with periodic wrapping, since only the flags,
// fill and distributions have fresh ghost copies.

// The rows (y, z) that sweeps 4-6 visit, as the reference's active rows: those holding an
// interface cell or excess mass, and their neighbour rows in y and z. Every other cell is gas or
// fluid away from the surface and keeps its type, mass and fill, so the kernels leave it at once
// (before, each ran its whole path over every cell: on PoCL the five took 1.7 times the sweep's
// time over the first 300 steps of drop_splash 128^3). find_busy_rows and mark_active_rows run
// after the sweep, which changes neither flags nor excess: the rows are those the reference
// finds at the end of the step before. A row left alone keeps its fill level, carried over into
// the second fill buffer; the marks are cleared at the end of each step, so a row left alone
// holds none for its neighbours to read.
__kernel void find_busy_rows(__global const uchar* restrict flags,
                             __global const float* restrict excess,
                             __global uchar* restrict busy) {
    const int y = get_global_id(0), z = get_global_id(1);
    const int base = storage_index(0, y, z);
    int any = 0;
    for (int x = 0; x < NX; ++x)
        any |= (CELL_TYPE(flags[base + x]) == CELL_INTERFACE) | (excess[base + x] != 0.0f);
    busy[y + NY * z] = (uchar)any;
}

__kernel void mark_active_rows(__global const uchar* restrict busy,
                               __global uchar* restrict active) {
    const int y = get_global_id(0), z = get_global_id(1);
    uchar any = 0;
    for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy) {
            const int ny = wrap(y + dy, NY, PERIODIC_Y), nz = wrap(z + dz, NZ, PERIODIC_Z);
            if (ny >= 0 && nz >= 0 && ny < NY && nz < NZ) any |= busy[ny + NY * nz];
        }
    active[y + NY * z] = any;
}

inline bool row_active(__global const uchar* active, int y, int z) {
    return active[y + NY * z] != 0;
}

// 4a: interface cells that filled, emptied, or have no gas neighbour left (those become fluid).
// Marked cells also tell their neighbours (near_filling, near_emptying), so that 4b looks at
// the neighbourhood of only those cells; the flags are cleared again by 4b.
__kernel void mark_conversions(__global const uchar* restrict flags,
                               __global const float* restrict mass,
                               __global const float* restrict rho_field,
                               __global uchar* restrict conversion,
                               __global uchar* restrict near_filling,
                               __global uchar* restrict near_emptying,
                               __global const float* restrict fill,
                               __global const uchar* restrict active_rows) {
    const int x = get_global_id(0), y = get_global_id(1), z = get_global_id(2);
    if (!row_active(active_rows, y, z)) return;
    const int cell = storage_index(x, y, z);
    uchar mark = MARK_NONE;
    if (CELL_TYPE(flags[cell]) == CELL_INTERFACE) {
        // Spray (thin, touching no fluid and no interface cell at least half full) empties too.
        bool gas_neighbour = false, attached = false;
        for (int i = 1; i < LATTICE_Q; ++i) {
            const int n = neighbour(x, y, z, i);
            const uchar type = CELL_TYPE(flags[n]);
            gas_neighbour |= type == CELL_GAS;
            attached |= type == CELL_FLUID ||
                        (type == CELL_INTERFACE && fill[n] >= SPRAY_ATTACHED_FILL);
        }
        const float m = mass[cell], rho = rho_field[cell];
        if (m > (1.0f + KAPPA) * rho || !gas_neighbour)
            mark = MARK_TO_FLUID;
        else if (m < -KAPPA * rho || (!attached && m < SPRAY_FILL * rho))
            mark = MARK_TO_GAS;
        if (mark != MARK_NONE) {
            __global uchar* near = mark == MARK_TO_FLUID ? near_filling : near_emptying;
            for (int i = 1; i < LATTICE_Q; ++i) near[neighbour(x, y, z, i)] = 1;
        }
    }
    conversion[cell] = mark;
}

inline bool next_to_mark(__global const uchar* conversion, int x, int y, int z, uchar mark) {
    for (int i = 1; i < LATTICE_Q; ++i)
        if (conversion[neighbour(x, y, z, i)] == mark) return true;
    return false;
}

// An emptied cell turns to gas only when no neighbour fills: filling wins.
inline bool turns_to_gas(__global const uchar* conversion, int x, int y, int z) {
    return conversion[storage_index(x, y, z)] == MARK_TO_GAS &&
           !next_to_mark(conversion, x, y, z, MARK_TO_FLUID);
}

inline bool has_fluid_neighbour(__global const uchar* flags, int cell) {
    for (int i = 1; i < LATTICE_Q; ++i)
        if (CELL_TYPE(flags[cell + direction_offset(i)]) == CELL_FLUID) return true;
    return false;
}

// What the gas cell (x, y, z) receives from its interface neighbours with no fluid neighbour,
// each share computed from the sender's post-collision state of the last step (in `post_f`,
// laid out as `streamed` says) exactly as the sender computed it (the two buffers' streaming
// kernel, or exchange_interface_mass in place).
inline float liquid_from_droplets(__global const uchar* flags, __global const float* post_f,
                                  int streamed, __global const float* fill,
                                  __global const int* bubble, __global const float* bubble_rho,
                                  int x, int y, int z) {
    float received = 0.0f;
    for (int i = 1; i < LATTICE_Q; ++i) {
        const int sender = neighbour(x, y, z, i);
        if (CELL_TYPE(flags[sender]) != CELL_INTERFACE || has_fluid_neighbour(flags, sender))
            continue;
        float post[LATTICE_Q];
        for (int j = 0; j < LATTICE_Q; ++j) post[j] = post_f[post_slot(j, sender, streamed)];
        float ux, uy, uz;
        post_collision_velocity(post, &ux, &uy, &uz);
        const float u2 = ux * ux + uy * uy + uz * uz;
#if BUBBLES
        const float rho_gas = bubble_rho[bubble[sender - direction_offset(i)]];
#else
        const float rho_gas = 1.0f;
#endif
        const float post_opposite = post[opposite[i]];
        const float rebuilt = rebuilt_from_gas(i, rho_gas, ux, uy, uz, u2, post_opposite);
        received += gas_outflow(post_opposite, rebuilt, fill[sender]);
    }
    return received;
}

#if IN_PLACE
// Sweeps 1-2 of the interface cells in place, before the streaming sweep while the buffer still
// holds the previous step's post-collision state (as the reference's exchange_interface_mass):
// the mass exchange and the values from gas of the two buffers' streaming kernel, lane for lane
// its arithmetic in its order, each value rebuilt from gas written into the slot the sweep
// streams it in from (that slot belongs to this cell alone: it streams from a gas cell). An
// interface cell with no fluid neighbour (a droplet) marks the gas cells it hands liquid to in
// near_filling, as that sweep does. `second`: the sweep to come is the second of a pair.
//
// VW cells a work-item, as the sweep (IN_PLACE needs VW > 1). The pass is bound by the latency
// of its scattered loads (each cell reads 37 values from 19 blocks far apart): one cell at a
// time with a branch per neighbour took 2.5 ms a step on PoCL at 128^3 (a quarter of the step),
// where the unrolled, branch-free lanes issue the loads together.
__kernel void exchange_interface_mass(__global float* restrict f,
                                      __global const uchar* restrict flags,
                                      __global float* restrict mass,
                                      __global const float* restrict fill,
                                      __global const int* restrict bubble,
                                      __global const float* restrict bubble_rho,
                                      __global uchar* restrict near_filling,
                                      __global const uchar* restrict active_rows,
                                      const int second) {
    const int x = get_global_id(0) * VW, y = get_global_id(1), z = get_global_id(2);
    if (!row_active(active_rows, y, z)) return;
    const int cell = storage_index(x, y, z);
    const intv interface = load_types(flags, cell) == CELL_INTERFACE;
    if (!any(interface)) return;
    floatv in[LATTICE_Q];
#pragma unroll
    for (int i = 1; i < LATTICE_Q; ++i) in[i] = VLOAD(f + arriving_slot(i, cell, second));
    intv rebuilt;
    const floatv dm = exchange_lanes(f, cell, second, x, y, z, interface, in, flags, fill, bubble,
                                     bubble_rho, near_filling, &rebuilt);
#pragma unroll
    for (int i = 1; i < LATTICE_Q; ++i) {
        const intv take = (rebuilt & (1 << i)) != 0;
        if (!any(take)) continue;
        // The other lanes' slots are their own cells' (and get back what they held).
        __global float* at = f + arriving_slot(i, cell, second);
        VSTORE(select(VLOAD(at), in[i], take), at);
    }
    const floatv m = VLOAD(mass + cell);
    VSTORE(select(m, m + dm, interface), mass + cell);
}

// After exchange_interface_mass, before the sweep: each gas cell a droplet marked sums its
// shares from the senders' values, which that pass left in place, into its mass (0 in every
// gas cell until then) for convert_cells. One work-item a row (y, z): few cells are marked.
__kernel void receive_from_droplets(__global const float* restrict f,
                                    __global const uchar* restrict flags,
                                    __global float* restrict mass,
                                    __global const float* restrict fill,
                                    __global const int* restrict bubble,
                                    __global const float* restrict bubble_rho,
                                    __global const uchar* restrict near_filling,
                                    __global const uchar* restrict active_rows, const int second) {
    const int y = get_global_id(0), z = get_global_id(1);
    if (!row_active(active_rows, y, z)) return;
    const int base = storage_index(0, y, z);
    for (int x = 0; x < NX; ++x) {
        if (near_filling[base + x] == 0 || CELL_TYPE(flags[base + x]) != CELL_GAS) continue;
        mass[base + x] =
            liquid_from_droplets(flags, f, second, fill, bubble, bubble_rho, x, y, z);
    }
}
#endif

// 4b: the type of every cell after the step. Filled cells turn fluid, emptied ones gas, each
// holding its excess; gas next to a filled cell, or receiving liquid from a droplet, becomes
// interface at the equilibrium of its liquid neighbours' mean rho and u, with what it
// received; fluid next to a cell turning to gas becomes interface. `previous` is the two
// buffers' state before the sweep; in place (`streamed`: between the sweeps of a pair) the
// distributions are found and set with post_slot.
__kernel void convert_cells(__global const uchar* restrict flags,
                            __global const uchar* restrict conversion, __global float* restrict f,
                            __global float* restrict mass, __global float* restrict rho_field,
                            __global float* restrict excess,
                            __global uchar* restrict next_flags,
                            __global uchar* restrict near_filling,
                            __global uchar* restrict near_emptying,
                            __global const float* restrict previous,
                            __global const float* restrict fill,
                            __global const int* restrict bubble,
                            __global const float* restrict bubble_rho,
                            __global const uchar* restrict active_rows, int streamed) {
    const int x = get_global_id(0), y = get_global_id(1), z = get_global_id(2);
    if (!row_active(active_rows, y, z)) return;
    const int cell = storage_index(x, y, z);
    streamed = IN_PLACE && streamed;  // with two buffers always 0, known to the compiler
    uchar next = flags[cell];
    const uchar type = CELL_TYPE(next);
    const uchar mark = conversion[cell];
    const bool filling_near = near_filling[cell] != 0, emptying_near = near_emptying[cell] != 0;
    if (filling_near) near_filling[cell] = 0;
    if (emptying_near) near_emptying[cell] = 0;
#if IN_PLACE
    // Computed before the sweep overwrote the senders' values (exchange_interface_mass), and
    // kept in the gas cell's mass, which is 0 otherwise.
    const float received = type == CELL_GAS ? mass[cell] : 0.0f;
#else
    const float received = type == CELL_GAS && filling_near
                               ? liquid_from_droplets(flags, previous, 0, fill, bubble,
                                                      bubble_rho, x, y, z)
                               : 0.0f;
#endif
    if (mark == MARK_TO_FLUID) {
        next = (next & ~CELL_TYPE_MASK) | CELL_FLUID;
        excess[cell] += mass[cell] - rho_field[cell];
        mass[cell] = rho_field[cell];
    } else if (mark == MARK_TO_GAS && turns_to_gas(conversion, x, y, z)) {
        next = (next & ~CELL_TYPE_MASK) | CELL_GAS;
        excess[cell] += mass[cell];
        mass[cell] = 0.0f;
    } else if (type == CELL_GAS && filling_near &&
               (received > 0.0f || next_to_mark(conversion, x, y, z, MARK_TO_FLUID))) {
        float rho_sum = 0.0f, ux = 0.0f, uy = 0.0f, uz = 0.0f;
        int count = 0;
        for (int i = 1; i < LATTICE_Q; ++i) {
            const int cx = wrap(x + ex[i], NX, PERIODIC_X), cy = wrap(y + ey[i], NY, PERIODIC_Y),
                      cz = wrap(z + ez[i], NZ, PERIODIC_Z);
            const uchar nt = CELL_TYPE(flags[storage_index(cx, cy, cz)]);
            if (nt != CELL_FLUID && nt != CELL_INTERFACE) continue;
            float drho = 0.0f, jx = 0.0f, jy = 0.0f, jz = 0.0f;
            for (int j = 0; j < LATTICE_Q; ++j) {
                const float v = f[post_slot_wrapped(j, cx, cy, cz, streamed)];
                drho += v;
                jx += ex[j] * v;
                jy += ey[j] * v;
                jz += ez[j] * v;
            }
            const float rho = drho + 1.0f;
            const float shift = WITH_FORCE ? 0.5f : 0.0f;
            rho_sum += rho;
            ux += jx / rho - shift * GX;
            uy += jy / rho - shift * GY;
            uz += jz / rho - shift * GZ;
            ++count;
        }
        const float inv = 1.0f / (float)count;
        const float rho = rho_sum * inv;
        // Stored momentum of a forced state at rest velocity u: rho (u + g/2) (Guo).
        const float vx = ux * inv + 0.5f * GX, vy = uy * inv + 0.5f * GY,
                    vz = uz * inv + 0.5f * GZ;
        const float v2 = vx * vx + vy * vy + vz * vz;
        for (int i = 0; i < LATTICE_Q; ++i) {
            const float eu = ex[i] * vx + ey[i] * vy + ez[i] * vz;
            const float value =
                weight[i] * ((rho - 1.0f) + rho * (3.0f * eu + 4.5f * eu * eu - 1.5f * v2));
            f[post_slot_wrapped(i, x, y, z, streamed)] = value;
            // Across a periodic face also the ghost slot, where the interface pass reads it.
            if (streamed) f[post_slot(i, cell, streamed)] = value;
        }
        mass[cell] = received;
        rho_field[cell] = rho;
        next = (next & ~CELL_TYPE_MASK) | CELL_INTERFACE;
    } else if (type == CELL_FLUID && emptying_near) {
        bool next_to_new_gas = false;
        for (int i = 1; i < LATTICE_Q && !next_to_new_gas; ++i) {
            const int cx = wrap(x + ex[i], NX, PERIODIC_X), cy = wrap(y + ey[i], NY, PERIODIC_Y),
                      cz = wrap(z + ez[i], NZ, PERIODIC_Z);
            next_to_new_gas = inside(cx, cy, cz) && turns_to_gas(conversion, cx, cy, cz);
        }
        if (next_to_new_gas) {
            float drho = 0.0f;
            for (int j = 0; j < LATTICE_Q; ++j) drho += f[post_slot_wrapped(j, x, y, z, streamed)];
            mass[cell] = drho + 1.0f;
            rho_field[cell] = drho + 1.0f;
            next = (next & ~CELL_TYPE_MASK) | CELL_INTERFACE;
        }
    }
    next_flags[cell] = next;
}

// Outward surface normal from the fill levels (central differences), pointing into the gas.
inline float3 surface_normal(__global const float* fill, int x, int y, int z) {
    const int xm = wrap(x - 1, NX, PERIODIC_X), xp = wrap(x + 1, NX, PERIODIC_X);
    const int ym = wrap(y - 1, NY, PERIODIC_Y), yp = wrap(y + 1, NY, PERIODIC_Y);
    const int zm = wrap(z - 1, NZ, PERIODIC_Z), zp = wrap(z + 1, NZ, PERIODIC_Z);
    return (float3)(0.5f * (fill[storage_index(xm, y, z)] - fill[storage_index(xp, y, z)]),
                    0.5f * (fill[storage_index(x, ym, z)] - fill[storage_index(x, yp, z)]),
                    0.5f * (fill[storage_index(x, y, zm)] - fill[storage_index(x, y, zp)]));
}

// Share of a holder's excess for its neighbour in direction i: even, or along the normal
// (towards the gas when the excess is positive, towards the liquid when negative).
inline float excess_share(float3 normal, float held, int i) {
#if EXCESS_NORMAL
    const float en = ex[i] * normal.x + ey[i] * normal.y + ez[i] * normal.z;
    return fmax(0.0f, held > 0.0f ? en : -en);
#else
    return 1.0f;
#endif
}

// 5a: each holder of excess mass sums the weights of its interface takers; a negative total
// marks even shares where the normal points away from every taker.
__kernel void weigh_excess_takers(__global const uchar* restrict next_flags,
                                  __global const float* restrict excess,
                                  __global const float* restrict fill,
                                  __global float* restrict excess_weight,
                                  __global const uchar* restrict active_rows) {
    const int x = get_global_id(0), y = get_global_id(1), z = get_global_id(2);
    if (!row_active(active_rows, y, z)) return;
    const int cell = storage_index(x, y, z);
    const float held = excess[cell];
    float total = 0.0f;
    if (held != 0.0f) {
        float3 normal = (float3)(0.0f);
#if EXCESS_NORMAL
        normal = surface_normal(fill, x, y, z);
#endif
        int takers = 0;
        for (int i = 1; i < LATTICE_Q; ++i) {
            if (CELL_TYPE(next_flags[neighbour(x, y, z, i)]) != CELL_INTERFACE) continue;
            total += excess_share(normal, held, i);
            ++takers;
        }
        if (EXCESS_NORMAL && total == 0.0f) total = -(float)takers;
    }
    excess_weight[cell] = total;
}

// 5b and 6: interface cells gather their shares; every cell gets its fill level. The fill is
// written to a second buffer: the normals of 5b read the previous fill levels.
__kernel void gather_excess_and_fill(__global const uchar* restrict next_flags,
                                     __global const float* restrict excess,
                                     __global const float* restrict excess_weight,
                                     __global float* restrict mass,
                                     __global const float* restrict rho_field,
                                     __global const float* restrict fill,
                                     __global float* restrict next_fill,
                                     __global const uchar* restrict active_rows) {
    const int x = get_global_id(0), y = get_global_id(1), z = get_global_id(2);
    if (!row_active(active_rows, y, z)) {
        const int cell = storage_index(x, y, z);
        next_fill[cell] = fill[cell];
        return;
    }
    const int cell = storage_index(x, y, z);
    const uchar type = CELL_TYPE(next_flags[cell]);
    float level = 0.0f;
    if (type == CELL_INTERFACE) {
        float gained = 0.0f;
        for (int i = 1; i < LATTICE_Q; ++i) {
            const int cx = wrap(x + ex[i], NX, PERIODIC_X), cy = wrap(y + ey[i], NY, PERIODIC_Y),
                      cz = wrap(z + ez[i], NZ, PERIODIC_Z);
            const int n = storage_index(cx, cy, cz);
            const float held = excess[n], total = excess_weight[n];
            if (held == 0.0f || total == 0.0f) continue;
            float share = 1.0f;
#if EXCESS_NORMAL
            // The holder hands its excess on along the opposite direction.
            if (total > 0.0f)
                share = excess_share(surface_normal(fill, cx, cy, cz), held, opposite[i]);
#endif
            gained += held * share / fabs(total);
        }
        const float m = mass[cell] + gained;
        mass[cell] = m;
        level = clamp(m / rho_field[cell], 0.0f, 1.0f);
    } else if (type == CELL_FLUID) {
        level = 1.0f;
    }
    next_fill[cell] = level;
}

// Holders that handed their excess on keep none; the new flags take over; the marks are cleared.
__kernel void finish_conversion(__global const uchar* restrict next_flags,
                                __global const float* restrict excess_weight,
                                __global float* restrict excess, __global uchar* restrict flags,
                                __global uchar* restrict conversion,
                                __global const uchar* restrict active_rows) {
    const int x = get_global_id(0), y = get_global_id(1), z = get_global_id(2);
    if (!row_active(active_rows, y, z)) return;
    const int cell = storage_index(x, y, z);
    if (excess_weight[cell] != 0.0f) excess[cell] = 0.0f;
    flags[cell] = next_flags[cell];
    conversion[cell] = MARK_NONE;
}
#endif
