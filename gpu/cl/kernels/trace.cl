// The volume tracer, the photon map and the single-ray log on the device, OpenCL C 1.2, float.
//
// A second implementation of the reference renderer's specification (reference/render:
// tracer.h, dda.h, iso_intersect.h, optics.h, photon_map.h), written for one work-item per pixel
// or per photon: the scene (floor quad, boxes, the liquid's box) is analytic here, with no BVH;
// the recursion of the Whitted tracer is an explicit stack of rays, each carrying the weight
// (throughput) its radiance has in the pixel; the caustic map is splatted with fixed-point
// integer atomics, so its sums do not depend on the order in which photons arrive.
//
// The host prepends the scene as #defines (cl_renderer.cpp, scene_defines):
//   NX NY NZ                      cells of the volume (0 0 0: no liquid)
//   BLOCK BX BY BZ                min/max blocks of BLOCK^3 dual cells per axis
//   ISO VOLUME_ORIGIN_X/Y/Z CELL_SIZE
//   NORMALS_SMOOTH METHOD_CAST CAST_STEP CAST_BISECTION METHOD_MESH MESH_AT MESH_TRIANGLES
//   MAX_DEPTH IOR ABSORPTION_R/G/B WITH_ABSORPTION OFFSET
//   FLOOR_Y FLOOR_X0 FLOOR_X1 FLOOR_Z0 FLOOR_Z1 BOARD_SQUARE BOARD_COLOR0/1_R/G/B
//   OUTSIDE_R/G/B UNLIT BOX_COUNT
//   LIGHT_TYPE (0 none, 1 point, 2 directional) LIGHT_X/Y/Z (position or direction)
//   LIGHT_R/G/B (colour times intensity)
//   SKY_R/G/B WITH_ENV_MAP ENV_W ENV_H
//   WITH_CAUSTICS MAP_X0 MAP_Z0 MAP_TEXEL MAP_NX MAP_NZ
//   CAM_* (position, forward, right, up, tan_half_w, tan_half_h) WIDTH HEIGHT SPP SEED
//   the emitter's constants EMIT_* for the photon kernel
// and the event kinds EV_* of common/ray_log.h (generated, never typed here).

#pragma OPENCL FP_CONTRACT OFF

// Positions between bounces (ray origins, hit points, the floor and box planes) are kept in
// double where the device has doubles, as the reference keeps its scene in double: a ray that
// refracts five times would otherwise carry five float roundings of a point 50 cells from the
// origin. The walk, the roots, normals and optics are float either way.
// LBMTRACE_FLOAT_ONLY (the host's LBMTRACE_CL_FLOAT_ONLY=1) takes the float path on a device
// that has doubles, so that path is tested where there is no device without them.
#if defined(cl_khr_fp64) && !defined(LBMTRACE_FLOAT_ONLY)
#define USE_DOUBLE 1
#else
#define USE_DOUBLE 0
#endif
#if USE_DOUBLE
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
typedef double real;
typedef double3 real3;
#define convert_real3 convert_double3
#else
typedef float real;
typedef float3 real3;
#define convert_real3 convert_float3
#endif

#define PI_F 3.14159265358979f
#define INF_F INFINITY
// tracer.cpp: below this cosine a new origin moves along the normal.
#define MIN_OFFSET_COSINE 0.01f
// iso_intersect.cpp
#define MAX_REFINEMENT_STEPS 100
#define ROOT_TOLERANCE 1e-6f

// ---- vector helpers -------------------------------------------------------------------------
// As glm computes them (the reference's library), not as the built-ins may (fused, or with a
// reciprocal square root of a few ulp): (x + y) + z, sqrt of that, and v * (1 / sqrt).

float dot3(float3 a, float3 b) {
    const float x = a.x * b.x, y = a.y * b.y, z = a.z * b.z;
    return x + y + z;
}
float length3(float3 v) {
    return sqrt(dot3(v, v));
}
float3 normalize3(float3 v) {
    return v * (1.0f / sqrt(dot3(v, v)));
}

// ---- the volume ---------------------------------------------------------------------------

#define WITH_LIQUID (NX > 0 && NY > 0 && NZ > 0)

float cell_value(__global const float* v, int i, int j, int k) {
    if (i < 0 || j < 0 || k < 0 || i >= NX || j >= NY || k >= NZ) return 0.0f;
    return v[i + NX * (j + NY * k)];
}

void dual_corners(__global const float* v, int3 c, float corners[8]) {
    for (int n = 0; n < 8; ++n)
        corners[n] = cell_value(v, c.x + (n & 1), c.y + ((n >> 1) & 1), c.z + ((n >> 2) & 1));
}

float trilinear8(const float c[8], float3 l) {
    const float c00 = c[0] + l.x * (c[1] - c[0]), c10 = c[2] + l.x * (c[3] - c[2]);
    const float c01 = c[4] + l.x * (c[5] - c[4]), c11 = c[6] + l.x * (c[7] - c[6]);
    const float c0 = c00 + l.y * (c10 - c00), c1 = c01 + l.y * (c11 - c01);
    return c0 + l.z * (c1 - c0);
}

int3 dual_cell_at(float3 p) {
    return (int3)((int)floor(p.x - 0.5f), (int)floor(p.y - 0.5f), (int)floor(p.z - 0.5f));
}

float3 dual_origin(int3 c) {
    return convert_float3(c) + 0.5f;
}

// The interpolant at p (cells), 0 outside the dual grid's box.
float sample_volume(__global const float* v, float3 p) {
    const float hx = (float)NX + 0.5f, hy = (float)NY + 0.5f, hz = (float)NZ + 0.5f;
    if (!(p.x >= -0.5f && p.y >= -0.5f && p.z >= -0.5f && p.x <= hx && p.y <= hy && p.z <= hz))
        return 0.0f;
    const int3 c = dual_cell_at(p);
    float corners[8];
    dual_corners(v, c, corners);
    return trilinear8(corners, p - dual_origin(c));
}

// The min/max grid: one work-item per block of BLOCK^3 dual cells (dual cells -1 .. N-1 per axis,
// whose corners are cells -1 .. N).
__kernel void build_min_max(__global const float* v, __global float2* ranges) {
    const int bx = get_global_id(0), by = get_global_id(1), bz = get_global_id(2);
    if (bx >= BX || by >= BY || bz >= BZ) return;
    const int3 lo = (int3)(-1, -1, -1) + BLOCK * (int3)(bx, by, bz);
    const int3 hi = min(lo + BLOCK, (int3)(NX, NY, NZ));
    float a = cell_value(v, lo.x, lo.y, lo.z), b = a;
    for (int k = lo.z; k <= hi.z; ++k)
        for (int j = lo.y; j <= hi.y; ++j)
            for (int i = lo.x; i <= hi.x; ++i) {
                const float x = cell_value(v, i, j, k);
                a = fmin(a, x);
                b = fmax(b, x);
            }
    ranges[bx + BX * (by + BY * bz)] = (float2)(a, b);
}

// ---- the lattice walk (dda.h) -------------------------------------------------------------

typedef struct {
    int offset[3];
    int size;
    int lower[3];
    int upper[3];
} Lattice;

typedef struct {
    Lattice lat;
    float o[3], d[3];
    int cell[3], step[3], exit[3];
    float t_next[3];
    float t_in, t_out, t_stop;
    int done;
} Walk;

float plane_t(const Lattice* lat, int a, int plane, const float* o, const float* d) {
    const float coordinate = (float)(lat->offset[a] + plane * lat->size) + 0.5f;
    return (coordinate - o[a]) / d[a];
}

// The part of [t0, t1] inside the lattice's closed box; false when empty or a point.
bool clip_lattice(const Lattice* lat, const float* o, const float* d, float* t0, float* t1) {
    float a0 = *t0, a1 = *t1;
    for (int a = 0; a < 3; ++a) {
        if (d[a] == 0.0f) {
            const float lo = (float)(lat->offset[a] + lat->lower[a] * lat->size) + 0.5f;
            const float hi = (float)(lat->offset[a] + lat->upper[a] * lat->size) + 0.5f;
            if (!(o[a] >= lo && o[a] <= hi)) return false;
            continue;
        }
        float t_lo = plane_t(lat, a, lat->lower[a], o, d);
        float t_hi = plane_t(lat, a, lat->upper[a], o, d);
        if (d[a] < 0.0f) {
            const float s = t_lo;
            t_lo = t_hi;
            t_hi = s;
        }
        a0 = fmax(a0, t_lo);
        a1 = fmin(a1, t_hi);
    }
    if (!(a0 < a1)) return false;
    *t0 = a0;
    *t1 = a1;
    return true;
}

