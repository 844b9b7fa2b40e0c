// GLSL translation of gpu/cl/kernels/trace/dda.cl: the lattice walk, the cells (or blocks of
// cells) a ray crosses, in order, with the t range in each. Reference counterpart:
// reference/render/dda.h.
//
// Differs from dda.cl: the lattice and the ray's arrays are passed by value, the walk and the
// clipped range as inout parameters (GLSL has no pointers); `done` stays an int as in the CL;
// the loops over the three axes of clip_lattice and walk_init are a function per axis, called
// with each axis' literal (clip_axis says why), with the same LOOP_TICKs.

struct Lattice {
    int offset[3];
    int size;
    int lower[3];
    int upper[3];
};

// The stepping state in vectors, as dda.cl keeps it: every axis' next plane t a step ahead, the
// stepping axes a mask.
struct Walk {
    Lattice lat;
    vec3 ov, dv;
    ivec3 cell, step;
    ivec3 ahead;          // the plane of t_after relative to the cell: 2 up, -1 down, 0 still
    vec3 t_next, t_after;  // the next plane's t and the one after it, per axis
    float t_in, t_out, t_stop;
    int done;
};

float plane_t(Lattice lat, int a, int plane, float o[3], float d[3]) {
    precise float coordinate = float(lat.offset[a] + plane * lat.size) + 0.5f;
    precise float t = (coordinate - o[a]) / d[a];
    return t;
}

// Axis a of clip_lattice (the CL's loop body): narrows [a0, a1]; false when the ray misses the
// box along a. Called once per axis with a literal, so every array index is a constant (the
// loop's indices, variable, put the arrays in per-lane memory on llvmpipe).
bool clip_axis(Lattice lat, int a, float o[3], float d[3], inout float a0, inout float a1) {
    LOOP_TICK;
    if (d[a] == 0.0f) {
        precise float lo = float(lat.offset[a] + lat.lower[a] * lat.size) + 0.5f;
        precise float hi = float(lat.offset[a] + lat.upper[a] * lat.size) + 0.5f;
        return o[a] >= lo && o[a] <= hi;
    }
    float t_lo = plane_t(lat, a, lat.lower[a], o, d);
    float t_hi = plane_t(lat, a, lat.upper[a], o, d);
    if (d[a] < 0.0f) {
        float s = t_lo;
        t_lo = t_hi;
        t_hi = s;
    }
    a0 = cl_fmax(a0, t_lo);
    a1 = cl_fmin(a1, t_hi);
    return true;
}

// The part of [t0, t1] inside the lattice's closed box; false when empty or a point.
bool clip_lattice(Lattice lat, float o[3], float d[3], inout float t0, inout float t1) {
    float a0 = t0, a1 = t1;
    // The axes in order; && stops at the first that misses, as the CL loop's return does.
    if (!(clip_axis(lat, 0, o, d, a0, a1) && clip_axis(lat, 1, o, d, a0, a1) &&
          clip_axis(lat, 2, o, d, a0, a1)))
        return false;
    if (!(a0 < a1)) return false;
    t0 = a0;
    t1 = a1;
    return true;
}

