// Marching cubes on the device as a HistoPyramid (Ziegler et al. 2006; Dyken et al. 2008),
// OpenCL C 1.2, float: the port's own extraction of the `mesh` baseline's surface, written from
// the specification in marching_cubes.h's header comment (volume.h, normals.h for the field).
//
// - The surface: the iso-surface of the trilinear interpolant over the dual grid, dual cells
//   -1..n-1 per axis, values outside the domain 0. Each dual cell is split into REFINE^3
//   sub-cells whose corners sample the interpolant; a vertex on each crossed sub-cell edge by
//   linear interpolation; each face resolved on its own by the asymptotic decider; the loops the
//   face segments make are fanned, around an extra centre vertex (Newton steps onto the surface)
//   where a loop crosses an ambiguous face twice; counter-clockwise seen from low values.
// - The pyramid: level 0 holds one count per sub-cell, sub-cells of a dual cell together and
//   dual cells x fastest, so the output is ordered dual cell by dual cell; each level above sums
//   8 consecutive entries of the one below, up to one total. One work-item per triangle walks
//   down to its sub-cell and its index there and writes the triangle as 3 positions and 3 normals.
// - Normals (NORMALS_SMOOTH: trilinear blend of the central-difference gradients at the dual
//   cell's 8 corner cells; else the exact gradient of the interpolant) of a vertex shared by
//   several dual cells are taken in the lowest of them, as the welded reference mesh takes them
//   in the first cell that makes the vertex; the soup then shades without seams.
//
// The host prepends (cl_mesh.cpp): NX NY NZ ISO REFINE NORMALS_SMOOTH.

#pragma OPENCL FP_CONTRACT OFF

#define DX (NX + 1)
#define DY (NY + 1)
#define DZ (NZ + 1)
#define DUAL_CELLS (DX * DY * DZ)
#define SUB (REFINE * REFINE * REFINE)
#define SAMPLES ((REFINE + 1) * (REFINE + 1) * (REFINE + 1))
/// Enough triangles for any sub-cell: its loops use each of the 12 edges at most once, and a
/// loop of m edges makes m - 2 triangles, or m around a centre.
#define MAX_CUBE_TRIANGLES 12