void walk_init(Walk* w, const Lattice* lat, const float* o, const float* d, float t_start,
               float t_stop) {
    w->lat = *lat;
    w->done = 1;
    for (int a = 0; a < 3; ++a) {
        w->o[a] = o[a];
        w->d[a] = d[a];
        w->t_next[a] = INF_F;
        w->step[a] = 0;
        w->exit[a] = 0;
        w->cell[a] = 0;
    }
    float t0 = t_start, t1 = t_stop;
    if (!clip_lattice(lat, o, d, &t0, &t1)) return;
    w->t_in = t0;
    w->t_stop = t1;
    for (int a = 0; a < 3; ++a) {
        const int lower = lat->lower[a], upper = lat->upper[a];
        if (d[a] == 0.0f) {
            const float i = floor((o[a] - 0.5f - (float)lat->offset[a]) / (float)lat->size);
            w->cell[a] = (int)clamp(i, (float)lower, (float)(upper - 1));
            continue;
        }
        const float x = o[a] + t0 * d[a];
        const float i = floor((x - 0.5f - (float)lat->offset[a]) / (float)lat->size);
        int c = (int)clamp(i, (float)lower, (float)(upper - 1));
        if (d[a] > 0.0f) {
            w->step[a] = 1;
            w->exit[a] = upper;
            while (c + 1 < upper && plane_t(lat, a, c + 1, o, d) <= t0) ++c;
            while (c > lower && plane_t(lat, a, c, o, d) > t0) --c;
            w->t_next[a] = plane_t(lat, a, c + 1, o, d);
        } else {
            w->step[a] = -1;
            w->exit[a] = lower - 1;
            while (c > lower && plane_t(lat, a, c, o, d) <= t0) --c;
            while (c + 1 < upper && plane_t(lat, a, c + 1, o, d) > t0) ++c;
            w->t_next[a] = plane_t(lat, a, c, o, d);
        }
        w->cell[a] = c;
    }
    w->t_out = fmin(fmin(w->t_next[0], w->t_next[1]), fmin(w->t_next[2], w->t_stop));
    w->done = 0;
}

void walk_advance(Walk* w) {
    if (w->done) return;
    if (w->t_out >= w->t_stop) {
        w->done = 1;
        return;
    }
    const float t = w->t_out;
    for (int a = 0; a < 3; ++a) {
        if (w->t_next[a] != t) continue;
        w->cell[a] += w->step[a];
        if (w->cell[a] == w->exit[a]) {
            w->done = 1;
            return;
        }
        w->t_next[a] =
            plane_t(&w->lat, a, w->step[a] > 0 ? w->cell[a] + 1 : w->cell[a], w->o, w->d);
    }
    w->t_in = t;
    w->t_out = fmin(fmin(w->t_next[0], w->t_next[1]), fmin(w->t_next[2], w->t_stop));
}

// ---- the exact root in one dual cell (iso_intersect.h) ------------------------------------

#define ROOT_NONE 0
#define ROOT_AT_START 1
#define ROOT_CROSSING 2
#define ROOT_TANGENT 3

float cubic_at(const float c[4], float s) {
    return ((c[3] * s + c[2]) * s + c[1]) * s + c[0];
}
float cubic_slope(const float c[4], float s) {
    return (3.0f * c[3] * s + 2.0f * c[2]) * s + c[1];
}

float zero_band(const float c[4], float s, float scale) {
    const float a = fabs(s);
    const float h = ((fabs(c[3]) * a + fabs(c[2])) * a + fabs(c[1])) * a + fabs(c[0]);
    return 16.0f * FLT_EPSILON * (fabs(scale) + h);
}

int derivative_roots(const float c[4], float s_end, float roots[2]) {
    const float a = 3.0f * c[3], half_b = c[2], cc = c[1];
    float cand[2];
    int n = 0;
    if (a == 0.0f) {
        if (half_b != 0.0f) cand[n++] = -cc / (2.0f * half_b);
    } else {
        const float disc = half_b * half_b - a * cc;
        if (disc >= 0.0f) {
            const float q = -(half_b + copysign(sqrt(disc), half_b));
            if (q != 0.0f) {
                cand[n++] = q / a;
                cand[n++] = cc / q;
            }
        }
    }
    int count = 0;
    for (int i = 0; i < n; ++i)
        if (cand[i] > 0.0f && cand[i] < s_end) roots[count++] = cand[i];
    if (count == 2) {
        if (roots[1] < roots[0]) {
            const float s = roots[0];
            roots[0] = roots[1];
            roots[1] = s;
        }
        if (roots[0] == roots[1]) count = 1;
    }
    return count;
}

float refine_root(const float c[4], float lo, float hi, float f_lo, float f_hi, float tol) {
    const bool lo_inside = f_lo >= 0.0f;
    float x = lo + (hi - lo) * (f_lo / (f_lo - f_hi));
    float step_before_last = hi - lo, last_step = hi - lo;
    for (int i = 0; i < MAX_REFINEMENT_STEPS; ++i) {
        if (!(x > lo && x < hi)) x = lo + (hi - lo) / 2.0f;
        const float fx = cubic_at(c, x);
        if ((fx >= 0.0f) == lo_inside)
            lo = x;
        else
            hi = x;
        const float mid = lo + (hi - lo) / 2.0f;
        if (hi - lo <= tol || mid <= lo || mid >= hi) break;
        float step = -fx / cubic_slope(c, x);
        if (!(x + step > lo && x + step < hi) || !(fabs(step) <= fabs(step_before_last) / 2.0f)) {
            step = mid - x;
        } else if (fabs(step) < tol / 4.0f) {
            step = copysign(tol / 4.0f, step);
        }
        step_before_last = last_step;
        last_step = step;
        x += step;
    }
    return lo + (hi - lo) / 2.0f;
}

// The first root on [0, s_end]; its kind, *s the root.
int first_root(const float c[4], float s_end, float tol, float scale, float* s) {
    if (!(s_end >= 0.0f)) return ROOT_NONE;
    float extrema[2];
    const int count = derivative_roots(c, s_end, extrema);
    if (fabs(c[0]) <= zero_band(c, 0.0f, scale)) {
        *s = 0.0f;
        return ROOT_AT_START;
    }
    float ends[3];
    int pieces = 0;
    for (int i = 0; i < count; ++i) ends[pieces++] = extrema[i];
    ends[pieces++] = s_end;
    float lo = 0.0f, f_lo = c[0];
    for (int i = 0; i < pieces; ++i) {
        const float hi = ends[i], f_hi = cubic_at(c, hi);
        if (i + 1 < pieces && fabs(f_hi) <= zero_band(c, hi, scale)) {
            *s = hi;
            return ROOT_TANGENT;
        }
        if ((f_lo >= 0.0f) != (f_hi >= 0.0f)) {
            *s = refine_root(c, lo, hi, f_lo, f_hi, tol);
            return ROOT_CROSSING;
        }
        lo = hi;
        f_lo = f_hi;
    }
    return ROOT_NONE;
}

// The interpolant minus ISO along p + s d (local coordinates, p the segment's entry).
void ray_cubic(const float corners[8], float3 p, float3 d, float f[4]) {
    float g[8];
    for (int n = 0; n < 8; ++n) g[n] = corners[n] - (float)ISO;
    float edge[4][2];
    for (int jk = 0; jk < 4; ++jk) {
        const float g0 = g[2 * jk], du = g[2 * jk + 1] - g0;
        edge[jk][0] = g0 + du * p.x;
        edge[jk][1] = du * d.x;
    }
    float face[2][3];
    for (int k = 0; k < 2; ++k) {
        const float dv0 = edge[2 * k + 1][0] - edge[2 * k][0];
        const float dv1 = edge[2 * k + 1][1] - edge[2 * k][1];
        face[k][0] = edge[2 * k][0] + dv0 * p.y;
        face[k][1] = edge[2 * k][1] + dv0 * d.y + dv1 * p.y;
        face[k][2] = dv1 * d.y;
    }
    const float dw0 = face[1][0] - face[0][0], dw1 = face[1][1] - face[0][1],
                dw2 = face[1][2] - face[0][2];
    f[0] = face[0][0] + dw0 * p.z;
    f[1] = face[0][1] + dw0 * d.z + dw1 * p.z;
    f[2] = face[0][2] + dw1 * d.z + dw2 * p.z;
    f[3] = dw2 * d.z;
}

// ---- the ray log --------------------------------------------------------------------------
// One event is LOG_FLOATS floats (slots LOG_*; integers stored exactly as floats). Only the
// work-item whose pixel and sample the host chose writes; everything else passes a null log.

#define LOG_FLOATS 48
#define LOG_KIND 0
#define LOG_LEVEL 1
#define LOG_PIXEL 2
#define LOG_ORIGIN 5
#define LOG_DIRECTION 8
#define LOG_CELL 11
#define LOG_T_IN 14
#define LOG_T_OUT 15
#define LOG_CORNERS 16
#define LOG_CANDIDATE 24
#define LOG_T 25
#define LOG_POSITION 26
#define LOG_NORMAL 29
#define LOG_INSIDE 32
#define LOG_COSINE 33
#define LOG_N1 34
#define LOG_N2 35
#define LOG_R 36
#define LOG_T_FRESNEL 37
#define LOG_COLOR 38
#define LOG_BOX 41
#define LOG_VISIBLE 42
#define LOG_THROUGHPUT 43
#define LOG_DETAIL 46
// LOG_DETAIL codes: roots as ROOT_*; contact: 10 + hit kind.

typedef struct {
    __global float* events;  // null: not logging
    int count;
    int capacity;
} Log;

