// The volume: cell values (0 outside), the dual grid's trilinear interpolant and the min/max
// blocks the exact method skips by. Reference counterparts: reference/render/volume.h,
// reference/render/min_max_grid.h.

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

// Whether a dual cell with these corner values may hold the iso value: the corners' range
// (fmin/fmax from corner 0 on) contains ISO; the interpolant stays inside that range.
bool corners_hold_iso(const float corners[8]) {
    float lo = corners[0], hi = corners[0];
    for (int n = 1; n < 8; ++n) {
        lo = fmin(lo, corners[n]);
        hi = fmax(hi, corners[n]);
    }
    return lo <= ISO && ISO <= hi;
}

// corners_hold_iso of every dual cell, one bit each (the reference's may_hold_iso bytes,
// liquid_intersector.h), kept in the min/max buffer after the blocks' ranges: dual cell
// (x, y, z), -1 .. N - 1 per axis, at bit (x + 1) % 32 of word (x + 1) / 32 + CANDIDATE_WORDS
// ((y + 1) + (NY + 1) (z + 1)) from float CANDIDATES_AT on. Where no ray log records, the exact
// method's walk steps over the cells without the bit reading one word, not eight values.
#define CANDIDATE_WORDS ((NX + 32) / 32)
#define CANDIDATE_ROWS ((NY + 1) * (NZ + 1))
#define CANDIDATES_AT (2 * BX * BY * BZ)

bool may_hold_iso(__global const float2* ranges, int3 c) {
    const int x = c.x + 1;
    const __global uint* words = (const __global uint*)ranges + CANDIDATES_AT;
    const uint word = words[(x >> 5) + CANDIDATE_WORDS * ((c.y + 1) + (NY + 1) * (c.z + 1))];
    return ((word >> (x & 31)) & 1u) != 0u;
}

// The candidate bits: one work-item per word, 32 dual cells of a row along x.
__kernel void build_candidates(__global const float* v, __global float2* ranges) {
    const int w = get_global_id(0);
    if (w >= CANDIDATE_WORDS * CANDIDATE_ROWS) return;
    const int row = w / CANDIDATE_WORDS, first = 32 * (w % CANDIDATE_WORDS);
    const int y = row % (NY + 1) - 1, z = row / (NY + 1) - 1;
    uint bits = 0u;
    for (int b = 0; b < 32 && first + b <= NX; ++b) {
        float corners[8];
        dual_corners(v, (int3)(first + b - 1, y, z), corners);
        if (corners_hold_iso(corners)) bits |= 1u << b;
    }
    ((__global uint*)ranges)[CANDIDATES_AT + w] = bits;
}