// ---- tables -------------------------------------------------------------------------------
// Corner n at (n & 1, (n >> 1) & 1, n >> 2). Edge e runs along axis e / 4 from EDGE_LOWER[e]
// (that axis's bit clear) to the corner with the bit set.
__constant int EDGE_LOWER[12] = {0, 2, 4, 6, 0, 1, 4, 5, 0, 1, 2, 3};
// The faces -x, +x, -y, +y, -z, +z, corners counter-clockwise seen from outside the cube.
__constant int FACE_CORNERS[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4},
                                     {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
// Face edge k joins face corners k and k + 1.
__constant int FACE_EDGES[6][4] = {{8, 6, 10, 4},  {5, 11, 7, 9}, {0, 9, 2, 8},
                                   {10, 3, 11, 1}, {4, 1, 5, 0},  {2, 7, 3, 6}};
// Bit b of SHARE_FACE[a]: edges a and b lie on a common face (a on itself included).
__constant int SHARE_FACE[12] = {0x337, 0xc3b, 0x3cd, 0xcce, 0x573, 0xab3,
                                 0x5dc, 0xaec, 0x755, 0xba5, 0xd5a, 0xeaa};

// ---- the field ----------------------------------------------------------------------------

float cell_value(__global const float* v, int i, int j, int k) {
    if (i < 0 || j < 0 || k < 0 || i >= NX || j >= NY || k >= NZ) return 0.0f;
    return v[i + NX * (j + NY * k)];
}

void dual_corners(__global const float* v, int3 c, float corners[8]) {
    if (c.x >= 0 && c.y >= 0 && c.z >= 0 && c.x + 1 < NX && c.y + 1 < NY && c.z + 1 < NZ) {
        // Inside the domain: no bounds tests.
        __global const float* p = v + c.x + NX * (c.y + NY * c.z);
        corners[0] = p[0];
        corners[1] = p[1];
        corners[2] = p[NX];
        corners[3] = p[NX + 1];
        corners[4] = p[NX * NY];
        corners[5] = p[NX * NY + 1];
        corners[6] = p[NX * NY + NX];
        corners[7] = p[NX * NY + NX + 1];
        return;
    }
    for (int n = 0; n < 8; ++n)
        corners[n] = cell_value(v, c.x + (n & 1), c.y + ((n >> 1) & 1), c.z + (n >> 2));
}

// a + t (b - a), b itself at t = 1: a lattice point on a face that two dual cells share gets
// the same bits from both (at t = 0 it is a already), so their face decisions agree.
float lerp_exact(float a, float b, float t) {
    return t == 1.0f ? b : a + t * (b - a);
}

float trilinear_exact(const float c[8], float x, float y, float z) {
    const float c00 = lerp_exact(c[0], c[1], x), c10 = lerp_exact(c[2], c[3], x);
    const float c01 = lerp_exact(c[4], c[5], x), c11 = lerp_exact(c[6], c[7], x);
    return lerp_exact(lerp_exact(c00, c10, y), lerp_exact(c01, c11, y), z);
}

// volume.h's trilinear and normals.h's trilinear_gradient, in their order of operations.
float trilinear(const float c[8], float3 q) {
    const float c00 = c[0] + q.x * (c[1] - c[0]), c10 = c[2] + q.x * (c[3] - c[2]);
    const float c01 = c[4] + q.x * (c[5] - c[4]), c11 = c[6] + q.x * (c[7] - c[6]);
    const float c0 = c00 + q.y * (c10 - c00), c1 = c01 + q.y * (c11 - c01);
    return c0 + q.z * (c1 - c0);
}

float3 trilinear_gradient(const float c[8], float3 q) {
    const float x = q.x, y = q.y, z = q.z;
    const float dx = (1 - y) * (1 - z) * (c[1] - c[0]) + y * (1 - z) * (c[3] - c[2]) +
                     (1 - y) * z * (c[5] - c[4]) + y * z * (c[7] - c[6]);
    const float dy = (1 - x) * (1 - z) * (c[2] - c[0]) + x * (1 - z) * (c[3] - c[1]) +
                     (1 - x) * z * (c[6] - c[4]) + x * z * (c[7] - c[5]);
    const float dz = (1 - x) * (1 - y) * (c[4] - c[0]) + x * (1 - y) * (c[5] - c[1]) +
                     (1 - x) * y * (c[6] - c[2]) + x * y * (c[7] - c[3]);
    return (float3)(dx, dy, dz);
}

float dot3(float3 a, float3 b) {
    const float x = a.x * b.x, y = a.y * b.y, z = a.z * b.z;
    return x + y + z;
}

// The outward unit normal at world point p (cells) in dual cell c; zero where the gradient is.
float3 surface_normal(__global const float* v, int3 c, float3 p) {
    const float3 q = p - (convert_float3(c) + 0.5f);
    float3 g;
#if NORMALS_SMOOTH
    float gx[8], gy[8], gz[8];
    for (int n = 0; n < 8; ++n) {
        const int i = c.x + (n & 1), j = c.y + ((n >> 1) & 1), k = c.z + (n >> 2);
        gx[n] = 0.5f * (cell_value(v, i + 1, j, k) - cell_value(v, i - 1, j, k));
        gy[n] = 0.5f * (cell_value(v, i, j + 1, k) - cell_value(v, i, j - 1, k));
        gz[n] = 0.5f * (cell_value(v, i, j, k + 1) - cell_value(v, i, j, k - 1));
    }
    g = (float3)(trilinear(gx, q), trilinear(gy, q), trilinear(gz, q));
#else
    float corners[8];
    dual_corners(v, c, corners);
    g = trilinear_gradient(corners, q);
#endif
    const float length = sqrt(dot3(g, g));
    return length > 0.0f ? -g / length : (float3)(0.0f);
}

// ---- one sub-cell -------------------------------------------------------------------------

// The corner values of sub-cell s (x fastest) of a dual cell with corners c.
void sub_cell_corners(const float c[8], int3 s, float out[8]) {
    const float inv = 1.0f / REFINE;
    for (int n = 0; n < 8; ++n)
        out[n] =
            trilinear_exact(c, (float)(s.x + (n & 1)) * inv, (float)(s.y + ((n >> 1) & 1)) * inv,
                            (float)(s.z + (n >> 2)) * inv);
}

// The face segments of a cube: next[e] is the crossed edge where the segment that starts at
// crossed edge e ends (-1: e not crossed). Inside is value > ISO. Returns the inside mask.
int face_segments(const float w[8], int next[12]) {
    int inside = 0;
    for (int n = 0; n < 8; ++n)
        if (w[n] > ISO) inside |= 1 << n;
    for (int e = 0; e < 12; ++e) next[e] = -1;
    if (inside == 0 || inside == 255) return inside;
    for (int f = 0; f < 6; ++f) {
        int in[4];
        for (int k = 0; k < 4; ++k) in[k] = (inside >> FACE_CORNERS[f][k]) & 1;
        // Walking the corners counter-clockwise, an edge from outside to inside is where a
        // segment enters the face, the other way where one leaves; segments run entry -> exit.
        int crossings = 0, entry = 0, exit = 0;
        for (int k = 0; k < 4; ++k) {
            if (in[k] == in[(k + 1) & 3]) continue;
            ++crossings;
            if (in[(k + 1) & 3])
                entry = k;
            else
                exit = k;
        }
        if (crossings == 2) {
            next[FACE_EDGES[f][entry]] = FACE_EDGES[f][exit];
        } else if (crossings == 4) {
            // Inside corners on a diagonal: the asymptotic decider on the face's bilinear
            // interpolant, its corners in ascending index order (the same order, so the same
            // bits, in both cells that share the face).
            int sorted[4];
            for (int k = 0; k < 4; ++k) sorted[k] = FACE_CORNERS[f][k];
            for (int a = 1; a < 4; ++a)
                for (int b = a; b > 0 && sorted[b - 1] > sorted[b]; --b) {
                    const int t = sorted[b];
                    sorted[b] = sorted[b - 1];
                    sorted[b - 1] = t;
                }
            const float a00 = w[sorted[0]], a10 = w[sorted[1]], a01 = w[sorted[2]],
                        a11 = w[sorted[3]];
            const float saddle = (a00 * a11 - a10 * a01) / (a00 + a11 - a10 - a01);
            // Above ISO the inside corners join through the face's centre: each segment cuts
            // off an outside corner (entry k to the exit before it); else each cuts off an
            // inside corner (entry k to the exit after it).
            const bool joined = saddle > ISO;
            for (int k = 0; k < 4; ++k) {
                if (in[k] || !in[(k + 1) & 3]) continue;
                next[FACE_EDGES[f][k]] = FACE_EDGES[f][joined ? (k + 3) & 3 : (k + 1) & 3];
            }
        }
    }
    return inside;
}

// The fan apex of a loop: the first position s whose diagonals join no two edges on a common
// face (a neighbour across that face could make the same diagonal, and that edge would carry
// four triangles); -1 where there is none, and the loop goes around a centre vertex.
int fan_apex(const int loop[12], int m) {
    for (int s = 0; s < m; ++s) {
        bool ok = true;
        for (int i = 2; i + 1 < m && ok; ++i)
            ok = !((SHARE_FACE[loop[s]] >> loop[(s + i) % m]) & 1);
        if (ok) return s;
    }
    return -1;
}

// The next loop of the face segments, from the lowest edge not yet used; its length, 0 when
// none is left. Loops run in the segments' direction.
int next_loop(const int next[12], bool used[12], int loop[12]) {
    for (int start = 0; start < 12; ++start) {
        if (next[start] < 0 || used[start]) continue;
        int m = 0;
        for (int e = start; !used[e]; e = next[e]) {
            used[e] = true;
            loop[m++] = e;
        }
        return m;
    }
    return 0;
}

int cube_triangles(const float w[8]) {
    int next[12];
    face_segments(w, next);
    bool used[12] = {false};
    int loop[12], count = 0;
    for (int m; (m = next_loop(next, used, loop)) > 0;) count += fan_apex(loop, m) >= 0 ? m - 2 : m;
    return count;
}

// ---- level 0 and the sums -----------------------------------------------------------------

int3 dual_cell_of(int d) {
    return (int3)(d % DX - 1, (d / DX) % DY - 1, d / (DX * DY) - 1);
}

bool crosses(const float c[8]) {
    float lo = c[0], hi = c[0];
    for (int n = 1; n < 8; ++n) {
        lo = fmin(lo, c[n]);
        hi = fmax(hi, c[n]);
    }
    // The interpolant stays in [lo, hi]: no crossing at any refinement outside it.
    return hi > ISO && lo <= ISO;
}

// One work-item per dual cell, over (DX, DY, DZ): the triangle counts of its sub-cells.
__kernel void count_triangles(__global const float* v, __global uchar* base) {
    const int3 cell = (int3)(get_global_id(0), get_global_id(1), get_global_id(2));
    const int d = cell.x + DX * (cell.y + DY * cell.z);
    float c[8];
    dual_corners(v, cell - 1, c);
    __global uchar* out = base + (size_t)d * SUB;
    if (!crosses(c)) {
        for (int s = 0; s < SUB; ++s) out[s] = 0;
        return;
    }
    for (int s = 0; s < SUB; ++s) {
        float w[8];
        sub_cell_corners(c, (int3)(s % REFINE, (s / REFINE) % REFINE, s / (REFINE * REFINE)), w);
        out[s] = (uchar)cube_triangles(w);
    }
}

__kernel void sum_base(__global const uchar* base, long n, __global uint* sums, long out_at) {
    const long i = get_global_id(0);
    if (i >= (n + 7) / 8) return;
    uint total = 0;
    for (long j = 8 * i; j < min(8 * i + 8, n); ++j) total += base[j];
    sums[out_at + i] = total;
}

__kernel void sum_level(__global uint* sums, long in_at, long n, long out_at) {
    const long i = get_global_id(0);
    if (i >= (n + 7) / 8) return;
    uint total = 0;
    for (long j = 8 * i; j < min(8 * i + 8, n); ++j) total += sums[in_at + j];
    sums[out_at + i] = total;
}

// Entry i of level l: level 0 is `base`, level l > 0 starts at sums[level_at[l]].
uint level_entry(__global const uchar* base, __global const uint* sums,
                 __global const long* level_at, int l, long i) {
    return l == 0 ? base[i] : sums[level_at[l] + i];
}

// One work-item per dual cell: its first triangle and its count, as two ints at out[at + 2 d].
// The count is the entry of the level whose entries are whole dual cells (8^CELL_LEVEL = SUB);
// the first is the sum of everything before it, gathered on the way up (0 for an empty cell).
__kernel void dual_cell_ranges(__global const uchar* base, __global const uint* sums,
                               __global const long* level_at, __global const long* level_size,
                               int levels, __global float* out, long at) {
    const int d = get_global_id(0);
    if (d >= DUAL_CELLS) return;
    const int cell_level = REFINE == 1 ? 0 : REFINE == 2 ? 1 : 2;
    const uint count = level_entry(base, sums, level_at, cell_level, d);
    uint first = 0;
    if (count == 0) {  // most cells: the tracer reads no triangle of theirs, the first is moot
        out[at + 2 * (long)d] = as_float(first);
        out[at + 2 * (long)d + 1] = as_float(count);
        return;
    }
    long i = d;
    for (int l = cell_level; l < levels; ++l) {
        for (long j = i & ~7L; j < i; ++j) first += level_entry(base, sums, level_at, l, j);
        i >>= 3;
    }
    out[at + 2 * (long)d] = as_float(first);
    out[at + 2 * (long)d + 1] = as_float(count);
}

// ---- one work-item per triangle -----------------------------------------------------------

// World position (cells) of refined lattice point g: dual cell c's corner 0 is lattice point
// (c + 1) REFINE, at c + 0.5.
float3 lattice_position(int3 g) {
    return convert_float3(g) / (float)REFINE - 0.5f;
}

// The lowest dual cell (each axis, clamped to the grid) that holds the vertex on the edge from
// lattice point g along `axis`: every dual cell that holds the edge makes that vertex.
int3 vertex_cell(int3 g, int axis) {
    int c[3] = {g.x, g.y, g.z};
    for (int a = 0; a < 3; ++a) {
        const int q = c[a] / REFINE;  // g >= 0
        c[a] = a != axis && c[a] % REFINE == 0 ? q - 2 : q - 1;
    }
    return clamp((int3)(c[0], c[1], c[2]), (int3)(-1), (int3)(NX - 1, NY - 1, NZ - 1));
}

__kernel void write_triangles(__global const float* v, __global const uchar* base,
                              __global const uint* sums, __global const long* level_at,
                              __global const long* level_size, int levels, uint total,
                              __global float* out, long at, __global uint* centres) {
    const uint t = get_global_id(0);
    if (t >= total) return;
    // Down the pyramid: at each level, the child whose running sum passes t.
    long i = 0;
    uint rest = t;
    for (int l = levels - 1; l >= 0; --l) {
        const long end = min(8 * i + 8, level_size[l]);
        long j = 8 * i;
        for (; j + 1 < end; ++j) {
            const uint n = level_entry(base, sums, level_at, l, j);
            if (rest < n) break;
            rest -= n;
        }
        i = j;
    }
    const int d = (int)(i / SUB), s = (int)(i % SUB);
    const int3 cell = dual_cell_of(d);
    const int3 sub = (int3)(s % REFINE, (s / REFINE) % REFINE, s / (REFINE * REFINE));
    float c[8], w[8];
    dual_corners(v, cell, c);
    sub_cell_corners(c, sub, w);

    int next[12];
    face_segments(w, next);
    bool used[12] = {false};
    int loop[12], m, apex = 0;
    // The loop that holds triangle `rest` of this sub-cell, and rest becomes its index there.
    while ((m = next_loop(next, used, loop)) > 0) {
        apex = fan_apex(loop, m);
        const int n = apex >= 0 ? m - 2 : m;
        if (rest < (uint)n) break;
        rest -= n;
    }
    const int3 origin = (cell + 1) * REFINE + sub;  // lattice point of the sub-cell's corner 0
    // The loop's vertices that this triangle uses (k = -1: the centre).
    float3 p[3], normal[3];
    int ks[3];
    if (apex >= 0) {
        ks[0] = apex;
        ks[1] = (apex + (int)rest + 1) % m;
        ks[2] = (apex + (int)rest + 2) % m;
    } else {
        ks[0] = -1;
        ks[1] = (int)rest;
        ks[2] = ((int)rest + 1) % m;
    }
    float3 mean = (float3)(0.0f);
    for (int k = 0; k < m; ++k) {
        const int e = loop[k], axis = e / 4, lo = EDGE_LOWER[e], hi = lo | (1 << axis);
        const float a = w[lo], b = w[hi];
        const float along = (ISO - a) / (b - a);
        const int3 g = origin + (int3)(lo & 1, (lo >> 1) & 1, lo >> 2);
        float3 q = lattice_position(g);
        if (axis == 0) q.x += along / (float)REFINE;
        if (axis == 1) q.y += along / (float)REFINE;
        if (axis == 2) q.z += along / (float)REFINE;
        mean += q;
        for (int r = 0; r < 3; ++r)
            if (ks[r] == k) {
                p[r] = q;
                normal[r] = surface_normal(v, vertex_cell(g, axis), q);
            }
    }
    if (apex < 0) {
        // The centre: the loop's mean, moved onto the surface by Newton steps on this
        // sub-cell's interpolant, kept inside the sub-cell.
        const float3 corner = lattice_position(origin);
        float3 q = (mean / (float)m - corner) * (float)REFINE;
        for (int step = 0; step < 16; ++step) {
            const float f = trilinear(w, q) - ISO;
            const float3 g = trilinear_gradient(w, q);
            const float g2 = dot3(g, g);
            if (f == 0.0f || !(g2 > 0.0f)) break;
            q = clamp(q - g * (f / g2), 0.0f, 1.0f);
        }
        p[0] = corner + q / (float)REFINE;
        normal[0] = surface_normal(v, cell, p[0]);
        if (rest == 0) atomic_inc(centres);
    }
    __global float* o = out + at + 18 * (long)t;
    for (int r = 0; r < 3; ++r) {
        vstore3(p[r], r, o);
        vstore3(normal[r], 3 + r, o);
    }
}