__global float* log_event(Log* log, int kind, int level) {
    if (!log->events) return 0;
    const int index = log->count++;
    if (index >= log->capacity) return 0;
    __global float* e = log->events + (size_t)index * LOG_FLOATS;
    for (int i = 0; i < LOG_FLOATS; ++i) e[i] = 0.0f;
    e[LOG_KIND] = (float)kind;
    e[LOG_LEVEL] = (float)level;
    e[LOG_N1] = 1.0f;
    e[LOG_N2] = 1.0f;
    e[LOG_BOX] = -1.0f;
    e[LOG_THROUGHPUT] = e[LOG_THROUGHPUT + 1] = e[LOG_THROUGHPUT + 2] = 1.0f;
    return e;
}

void put3r(__global float* e, int slot, real3 v) {
    if (!e) return;
    e[slot] = (float)v.x;
    e[slot + 1] = (float)v.y;
    e[slot + 2] = (float)v.z;
}

void put3(__global float* e, int slot, float3 v) {
    if (!e) return;
    e[slot] = v.x;
    e[slot + 1] = v.y;
    e[slot + 2] = v.z;
}

// ---- the liquid ---------------------------------------------------------------------------

#define HIT_NONE 0
#define HIT_FLOOR 1
#define HIT_BOX 2
#define HIT_LIQUID 3

typedef struct {
    int kind;
    float t;
    real3 position;
    float3 normal;
    int box;
    int inside;  // liquid: the ray started in the liquid
} Hit;

#if WITH_LIQUID
float3 to_cells(real3 world) {
    return convert_float3((world - (real3)(VOLUME_ORIGIN_X, VOLUME_ORIGIN_Y, VOLUME_ORIGIN_Z)) /
                          (real)CELL_SIZE);
}

bool liquid_contains(__global const float* v, real3 world) {
    return sample_volume(v, to_cells(world)) >= ISO;
}

float3 gradient_at(__global const float* v, int3 cell, float3 p) {
    float c[8];
    dual_corners(v, cell, c);
    const float3 l = p - dual_origin(cell);
#if NORMALS_SMOOTH
    float gx[8], gy[8], gz[8];
    for (int n = 0; n < 8; ++n) {
        const int i = cell.x + (n & 1), j = cell.y + ((n >> 1) & 1), k = cell.z + ((n >> 2) & 1);
        gx[n] = 0.5f * (cell_value(v, i + 1, j, k) - cell_value(v, i - 1, j, k));
        gy[n] = 0.5f * (cell_value(v, i, j + 1, k) - cell_value(v, i, j - 1, k));
        gz[n] = 0.5f * (cell_value(v, i, j, k + 1) - cell_value(v, i, j, k - 1));
    }
    return (float3)(trilinear8(gx, l), trilinear8(gy, l), trilinear8(gz, l));
#else
    const float x = l.x, y = l.y, z = l.z;
    const float dx = (1 - y) * (1 - z) * (c[1] - c[0]) + y * (1 - z) * (c[3] - c[2]) +
                     (1 - y) * z * (c[5] - c[4]) + y * z * (c[7] - c[6]);
    const float dy = (1 - x) * (1 - z) * (c[2] - c[0]) + x * (1 - z) * (c[3] - c[1]) +
                     (1 - x) * z * (c[6] - c[4]) + x * z * (c[7] - c[5]);
    const float dz = (1 - x) * (1 - y) * (c[4] - c[0]) + x * (1 - y) * (c[5] - c[1]) +
                     (1 - x) * y * (c[6] - c[2]) + x * y * (c[7] - c[3]);
    return (float3)(dx, dy, dz);
#endif
}

#if METHOD_CAST
// volume_cast.h: samples every CAST_STEP cells from the dual grid's entry to its exit, the first
// sign change bracketed, CAST_BISECTION bisections, then one secant step; central-difference
// normals of half a cell.
bool cast_cells(__global const float* v, float3 o, float3 d, float t_min, float t_max, float* t,
                float3* normal, int* inside_out) {
    const Lattice grid = {{0, 0, 0}, 1, {-1, -1, -1}, {NX, NY, NZ}};
    const float of[3] = {o.x, o.y, o.z}, df[3] = {d.x, d.y, d.z};
    float t_in = t_min, t_out = t_max;
    if (!clip_lattice(&grid, of, df, &t_in, &t_out)) return false;
    const float dt = (float)CAST_STEP / length3(d);
    const float span = t_out - t_in;
    const float steps_real = ceil(span / dt);
    const int steps = max(1, (int)steps_real);
    float t_a = t_in;
    float v_a = sample_volume(v, o + t_a * d) - ISO;
    const bool inside = v_a >= 0.0f;
    *inside_out = inside;
    for (int k = 1; k <= steps; ++k) {
        const float t_b = k >= steps ? t_out : t_in + (float)k * dt;
        float v_b = sample_volume(v, o + t_b * d) - ISO;
        if ((v_b >= 0.0f) == inside) {
            t_a = t_b;
            v_a = v_b;
            continue;
        }
        float lo = t_a, hi = t_b;
        for (int n = 0; n < CAST_BISECTION; ++n) {
            const float mid = lo + (hi - lo) / 2.0f;
            if (!(mid > lo && mid < hi)) break;
            const float v_mid = sample_volume(v, o + mid * d) - ISO;
            if ((v_mid >= 0.0f) == inside) {
                lo = mid;
                v_a = v_mid;
            } else {
                hi = mid;
                v_b = v_mid;
            }
        }
        const float weight = clamp(v_a / (v_a - v_b), 0.0f, 1.0f);
        *t = clamp(lo + (hi - lo) * weight, lo, hi);
        const float3 p = o + *t * d;
        const float h = 0.5f;
        const float3 g = (float3)(sample_volume(v, p + (float3)(h, 0, 0)) -
                                      sample_volume(v, p - (float3)(h, 0, 0)),
                                  sample_volume(v, p + (float3)(0, h, 0)) -
                                      sample_volume(v, p - (float3)(0, h, 0)),
                                  sample_volume(v, p + (float3)(0, 0, h)) -
                                      sample_volume(v, p - (float3)(0, 0, h))) /
                         (2.0f * h);
        const float len = length3(g);
        *normal = len > 0.0f && isfinite(len) ? -g / len : (float3)(0.0f);
        return true;
    }
    return false;
}
#endif

#if METHOD_MESH
// The `mesh` baseline: the port's marching-cubes mesh (mesh.cl, extracted on the device before
// this program runs), traced here. Its data follow the fill levels in the volume buffer, from
// MESH_AT on: per dual cell (x fastest, from -1) the first triangle and the count of those it
// made (2 ints), then the triangles in that order, 18 floats each (3 positions, then the 3 unit
// vertex normals, in cells). A triangle lies in the dual cell that made it, so the walk over dual
// cells is the mesh's acceleration structure: the first cell with a triangle hit in its t range
// holds the nearest.
#define MESH_CELLS(c) (MESH_AT + 2 * ((c.x + 1) + (NX + 1) * ((c.y + 1) + (NY + 1) * (c.z + 1))))
#define MESH_TRIS (MESH_AT + 2 * (NX + 1) * (NY + 1) * (NZ + 1))
#define MESH_TRIANGLE_FLOATS 18

// Slot r (0..2 positions, 3..5 normals) of triangle k.
real3 mesh_vertex(__global const float* v, int k, int r) {
    return convert_real3(vload3(0, v + MESH_TRIS + MESH_TRIANGLE_FLOATS * (size_t)k + 3 * r));
}

// The ray o + t d (cells) against the triangles of dual cell c over [lo, hi]: the nearest hit's
// t, from the triangle's plane as the reference recomputes it, its normal (vertex normals
// blended, else the geometric one) and side.
bool mesh_cell_hit(__global const float* v, int3 c, real3 o, real3 d, real lo, real hi, real* t,
                   float3* normal, int* inside) {
    const int at = MESH_CELLS(c);
    const int first = as_int(v[at]), count = as_int(v[at + 1]);
    bool found = false;
    for (int k = first; k < first + count; ++k) {
        const real3 p0 = mesh_vertex(v, k, 0), p1 = mesh_vertex(v, k, 1), p2 = mesh_vertex(v, k, 2);
        // Moller-Trumbore for the barycentrics, with a rounding margin on the edges so that
        // rays through a shared edge do not slip between its two triangles.
        const real3 e1 = p1 - p0, e2 = p2 - p0;
        const real3 pv = cross(d, e2);
        const real det = dot(e1, pv);
        if (det == 0) continue;
        const real inv = 1 / det;
        const real3 tv = o - p0;
        const real u = dot(tv, pv) * inv;
        const real3 qv = cross(tv, e1);
        const real w = dot(d, qv) * inv;
        const real margin = 1e-7;
        if (u < -margin || w < -margin || u + w > 1 + margin) continue;
        const real3 outward = cross(e1, e2);
        const real along = dot(d, outward);
        const real th = along != 0 ? dot(p0 - o, outward) / along : dot(e2, qv) * inv;
        if (!(th >= lo && th <= hi) || (found && !(th < *t))) continue;
        found = true;
        *t = th;
        *inside = along > 0;
        const real3 blend = (1 - u - w) * mesh_vertex(v, k, 3) + u * mesh_vertex(v, k, 4) +
                            w * mesh_vertex(v, k, 5);
        const real len = sqrt(dot(blend, blend));
        const real area2 = sqrt(dot(outward, outward));
        *normal = len > 1e-12 ? convert_float3(blend / len)
                  : area2 > 0 ? convert_float3(outward / area2)
                              : (float3)(0.0f);
    }
    return found;
}
#endif