// Axis a of walk_init's second loop (the CL's loop body): the starting cell along a, its step,
// next plane and the plane after it (each plane t once). Called once per axis with a literal
// (clip_axis says why).
void walk_init_axis(inout Walk w, Lattice lat, int a, float o[3], float d[3], float t0) {
    LOOP_TICK;
    int lower = lat.lower[a], upper = lat.upper[a];
    if (d[a] == 0.0f) {
        precise float i = floor((o[a] - 0.5f - float(lat.offset[a])) / float(lat.size));
        w.cell[a] = int(clamp(i, float(lower), float(upper - 1)));
        return;
    }
    precise float x = o[a] + t0 * d[a];
    precise float i = floor((x - 0.5f - float(lat.offset[a])) / float(lat.size));
    int c = int(clamp(i, float(lower), float(upper - 1)));
    if (d[a] > 0.0f) {
        w.step[a] = 1;
        w.ahead[a] = 2;
        float t_exit = plane_t(lat, a, c + 1, o, d);
        while (c + 1 < upper && t_exit <= t0) {
            LOOP_TICK;
            ++c;
            t_exit = plane_t(lat, a, c + 1, o, d);
        }
        float t_entry = plane_t(lat, a, c, o, d);
        while (c > lower && t_entry > t0) {
            LOOP_TICK;
            --c;
            t_exit = t_entry;
            t_entry = plane_t(lat, a, c, o, d);
        }
        w.t_next[a] = t_exit;
        w.t_after[a] = plane_t(lat, a, c + 2, o, d);
    } else {
        w.step[a] = -1;
        w.ahead[a] = -1;
        float t_exit = plane_t(lat, a, c, o, d);
        while (c > lower && t_exit <= t0) {
            LOOP_TICK;
            --c;
            t_exit = plane_t(lat, a, c, o, d);
        }
        float t_entry = plane_t(lat, a, c + 1, o, d);
        while (c + 1 < upper && t_entry > t0) {
            LOOP_TICK;
            ++c;
            t_exit = t_entry;
            t_entry = plane_t(lat, a, c + 1, o, d);
        }
        w.t_next[a] = t_exit;
        w.t_after[a] = plane_t(lat, a, c - 1, o, d);
    }
    w.cell[a] = c;
}

void walk_init(out Walk w, Lattice lat, float o[3], float d[3], float t_start, float t_stop) {
    w.lat = lat;
    w.done = 1;
    LOOP_TICK;
    LOOP_TICK;
    LOOP_TICK;  // the three iterations of the CL's first loop, unrolled here
    w.ov = vec3(o[0], o[1], o[2]);
    w.dv = vec3(d[0], d[1], d[2]);
    w.t_next = vec3(INF_F);
    w.t_after = vec3(INF_F);
    w.step = ivec3(0);
    w.ahead = ivec3(0);
    w.cell = ivec3(0);
    float t0 = t_start, t1 = t_stop;
    if (!clip_lattice(lat, o, d, t0, t1)) return;
    w.t_in = t0;
    w.t_stop = t1;
    walk_init_axis(w, lat, 0, o, d, t0);
    walk_init_axis(w, lat, 1, o, d, t0);
    walk_init_axis(w, lat, 2, o, d, t0);
    w.t_out = cl_fmin(cl_fmin(w.t_next[0], w.t_next[1]), cl_fmin(w.t_next[2], w.t_stop));
    w.done = 0;
}

// One step: every axis whose next plane is at t steps (ties together), takes the plane after as
// its next and computes the one after that (each lane as plane_t does; inf or NaN where the
// direction is 0, masked). The walk never steps out of the lattice's box: its range was clipped
// to it, so it is done (t_out >= t_stop) first.
void walk_advance(inout Walk w) {
    if (w.done != 0) return;
    if (w.t_out >= w.t_stop) {
        w.done = 1;
        return;
    }
    float t = w.t_out;
    bvec3 moves = equal(w.t_next, vec3(t));
    w.cell += ivec3(moves) * w.step;
    ivec3 offset = ivec3(w.lat.offset[0], w.lat.offset[1], w.lat.offset[2]);
    precise vec3 coordinate = vec3(offset + (w.cell + w.ahead) * w.lat.size) + 0.5f;
    precise vec3 after = (coordinate - w.ov) / w.dv;
    w.t_next = mix(w.t_next, w.t_after, moves);
    w.t_after = mix(w.t_after, after, moves);
    w.t_in = t;
    w.t_out = cl_fmin(cl_fmin(w.t_next[0], w.t_next[1]), cl_fmin(w.t_next[2], w.t_stop));
}

// Whether the walk is still inside the block the block walk is in (and not done).
bool walk_in_block(Walk walk, Walk block) {
    return walk.done == 0 && walk.t_in < block.t_out;
}