// The first hit of the world ray over [t_min, t_max] with the liquid; logs each dual cell and
// the root. The normal is the outward one (against the ray on entry where it vanishes).
bool intersect_liquid(__global const float* v, __global const float2* ranges, real3 origin,
                      real3 direction, float t_min, float t_max, Hit* hit, Log* log, int level) {
    const float3 o = to_cells(origin);
    const float3 d = convert_float3(direction / (real)CELL_SIZE);
    float t;
    float3 normal;
    int inside;
#if METHOD_CAST
    if (!cast_cells(v, o, d, t_min, t_max, &t, &normal, &inside)) return false;
    t = clamp(t, t_min, t_max);
#elif METHOD_MESH
    {
        const real3 od =
            (origin - (real3)(VOLUME_ORIGIN_X, VOLUME_ORIGIN_Y, VOLUME_ORIGIN_Z)) / (real)CELL_SIZE;
        const real3 dd = direction / (real)CELL_SIZE;
        const float of[3] = {o.x, o.y, o.z}, df[3] = {d.x, d.y, d.z};
        const Lattice grid = {{0, 0, 0}, 1, {-1, -1, -1}, {NX, NY, NZ}};
        float seg_in = t_min, seg_out = t_max;
        if (!clip_lattice(&grid, of, df, &seg_in, &seg_out)) return false;
        // A triangle on a face shared by two cells may be hit just outside its cell's range.
        const real slack = 1e-4 / length3(d);
        bool found = false;
        real th = 0;
        Walk walk;
        for (walk_init(&walk, &grid, of, df, seg_in, seg_out); !walk.done && !found;
             walk_advance(&walk)) {
            const int3 c = (int3)(walk.cell[0], walk.cell[1], walk.cell[2]);
            found = mesh_cell_hit(v, c, od, dd, fmax((real)t_min, walk.t_in - slack),
                                  fmin((real)t_max, walk.t_out + slack), &th, &normal, &inside);
            if (!found) continue;
            // A nearer triangle of the next cells may still lie within the slack.
            Walk next = walk;
            for (int n = 0; n < 2; ++n) {
                walk_advance(&next);
                if (next.done) break;
                const int3 cn = (int3)(next.cell[0], next.cell[1], next.cell[2]);
                real tn;
                float3 nn;
                int in;
                if (mesh_cell_hit(v, cn, od, dd, fmax((real)t_min, next.t_in - slack), th, &tn, &nn,
                                  &in) &&
                    tn < th) {
                    th = tn;
                    normal = nn;
                    inside = in;
                }
            }
        }
        if (!found) return false;
        t = (float)clamp(th, (real)t_min, (real)t_max);
    }
#else
    const float of[3] = {o.x, o.y, o.z}, df[3] = {d.x, d.y, d.z};
    const Lattice grid = {{0, 0, 0}, 1, {-1, -1, -1}, {NX, NY, NZ}};
    const Lattice blocks = {{-1, -1, -1}, BLOCK, {0, 0, 0}, {BX, BY, BZ}};
    float seg_in = t_min, seg_out = t_max;
    if (!clip_lattice(&grid, of, df, &seg_in, &seg_out)) return false;
    const float tolerance = ROOT_TOLERANCE / length3(d);
    bool found = false;
    int3 found_cell = (int3)(0);
    Walk block;
    for (walk_init(&block, &blocks, of, df, seg_in, seg_out); !block.done && !found;
         walk_advance(&block)) {
        const int b = block.cell[0] + BX * (block.cell[1] + BY * block.cell[2]);
        const float2 range = ranges[b];
        if (!(range.x <= ISO && ISO <= range.y)) continue;
        Lattice cells = grid;
        for (int a = 0; a < 3; ++a) {
            cells.lower[a] = -1 + BLOCK * block.cell[a];
            cells.upper[a] = min(cells.lower[a] + BLOCK, grid.upper[a]);
        }
        Walk walk;
        for (walk_init(&walk, &cells, of, df, block.t_in, block.t_out); !walk.done;
             walk_advance(&walk)) {
            const int3 c = (int3)(walk.cell[0], walk.cell[1], walk.cell[2]);
            float corners[8];
            dual_corners(v, c, corners);
            float lo = corners[0], hi = corners[0];
            for (int n = 1; n < 8; ++n) {
                lo = fmin(lo, corners[n]);
                hi = fmax(hi, corners[n]);
            }
            const bool candidate = lo <= ISO && ISO <= hi;
            __global float* e = log_event(log, EV_DUAL_CELL, level);
            if (e) {
                e[LOG_CELL] = c.x;
                e[LOG_CELL + 1] = c.y;
                e[LOG_CELL + 2] = c.z;
                e[LOG_T_IN] = walk.t_in;
                e[LOG_T_OUT] = walk.t_out;
                for (int n = 0; n < 8; ++n) e[LOG_CORNERS + n] = corners[n];
                e[LOG_CANDIDATE] = candidate;
            }
            if (!candidate) continue;
            const float3 entry_local = (o + walk.t_in * d) - dual_origin(c);
            float f[4];
            ray_cubic(corners, entry_local, d, f);
            float scale = 0.0f;
            for (int n = 0; n < 8; ++n) scale = fmax(scale, fabs(corners[n] - ISO));
            float s;
            const float s_end = walk.t_out - walk.t_in;
            const int kind = first_root(f, s_end, tolerance, scale, &s);
            if (kind == ROOT_NONE) continue;
            t = walk.t_in + fmin(s, s_end);
            found = true;
            found_cell = c;
            __global float* r = log_event(log, EV_ROOT, level);
            if (r) {
                r[LOG_CELL] = c.x;
                r[LOG_CELL + 1] = c.y;
                r[LOG_CELL + 2] = c.z;
                r[LOG_T] = t;
                r[LOG_DETAIL] = kind;
            }
            break;
        }
    }
    if (!found) return false;
    inside = sample_volume(v, o + t_min * d) >= ISO;
    const float3 g = gradient_at(v, found_cell, o + t * d);
    const float len = length3(g);
    normal = len > 0.0f ? -g / len : (float3)(0.0f);
#endif
    if (!(t >= t_min && t <= t_max)) return false;
    if (!(dot3(normal, normal) > 0.0f)) {
        const float3 along = normalize3(convert_float3(direction));
        normal = inside ? along : -along;
    }
    hit->kind = HIT_LIQUID;
    hit->t = t;
    hit->position = origin + (real)t * direction;
    hit->normal = normal;
    hit->inside = inside;
    hit->box = -1;
    return true;
}
#endif

// Whether the ray o + t d meets the closed box [lo, hi] for some t in [t_min, t_max] (slabs; a
// zero component keeps the ray in or out of its slab).
bool ray_meets_box(float3 o, float3 d, float3 lo, float3 hi, float t_min, float t_max) {
    const float of[3] = {o.x, o.y, o.z}, df[3] = {d.x, d.y, d.z};
    const float lf[3] = {lo.x, lo.y, lo.z}, hf[3] = {hi.x, hi.y, hi.z};
    float t0 = t_min, t1 = t_max;
    for (int a = 0; a < 3; ++a) {
        if (df[a] == 0.0f) {
            if (of[a] < lf[a] || of[a] > hf[a]) return false;
            continue;
        }
        float ta = (lf[a] - of[a]) / df[a], tb = (hf[a] - of[a]) / df[a];
        if (ta > tb) {
            const float s = ta;
            ta = tb;
            tb = s;
        }
        t0 = fmax(t0, ta);
        t1 = fmin(t1, tb);
        if (t0 > t1) return false;
    }
    return true;
}

#if WITH_LIQUID
// Whether the ray meets the liquid's box over [t_min, t_max] (the reference's user geometry
// bounds, rounded outward).
bool meets_liquid_box(real3 origin, real3 direction, float t_min, float t_max) {
    const float3 lo = (float3)(VOLUME_ORIGIN_X, VOLUME_ORIGIN_Y, VOLUME_ORIGIN_Z);
    const float3 hi = lo + CELL_SIZE * (float3)(NX, NY, NZ);
    const float pad = 1e-5f * CELL_SIZE;
    return ray_meets_box(convert_float3(origin), convert_float3(direction), lo - pad, hi + pad,
                         t_min, t_max);
}
#endif

// ---- floor and boxes ----------------------------------------------------------------------

// The nearest of floor and boxes over [t_min, t_max]: their geometric normals face the ray.
void intersect_opaque(__global const float* boxes, real3 o, real3 d, float t_min, float t_max,
                      Hit* hit) {
    hit->kind = HIT_NONE;
    hit->t = t_max;
    hit->box = -1;
    hit->inside = 0;
    if (d.y != 0) {
        const real t = ((real)FLOOR_Y - o.y) / d.y;
        if (t >= t_min && t <= hit->t) {
            const real3 p = o + t * d;
            if (p.x >= FLOOR_X0 && p.x <= FLOOR_X1 && p.z >= FLOOR_Z0 && p.z <= FLOOR_Z1) {
                hit->kind = HIT_FLOOR;
                hit->t = (float)t;
                hit->position = (real3)(p.x, FLOOR_Y, p.z);
                hit->normal = (float3)(0.0f, d.y > 0.0f ? -1.0f : 1.0f, 0.0f);
            }
        }
    }
    const real of[3] = {o.x, o.y, o.z}, df[3] = {d.x, d.y, d.z};
    for (int b = 0; b < BOX_COUNT; ++b) {
        __global const float* box = boxes + 9 * b;
        real t_enter = -INF_F, t_exit = INF_F;
        int axis_enter = -1, axis_exit = -1;
        bool miss = false;
        for (int a = 0; a < 3; ++a) {
            const real lo = box[a], hi = box[3 + a];
            if (df[a] == 0) {
                if (of[a] < lo || of[a] > hi) miss = true;
                continue;
            }
            real ta = (lo - of[a]) / df[a], tb = (hi - of[a]) / df[a];
            if (ta > tb) {
                const real s = ta;
                ta = tb;
                tb = s;
            }
            if (ta > t_enter) {
                t_enter = ta;
                axis_enter = a;
            }
            if (tb < t_exit) {
                t_exit = tb;
                axis_exit = a;
            }
        }
        if (miss || !(t_enter <= t_exit)) continue;
        real t;
        int axis;
        if (t_enter >= t_min && axis_enter >= 0) {
            t = t_enter;
            axis = axis_enter;
        } else if (t_exit >= t_min && axis_exit >= 0) {
            t = t_exit;  // from inside the box: its far face
            axis = axis_exit;
        } else {
            continue;
        }
        if (!(t <= hit->t) || (hit->kind != HIT_NONE && (float)t == hit->t)) continue;
        const float plane = (df[axis] > 0.0f) == (t == t_enter) ? box[axis] : box[3 + axis];
        real3 p = o + t * d;
        float3 n = (float3)(0.0f);
        if (axis == 0) {
            p.x = plane;
            n.x = df[0] > 0.0f ? -1.0f : 1.0f;
        } else if (axis == 1) {
            p.y = plane;
            n.y = df[1] > 0.0f ? -1.0f : 1.0f;
        } else {
            p.z = plane;
            n.z = df[2] > 0.0f ? -1.0f : 1.0f;
        }
        hit->kind = HIT_BOX;
        hit->t = (float)t;
        hit->position = p;
        hit->normal = n;
        hit->box = b;
    }
}

// The nearest surface (the tracer's scene query with the contact rule, tracer.h): a liquid hit
// from inside with an opaque surface within 2 OFFSET past it is that surface.
void intersect_scene(__global const float* v, __global const float2* ranges,
                     __global const float* boxes, real3 o, real3 d, Hit* hit, Log* log, int level,
                     float3 throughput, int* contacts) {
    intersect_opaque(boxes, o, d, 0.0f, INF_F, hit);
#if WITH_LIQUID
    const float t_far = hit->kind == HIT_NONE ? INF_F : hit->t;
    Hit liquid;
    if (meets_liquid_box(o, d, 0.0f, t_far) &&
        intersect_liquid(v, ranges, o, d, 0.0f, t_far, &liquid, log, level)) {
        const Hit opaque = *hit;
        if (opaque.kind == HIT_NONE || liquid.t <= opaque.t) {
            *hit = liquid;
            __global float* e = log_event(log, EV_LIQUID_HIT, level);
            put3r(e, LOG_POSITION, liquid.position);
            put3(e, LOG_THROUGHPUT, throughput);
            if (e) {
                e[LOG_T] = liquid.t;
                e[LOG_INSIDE] = liquid.inside;
            }
            if (liquid.inside) {
                ++*contacts;
                if (opaque.kind != HIT_NONE && opaque.t <= liquid.t + 2.0f * OFFSET) {
                    __global float* c = log_event(log, EV_CONTACT, level);
                    if (c) {
                        c[LOG_T] = opaque.t;
                        c[LOG_DETAIL] = 10 + opaque.kind;
                    }
                    *hit = opaque;
                }
            }
        }
    }
#endif
}

// Whether anything blocks origin + t d over [0, t_stop]; the liquid counts only with caustics.
bool occluded(__global const float* v, __global const float2* ranges, __global const float* boxes,
              real3 o, real3 d, float t_stop) {
    Hit hit;
    intersect_opaque(boxes, o, d, 0.0f, t_stop, &hit);
    if (hit.kind != HIT_NONE) return true;
#if WITH_LIQUID && WITH_CAUSTICS
    Log none = {0, 0, 0};
    Hit liquid;
    if (meets_liquid_box(o, d, 0.0f, t_stop) &&
        intersect_liquid(v, ranges, o, d, 0.0f, t_stop, &liquid, &none, 0))
        return true;
#endif
    return false;
}

// ---- optics (optics.h) --------------------------------------------------------------------

float cos2_transmitted(float cos_i, float eta) {
    const float e = eta * cos_i;
    return (1.0f - eta) * (1.0f + eta) + e * e;
}

void fresnel(float cos_theta, float n1, float n2, float* R, float* T) {
    const float cos_i = fmin(fabs(cos_theta), 1.0f);
    const float k = cos2_transmitted(cos_i, n1 / n2);
    if (k < 0.0f) {
        *R = 1.0f;
        *T = 0.0f;
        return;
    }
    const float cos_t = sqrt(k);
    const float a = n1 * cos_i, b = n2 * cos_t, c = n2 * cos_i, e = n1 * cos_t;
    const float r_s = a + b > 0.0f ? (a - b) / (a + b) : 0.0f;
    const float r_p = c + e > 0.0f ? (c - e) / (c + e) : 0.0f;
    *R = (r_s * r_s + r_p * r_p) / 2.0f;
    *T = 1.0f - *R;
}

bool refract(float3 incident, float3 normal, float n1, float n2, float3* out) {
    const float dt = dot3(incident, normal);
    const float3 facing = dt > 0.0f ? -normal : normal;
    const float cos_i = fmin(fabs(dt), 1.0f);
    const float eta = n1 / n2;
    const float k = cos2_transmitted(cos_i, eta);
    if (k < 0.0f) return false;
    *out = eta * incident + (eta * cos_i - sqrt(k)) * facing;
    return true;
}

real3 leave(real3 point, float3 side_normal, float3 direction) {
    const float cosine = dot3(direction, side_normal);
    if (cosine >= MIN_OFFSET_COSINE)
        return point + ((real)OFFSET / (real)cosine) * convert_real3(direction);
    return point + (real)OFFSET * convert_real3(side_normal);
}

// ---- shading ------------------------------------------------------------------------------

float3 board_color(real x, real z) {
    const real u = x - FLOOR_X0, w = z - FLOOR_Z0;
    if (!(u >= 0.0f && w >= 0.0f && x < FLOOR_X1 && z < FLOOR_Z1))
        return (float3)(OUTSIDE_R, OUTSIDE_G, OUTSIDE_B);
    const long i = (long)floor(u / BOARD_SQUARE), j = (long)floor(w / BOARD_SQUARE);
    if (((i + j) & 1) == 0) return (float3)(BOARD_COLOR0_R, BOARD_COLOR0_G, BOARD_COLOR0_B);
    return (float3)(BOARD_COLOR1_R, BOARD_COLOR1_G, BOARD_COLOR1_B);
}

float3 sky(__global const float* env, float3 direction) {
#if WITH_ENV_MAP
    const float3 d = normalize3(direction);
    const float u = 0.5f + atan2(d.x, -d.z) / (2.0f * PI_F);
    const float vv = acos(clamp(d.y, -1.0f, 1.0f)) / PI_F;
    const float x = u * ENV_W - 0.5f, y = vv * ENV_H - 0.5f;
    const float fx = floor(x), fy = floor(y);
    const float ax = x - fx, ay = y - fy;
    const int x0 = (int)fx, y0 = (int)fy;
    float3 out;
    float rgb[3];
    for (int c = 0; c < 3; ++c) {
        float s[4];
        for (int n = 0; n < 4; ++n) {
            int px = x0 + (n & 1), py = y0 + (n >> 1);
            px = ((px % ENV_W) + ENV_W) % ENV_W;
            py = clamp(py, 0, ENV_H - 1);
            s[n] = env[3 * (px + ENV_W * py) + c];
        }
        const float top = (1 - ax) * s[0] + ax * s[1], bottom = (1 - ax) * s[2] + ax * s[3];
        rgb[c] = (1 - ay) * top + ay * bottom;
    }
    out = (float3)(rgb[0], rgb[1], rgb[2]);
    return out;
#else
    return (float3)(SKY_R, SKY_G, SKY_B);
#endif
}

#if WITH_CAUSTICS
float3 caustic_at(__global const float* map, float x, float z) {
    const float u = (x - MAP_X0) / MAP_TEXEL, w = (z - MAP_Z0) / MAP_TEXEL;
    if (!(u >= 0.0f && w >= 0.0f && u < MAP_NX && w < MAP_NZ)) return (float3)(0.0f);
    const float fu = u - 0.5f, fw = w - 0.5f;
    const float iu = floor(fu), iw = floor(fw);
    const float au = fu - iu, aw = fw - iw;
    const int i0 = clamp((int)iu, 0, MAP_NX - 1), i1 = clamp((int)iu + 1, 0, MAP_NX - 1);
    const int j0 = clamp((int)iw, 0, MAP_NZ - 1), j1 = clamp((int)iw + 1, 0, MAP_NZ - 1);
    const float3 a = vload3(j0 * MAP_NX + i0, map), b = vload3(j0 * MAP_NX + i1, map);
    const float3 c = vload3(j1 * MAP_NX + i0, map), e = vload3(j1 * MAP_NX + i1, map);
    const float3 bottom = (1 - au) * a + au * b, top = (1 - au) * c + au * e;
    return (1 - aw) * bottom + aw * top;
}
#endif

// Radiance of a lit floor or box point (Tracer::surface).
float3 shade(__global const float* v, __global const float2* ranges, __global const float* boxes,
             __global const float* map, const Hit* hit, float3 color, int* shadows, Log* log,
             int level) {
#if UNLIT
    return color;
#elif LIGHT_TYPE == 0
    return (float3)(0.0f);
#else
    const float3 n = hit->normal;
    const real3 origin = hit->position + (real)OFFSET * convert_real3(n);
    float3 irradiance = (float3)(0.0f);
    __global float* e = log_event(log, EV_SHADOW, level);
#if LIGHT_TYPE == 1
    const real3 towards = (real3)(LIGHT_X, LIGHT_Y, LIGHT_Z) - origin;
    const float3 to_light = convert_float3(towards);
    const float distance2 = dot3(to_light, to_light);
    const float cosine = dot3(n, to_light) / sqrt(distance2);
    put3(e, LOG_DIRECTION, normalize3(to_light));
    if (cosine > 0.0f) {
        ++*shadows;
        if (!occluded(v, ranges, boxes, origin, towards, 1.0f)) {
            irradiance = (float3)(LIGHT_R, LIGHT_G, LIGHT_B) * (cosine / distance2);
            if (e) e[LOG_VISIBLE] = 1.0f;
        }
    }
#else
    const float3 to_light = -(float3)(LIGHT_X, LIGHT_Y, LIGHT_Z);
    const float cosine = dot3(n, to_light);
    put3(e, LOG_DIRECTION, to_light);
    if (cosine > 0.0f) {
        ++*shadows;
        if (!occluded(v, ranges, boxes, origin, convert_real3(to_light), INF_F)) {
            irradiance = (float3)(LIGHT_R, LIGHT_G, LIGHT_B) * cosine;
            if (e) e[LOG_VISIBLE] = 1.0f;
        }
    }
#endif
#if WITH_CAUSTICS
    if (hit->kind == HIT_FLOOR && hit->normal.y > 0.0f)
        irradiance += caustic_at(map, (float)hit->position.x, (float)hit->position.z);
#endif
    return color / PI_F * irradiance;
#endif
}

// ---- the tracer ---------------------------------------------------------------------------

// Stack entries: a ray to trace (its spawning event kind: camera, reflected or refracted), and,
// only when logging, the markers that let the log close a liquid hit's subtree in the
// reference's order: total internal reflection (in place of the refracted ray) and the end of
// the hit (its absorption and the radiance it carries back).
#define ENTRY_RAY 0
#define ENTRY_TIR 1
#define ENTRY_FINISH 2

typedef struct {
    real3 origin;       // ray: its origin
    float3 a;           // TIR: (cosine, n1, n2); finish: absorption factor
    real3 b;            // ray: direction; finish: (t, absorbed?, 0)
    float3 throughput;  // the ray's weight in the pixel (before its own absorption)
    float weight;       // R or T: the factor from the parent's radiance to this one
    int level;
    int type;
    int spawn;   // ray: the event kind that spawned it
    int medium;  // ray: 1 in the liquid, 0 outside (from its path, tracer.h), -1 not known
} Entry;

#define STACK_SIZE (2 * MAX_DEPTH + 3)

typedef struct {
    int camera, secondary, shadow, contact;
} Counts;

// The radiance of one camera ray (Tracer::radiance, iteratively). With a log, records the
// reference's events in its order and the per-ray radiance events.
float3 trace_ray(__global const float* v, __global const float2* ranges,
                 __global const float* boxes, __global const float* env, __global const float* map,
                 real3 origin, real3 direction, Counts* counts, Log* log) {
    Entry stack[STACK_SIZE];
    float3 acc[MAX_DEPTH + 2];  // logging: the radiance summed into each level's parent
    int top = 0;
    float3 pixel = (float3)(0.0f);
    const bool logging = log->events != 0;
    stack[top].origin = origin;
    stack[top].b = direction;
    stack[top].throughput = (float3)(1.0f);
    stack[top].weight = 1.0f;
    stack[top].level = 1;
    stack[top].type = ENTRY_RAY;
    stack[top].spawn = EV_CAMERA_RAY;
    stack[top].medium = -1;
    ++top;
    acc[0] = (float3)(0.0f);
    while (top > 0) {
        const Entry entry = stack[--top];
        const int level = entry.level;
        if (entry.type == ENTRY_TIR) {
            __global float* e = log_event(log, EV_TOTAL_INTERNAL_REFLECTION, level);
            if (e) {
                e[LOG_COSINE] = entry.a.x;
                e[LOG_N1] = entry.a.y;
                e[LOG_N2] = entry.a.z;
            }
            continue;
        }
        if (entry.type == ENTRY_FINISH) {
            float3 out = acc[level] * entry.a;
            if (entry.b.y != 0) {
                __global float* e = log_event(log, EV_ABSORBED, level);
                put3(e, LOG_COLOR, entry.a);
                put3(e, LOG_THROUGHPUT, entry.throughput);
                if (e) e[LOG_T] = (float)entry.b.x;
            }
            __global float* r = log_event(log, EV_RADIANCE, level);
            put3(r, LOG_COLOR, out);
            put3(r, LOG_THROUGHPUT, entry.throughput);
            acc[level - 1] += entry.weight * out;
            continue;
        }
        if (logging) {
            __global float* e = log_event(log, entry.spawn, level);
            put3r(e, LOG_ORIGIN, entry.origin);
            put3r(e, LOG_DIRECTION, entry.b);
            if (entry.spawn != EV_CAMERA_RAY) put3(e, LOG_THROUGHPUT, entry.throughput);
        }
        if (level > MAX_DEPTH) {
            log_event(log, EV_DEPTH_LIMIT, level);
            __global float* r = log_event(log, EV_RADIANCE, level);
            put3(r, LOG_THROUGHPUT, entry.throughput);
            continue;  // black: adds nothing
        }
        if (level == 1)
            ++counts->camera;
        else
            ++counts->secondary;
        const real3 o = entry.origin;
        const real3 dr = entry.b;
        const float3 d = convert_float3(dr);
        Hit hit;
        intersect_scene(v, ranges, boxes, o, dr, &hit, log, level, entry.throughput,
                        &counts->contact);
        // Beer-Lambert over this ray's segment (Tracer::radiance).
        float3 absorb = (float3)(1.0f);
        bool absorbed = false;
#if WITH_LIQUID && WITH_ABSORPTION
        {
            const bool inside = hit.kind == HIT_LIQUID ? hit.inside
                                : entry.medium >= 0    ? entry.medium
                                                       : liquid_contains(v, o);
            if (inside) {
                absorbed = true;
                if (hit.kind == HIT_NONE) {
                    absorb = (float3)(0.0f);
                } else {
                    if (ABSORPTION_R > 0) absorb.x = exp(-ABSORPTION_R * hit.t);
                    if (ABSORPTION_G > 0) absorb.y = exp(-ABSORPTION_G * hit.t);
                    if (ABSORPTION_B > 0) absorb.z = exp(-ABSORPTION_B * hit.t);
                }
            }
        }
#endif
        if (hit.kind != HIT_LIQUID) {
            float3 out;
            __global float* e = 0;
            if (hit.kind == HIT_NONE) {
                out = sky(env, d);
                e = log_event(log, EV_SKY, level);
                put3(e, LOG_DIRECTION, d);
                put3(e, LOG_COLOR, out * absorb);
            } else {
                const float3 color = hit.kind == HIT_FLOOR
                                         ? board_color(hit.position.x, hit.position.z)
                                         : vload3(3 * hit.box + 2, boxes);
                e = log_event(log, hit.kind == HIT_FLOOR ? EV_FLOOR_HIT : EV_BOX_HIT, level);
                put3r(e, LOG_POSITION, hit.position);
                put3(e, LOG_NORMAL, hit.normal);
                put3(e, LOG_COLOR, color);
                if (e) {
                    e[LOG_T] = hit.t;
                    if (hit.kind == HIT_BOX) e[LOG_BOX] = hit.box;
                }
                out = shade(v, ranges, boxes, map, &hit, color, &counts->shadow, log, level);
            }
            put3(e, LOG_THROUGHPUT, entry.throughput);
            out *= absorb;
            if (absorbed) {
                __global float* a = log_event(log, EV_ABSORBED, level);
                put3(a, LOG_COLOR, absorb);
                put3(a, LOG_THROUGHPUT, entry.throughput);
                if (a) a[LOG_T] = hit.kind == HIT_NONE ? INF_F : hit.t;
            }
            pixel += entry.throughput * out;
            if (logging) {
                __global float* r = log_event(log, EV_RADIANCE, level);
                put3(r, LOG_COLOR, out);
                put3(r, LOG_THROUGHPUT, entry.throughput);
                acc[level - 1] += entry.weight * out;
            }
            continue;
        }

        // A liquid hit (Tracer::liquid_surface): exact Fresnel, both branches traced.
        const bool inside = hit.inside;
        const float n1 = inside ? IOR : 1.0f, n2 = inside ? 1.0f : IOR;
        const float3 facing = dot3(d, hit.normal) < 0.0f ? hit.normal : -hit.normal;
        const float cosine = -dot3(d, facing);
        float R, T;
        fresnel(cosine, n1, n2, &R, &T);
        {
            __global float* e = log_event(log, EV_NORMAL, level);
            put3(e, LOG_NORMAL, hit.normal);
            __global float* f = log_event(log, EV_FRESNEL, level);
            if (f) {
                f[LOG_COSINE] = cosine;
                f[LOG_N1] = n1;
                f[LOG_N2] = n2;
                f[LOG_R] = R;
                f[LOG_T_FRESNEL] = T;
            }
        }
        const float3 carried = entry.throughput * absorb;
        if (logging) {
            acc[level] = (float3)(0.0f);
            Entry finish;
            finish.a = absorb;
            finish.b = (real3)(hit.t, absorbed ? 1.0f : 0.0f, 0.0f);
            finish.throughput = entry.throughput;
            finish.weight = entry.weight;
            finish.level = level;
            finish.type = ENTRY_FINISH;
            finish.spawn = 0;
            finish.medium = -1;
            stack[top++] = finish;
        }
        float3 t_dir;
        const bool refracts = T > 0.0f && refract(d, facing, n1, n2, &t_dir);
        if (refracts && (logging || level + 1 <= MAX_DEPTH)) {
            Entry e;
            e.origin = leave(hit.position, -facing, t_dir);
            e.b = convert_real3(t_dir);
            e.throughput = carried * T;
            e.weight = T;
            e.level = level + 1;
            e.type = ENTRY_RAY;
            e.spawn = EV_REFRACTED;
            e.medium = !inside;
            stack[top++] = e;
        } else if (!refracts && logging) {
            Entry e;
            e.a = (float3)(cosine, n1, n2);
            e.b = (real3)(0.0f);
            e.throughput = entry.throughput;
            e.weight = 0.0f;
            e.level = level;
            e.type = ENTRY_TIR;
            e.spawn = 0;
            e.medium = -1;
            stack[top++] = e;
        }
        if (R > 0.0f && (logging || level + 1 <= MAX_DEPTH)) {
            const float3 r_dir = d - 2.0f * dot3(d, facing) * facing;
            Entry e;
            e.origin = leave(hit.position, facing, r_dir);
            e.b = convert_real3(r_dir);
            e.throughput = carried * R;
            e.weight = R;
            e.level = level + 1;
            e.type = ENTRY_RAY;
            e.spawn = EV_REFLECTED;
            e.medium = inside;
            stack[top++] = e;
        }
    }
    return logging ? acc[0] : pixel;
}

// ---- the camera (camera.h) ----------------------------------------------------------------

uint mix32(uint x) {
    x ^= x >> 16;
    x *= 0x7feb352du;
    x ^= x >> 15;
    x *= 0x846ca68bu;
    x ^= x >> 16;
    return x;
}

float2 sample_offset(int px, int py, int s) {
    if (SPP <= 1) return (float2)(0.5f, 0.5f);
    uint h = mix32((uint)SEED + 0x9e3779b9u);
    h = mix32(h ^ (uint)px);
    h = mix32(h ^ (uint)py);
    h = mix32(h ^ (uint)s);
    const float jx = (float)(h >> 8) * (1.0f / 16777216.0f);
    const float jy = (float)(mix32(h + 1u) >> 8) * (1.0f / 16777216.0f);
    const int column = s % STRATA_X, row = s / STRATA_X;
    return (float2)(((float)column + jx) / STRATA_X, ((float)row + jy) / STRATA_Y);
}

// The camera ray's direction through image point (x, y), pixels. Where the device has doubles
// the direction is computed in double and rounded once, as the reference's is: a camera ray
// runs 100 cells and more before it meets the liquid, where float rounding of the direction
// alone would move the hit by 1e-5 cells.
#if USE_DOUBLE
#define EYE ((real3)(CAMD_PX, CAMD_PY, CAMD_PZ))
real3 camera_direction(int px, int py, float2 offset) {
    const double ndc_x = 2.0 * ((double)px + (double)offset.x) / WIDTH - 1.0;
    const double ndc_y = 1.0 - 2.0 * ((double)py + (double)offset.y) / HEIGHT;
    const double3 dir = (double3)(CAMD_FX, CAMD_FY, CAMD_FZ) +
                        (ndc_x * CAMD_TAN_W) * (double3)(CAMD_RX, CAMD_RY, CAMD_RZ) +
                        (ndc_y * CAMD_TAN_H) * (double3)(CAMD_UX, CAMD_UY, CAMD_UZ);
    const double x = dir.x * dir.x, y = dir.y * dir.y, z = dir.z * dir.z;
    return dir * (1.0 / sqrt(x + y + z));  // glm::normalize
}
#else
#define EYE ((real3)(CAM_PX, CAM_PY, CAM_PZ))
float3 camera_direction(int px, int py, float2 offset) {
    const float ndc_x = 2.0f * ((float)px + offset.x) / WIDTH - 1.0f;
    const float ndc_y = 1.0f - 2.0f * ((float)py + offset.y) / HEIGHT;
    const float3 dir = (float3)(CAM_FX, CAM_FY, CAM_FZ) +
                       (ndc_x * CAM_TAN_W) * (float3)(CAM_RX, CAM_RY, CAM_RZ) +
                       (ndc_y * CAM_TAN_H) * (float3)(CAM_UX, CAM_UY, CAM_UZ);
    return normalize3(dir);
}
#endif

// One work-item per pixel; counts: camera, secondary, shadow and contact rays per pixel.
__kernel void render_frame(__global const float* v, __global const float2* ranges,
                           __global const float* boxes, __global const float* env,
                           __global const float* map, __global float* image, __global int* counts) {
    const int px = get_global_id(0), py = get_global_id(1);
    if (px >= WIDTH || py >= HEIGHT) return;
    Counts c = {0, 0, 0, 0};
    Log none = {0, 0, 0};
    float3 sum = (float3)(0.0f);
    const real3 eye = EYE;
    for (int s = 0; s < SPP; ++s) {
        const float2 offset = sample_offset(px, py, s);
        const real3 d = camera_direction(px, py, offset);
        sum += trace_ray(v, ranges, boxes, env, map, eye, d, &c, &none);
    }
    const int pixel = px + WIDTH * py;
    vstore3(sum / (float)SPP, pixel, image);
    vstore4((int4)(c.camera, c.secondary, c.shadow, c.contact), pixel, counts);
}

// One sample's path as events (a single work-item). log_count: events written (may exceed
// capacity: the host reports the overflow); result: the sample's radiance.
__kernel void record_ray(__global const float* v, __global const float2* ranges,
                         __global const float* boxes, __global const float* env,
                         __global const float* map, int px, int py, int s, __global float* events,
                         int capacity, __global int* log_count, __global float* result) {
    Counts c = {0, 0, 0, 0};
    Log log = {events, 0, capacity};
    const float2 offset = sample_offset(px, py, s);
    const real3 eye = EYE;
    const real3 d = camera_direction(px, py, offset);
    const float3 out = trace_ray(v, ranges, boxes, env, map, eye, d, &c, &log);
    if (capacity > 0) {
        events[LOG_PIXEL] = px;
        events[LOG_PIXEL + 1] = py;
        events[LOG_PIXEL + 2] = s;
    }
    log_count[0] = log.count;
    vstore3(out, 0, result);
}

// ---- photons (photon_map.h) ---------------------------------------------------------------
#if WITH_CAUSTICS

// splitmix64 over a counter seeded with the photon's index; 24-bit uniforms, as the reference's
// 53-bit ones truncated.
typedef struct {
    ulong state;
} Rng;

float rng_uniform(Rng* r) {
    ulong z = (r->state += 0x9E3779B97F4A7C15ul);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ul;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBul;
    z = z ^ (z >> 31);
    return (float)(z >> 40) * (1.0f / 16777216.0f);
}

// 64-bit fixed-point add from two 32-bit atomics: the sum is exact modulo 2^64 in any order.
void add_fixed(volatile __global uint* word, ulong value) {
    const uint lo = (uint)value;
    uint hi = (uint)(value >> 32);
    const uint old = atomic_add(&word[0], lo);
    if (old + lo < old) hi += 1u;  // carry out of the low word
    if (hi) atomic_add(&word[1], hi);
}

void splat(volatile __global uint* map, float x, float z, float3 power) {
    const float u = (x - MAP_X0) / MAP_TEXEL, w = (z - MAP_Z0) / MAP_TEXEL;
    const float r = KERNEL_RADIUS / MAP_TEXEL;
    const int i_lo = (int)ceil(u - 0.5f - r), i_hi = (int)floor(u - 0.5f + r);
    const int j_lo = (int)ceil(w - 0.5f - r), j_hi = (int)floor(w - 0.5f + r);
    const float inv_r2 = 1.0f / (r * r);
    float sum = 0.0f;
    for (int j = j_lo; j <= j_hi; ++j)
        for (int i = i_lo; i <= i_hi; ++i) {
            const float du = i + 0.5f - u, dw = j + 0.5f - w;
            sum += fmax(0.0f, 1.0f - (du * du + dw * dw) * inv_r2);
        }
    const float area = MAP_TEXEL * MAP_TEXEL;
    const float p[3] = {power.x, power.y, power.z};
    if (!(sum > 0.0f)) {
        const int i = (int)floor(u), j = (int)floor(w);
        if (i >= 0 && j >= 0 && i < MAP_NX && j < MAP_NZ)
            for (int c = 0; c < 3; ++c)
                add_fixed(map + 2 * (3 * (j * MAP_NX + i) + c),
                          (ulong)(p[c] / area * FIXED_SCALE + 0.5f));
        return;
    }
    for (int j = max(j_lo, 0); j <= min(j_hi, MAP_NZ - 1); ++j)
        for (int i = max(i_lo, 0); i <= min(i_hi, MAP_NX - 1); ++i) {
            const float du = i + 0.5f - u, dw = j + 0.5f - w;
            const float k = fmax(0.0f, 1.0f - (du * du + dw * dw) * inv_r2);
            if (!(k > 0.0f)) continue;
            for (int c = 0; c < 3; ++c)
                add_fixed(map + 2 * (3 * (j * MAP_NX + i) + c),
                          (ulong)(k * (p[c] / (sum * area)) * FIXED_SCALE + 0.5f));
        }
}

// What one photon did (PhotonRecord in common/caustic_map.h): the photon tracer's event sink.
// trace_photons keeps only the deposit; record_photons writes the whole record.
typedef struct {
    int outcome;  // 0 missed the box, 1 lost, 2 deposited
    int liquid_hits;
    real3 first_liquid_hit;
    real3 deposit;
    float3 power;
} PhotonPath;

void follow_photon(__global const float* v, __global const float2* ranges,
                   __global const float* boxes, ulong photon, PhotonPath* path) {
    path->outcome = 0;
    path->liquid_hits = 0;
    Rng rng = {photon * 0xD1B54A32D192ED03ul};
    const float r1 = rng_uniform(&rng), r2 = rng_uniform(&rng);
    const float3 axis = (float3)(EMIT_AX, EMIT_AY, EMIT_AZ);
    const float3 eu = (float3)(EMIT_UX, EMIT_UY, EMIT_UZ), ev = (float3)(EMIT_VX, EMIT_VY, EMIT_VZ);
    real3 origin;
    float3 direction;
#if LIGHT_TYPE == 1
    const float cosine = 1.0f - r1 * (1.0f - EMIT_COS_MAX);
    const float sine = sqrt(fmax(0.0f, 1.0f - cosine * cosine));
    const float phi = 2.0f * PI_F * r2;
    direction = normalize3(cosine * axis + sine * (cos(phi) * eu + sin(phi) * ev));
    origin = (real3)(LIGHT_X, LIGHT_Y, LIGHT_Z);
#else
    const float a = EMIT_A_MIN + r1 * EMIT_A_SIZE, b = EMIT_B_MIN + r2 * EMIT_B_SIZE;
    origin = convert_real3(a * eu + b * ev + EMIT_S_START * axis);
    direction = axis;
#endif
    const float3 lo = (float3)(VOLUME_ORIGIN_X, VOLUME_ORIGIN_Y, VOLUME_ORIGIN_Z);
    const float3 hi = lo + CELL_SIZE * (float3)(NX, NY, NZ);
    if (!ray_meets_box(convert_float3(origin), direction, lo, hi, 0.0f, INF_F)) return;
    path->outcome = 1;
    float3 power = (float3)(EMIT_POWER_R, EMIT_POWER_G, EMIT_POWER_B);
    bool specular = false;
    int medium = -1;  // from the path once it has met the liquid (tracer.h)
    Log none = {0, 0, 0};
    int contacts = 0;
    for (int level = 1; level <= MAX_DEPTH; ++level) {
        Hit hit;
        intersect_scene(v, ranges, boxes, origin, convert_real3(direction), &hit, &none, level,
                        (float3)(1.0f), &contacts);
        if (hit.kind == HIT_NONE) return;
#if WITH_ABSORPTION
        {
            const bool inside = hit.kind == HIT_LIQUID ? hit.inside
                                : medium >= 0          ? medium
                                                       : liquid_contains(v, origin);
            if (inside) {
                if (ABSORPTION_R > 0) power.x *= exp(-ABSORPTION_R * hit.t);
                if (ABSORPTION_G > 0) power.y *= exp(-ABSORPTION_G * hit.t);
                if (ABSORPTION_B > 0) power.z *= exp(-ABSORPTION_B * hit.t);
            }
        }
#endif
        if (hit.kind == HIT_FLOOR) {
            if (!specular) return;
            path->outcome = 2;
            path->deposit = hit.position;
            path->power = power;
            return;
        }
        if (hit.kind != HIT_LIQUID) return;  // a box absorbs it
        if (path->liquid_hits++ == 0) path->first_liquid_hit = hit.position;
        const bool inside = hit.inside;
        const float n1 = inside ? IOR : 1.0f, n2 = inside ? 1.0f : IOR;
        const float3 facing = dot3(direction, hit.normal) < 0.0f ? hit.normal : -hit.normal;
        float R, T;
        fresnel(-dot3(direction, facing), n1, n2, &R, &T);
        specular = true;
        float3 t_dir;
        if (rng_uniform(&rng) >= R && refract(direction, facing, n1, n2, &t_dir)) {
            medium = !inside;
            direction = t_dir;
            origin = leave(hit.position, -facing, direction);
        } else {
            medium = inside;
            direction = direction - 2.0f * dot3(direction, facing) * facing;
            origin = leave(hit.position, facing, direction);
        }
    }
}

// Work-items first .. first + count - 1 of `total`: photon index = work-item, or, with
// `reversed`, total - 1 - work-item (the order-of-arrival test: the sums are fixed point, so the
// map is the same either way). stats: [0] through the box, [1] on the floor, then the floor
// power as three 64-bit fixed-point words (scale FIXED_POWER_SCALE).
__kernel void trace_photons(__global const float* v, __global const float2* ranges,
                            __global const float* boxes, volatile __global uint* map,
                            volatile __global uint* stats, long first, long count, long total,
                            int reversed) {
    const long id = get_global_id(0);
    if (id >= count) return;
    const ulong photon = (ulong)(reversed ? total - 1 - (first + id) : first + id);
    PhotonPath path;
    follow_photon(v, ranges, boxes, photon, &path);
    if (path.outcome == 0) return;
    atomic_inc(&stats[0]);
    if (path.outcome != 2) return;
    splat(map, (float)path.deposit.x, (float)path.deposit.z, path.power);
    atomic_inc(&stats[1]);
    const float pw[3] = {path.power.x, path.power.y, path.power.z};
    for (int c = 0; c < 3; ++c)
        add_fixed(stats + 2 + 2 * c, (ulong)(pw[c] * FIXED_POWER_SCALE + 0.5f));
}

// The paths of the listed photons, 10 floats each: outcome, liquid hits, the first liquid hit
// (x, y, z), the deposit (x, z) and its power (r, g, b).
__kernel void record_photons(__global const float* v, __global const float2* ranges,
                             __global const float* boxes, __global const long* photons,
                             __global float* out, long count) {
    const long id = get_global_id(0);
    if (id >= count) return;
    PhotonPath path;
    follow_photon(v, ranges, boxes, (ulong)photons[id], &path);
    __global float* o = out + 10 * id;
    o[0] = (float)path.outcome;
    o[1] = (float)path.liquid_hits;
    const bool hit = path.liquid_hits > 0, deposited = path.outcome == 2;
    o[2] = hit ? (float)path.first_liquid_hit.x : 0.0f;
    o[3] = hit ? (float)path.first_liquid_hit.y : 0.0f;
    o[4] = hit ? (float)path.first_liquid_hit.z : 0.0f;
    o[5] = deposited ? (float)path.deposit.x : 0.0f;
    o[6] = deposited ? (float)path.deposit.z : 0.0f;
    o[7] = deposited ? path.power.x : 0.0f;
    o[8] = deposited ? path.power.y : 0.0f;
    o[9] = deposited ? path.power.z : 0.0f;
}
#endif
