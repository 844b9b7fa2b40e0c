// Marching cubes on the device as a HistoPyramid: the GLSL 4.50 translation of the library part
// of gpu/cl/kernels/mesh.cl (everything before its kernels), the same operations in the same
// order. See mesh.cl's header for the method and README.md here for every difference.
//
// The host prepends "#version 450", "#extension GL_ARB_gpu_shader_int64 : enable" and the defines
// of cl_mesh.cpp: NX NY NZ ISO REFINE NORMALS_SMOOTH; the entry follows this file.
//
// Names: the CL's functions and tables carry a mesh_ / MESH_ prefix here (mesh_dual_corners is
// dual_corners, MESH_EDGE_LOWER is EDGE_LOWER, ...), so that this file can someday be joined
// with the tracer's parts (which have their own dual_corners, dot3, cl_fmin). The derived
// macros keep the CL's names.
//
// Unfused arithmetic: the CL has `#pragma OPENCL FP_CONTRACT OFF`; every float value computed
// here is held in a `precise` variable (no fma, no reassociation).

#define DX (NX + 1)
#define DY (NY + 1)
#define DZ (NZ + 1)
#define DUAL_CELLS (DX * DY * DZ)
#define SUB (REFINE * REFINE * REFINE)
#define SAMPLES ((REFINE + 1) * (REFINE + 1) * (REFINE + 1))
/// Enough triangles for any sub-cell: its loops use each of the 12 edges at most once, and a
/// loop of m edges makes m - 2 triangles, or m around a centre.
#define MAX_CUBE_TRIANGLES 12
#define MESH_TABLE_STRIDE (2 + MAX_CUBE_TRIANGLES)
// A triangle table word's vertex edge for the loop's centre vertex (edges are 0..11).
#define MESH_CENTRE 15

// ---- buffers (std430) ---------------------------------------------------------------------
// The CL's kernel pointer arguments; GLSL has no pointers, so the functions read these.

layout(std430, binding = 0) readonly buffer MeshVolume { float volume_values[]; };  // v
// The CL's uchar buffer `base` (same indices, same values 0..12): GL 4.5 has no 8-bit storage,
// so at REFINE 2 and 4 (MESH_BASE_PACKED) four counts share a uint, sub-cell i in byte i % 4 of
// base[i / 4], and one uint per sub-cell at REFINE 1, where neighbouring invocations would
// share a uint (mesh_level_entry reads either).
layout(std430, binding = 1) buffer MeshBase { uint base[]; };
#define MESH_BASE_PACKED (SUB >= 8)
// Counts a uint of `base`: 4 packed, else 1.
#define MESH_BASE_WORD (MESH_BASE_PACKED ? 4 : 1)
layout(std430, binding = 2) buffer MeshSums { uint sums[]; };
layout(std430, binding = 3) readonly buffer MeshLevelAt { int64_t level_at[]; };
layout(std430, binding = 4) readonly buffer MeshLevelSize { int64_t level_size[]; };
layout(std430, binding = 5) buffer MeshOut { float mesh_out[]; };  // out
layout(std430, binding = 6) buffer MeshCentres { uint centres[]; };
// Triangles per cube case (no CL counterpart): entry inside + 256 joined, inside the corners'
// mask and joined the ambiguous faces' decisions (mesh_write_case); written by
// count_table.comp, read by count_triangles.
layout(std430, binding = 7) buffer MeshCountTable { uint count_table[]; };
// The triangles of every cube case (no CL counterpart), MESH_TABLE_STRIDE uints per case at
// MESH_TABLE_STRIDE (inside + 256 joined): the case's loops' edges, in loop order, 4 bits each
// (the first two uints, as one uint64, low bits first), then one word per triangle
// (mesh_table_word). Written by count_table.comp beside the counts, read by write_triangles,
// so the case analysis runs once per case, not once per triangle.
layout(std430, binding = 8) buffer MeshTriangleTable { uint triangle_table[]; };

// ---- tables -------------------------------------------------------------------------------
// Corner n at (n & 1, (n >> 1) & 1, n >> 2). Edge e runs along axis e / 4 from EDGE_LOWER[e]
// (that axis's bit clear) to the corner with the bit set.
const int MESH_EDGE_LOWER[12] = int[12](0, 2, 4, 6, 0, 1, 4, 5, 0, 1, 2, 3);
// The faces -x, +x, -y, +y, -z, +z, corners counter-clockwise seen from outside the cube
// (the CL's [6][4], flattened: face f's corner k at 4 f + k).
const int MESH_FACE_CORNERS[24] =
    int[24](0, 4, 6, 2, 1, 3, 7, 5, 0, 1, 5, 4, 2, 6, 7, 3, 0, 2, 3, 1, 4, 5, 7, 6);
// Face edge k joins face corners k and k + 1 (flattened as above).
const int MESH_FACE_EDGES[24] =
    int[24](8, 6, 10, 4, 5, 11, 7, 9, 0, 9, 2, 8, 10, 3, 11, 1, 4, 1, 5, 0, 2, 7, 3, 6);
// Each face's corners in ascending index order: what the CL's insertion sort of FACE_CORNERS[f]
// yields (a constant, so a table here; the same corners in the same order).
const int MESH_FACE_SORTED[24] =
    int[24](0, 2, 4, 6, 1, 3, 5, 7, 0, 1, 4, 5, 2, 3, 6, 7, 0, 1, 2, 3, 4, 5, 6, 7);
// Bit b of SHARE_FACE[a]: edges a and b lie on a common face (a on itself included).
const int MESH_SHARE_FACE[12] =
    int[12](0x337, 0xc3b, 0x3cd, 0xcce, 0x573, 0xab3, 0x5dc, 0xaec, 0x755, 0xba5, 0xd5a, 0xeaa);

// ---- helpers ------------------------------------------------------------------------------

// OpenCL's fmin/fmax: GLSL's min/max are undefined for a NaN operand, OpenCL's return the
// other operand.
float mesh_fmin(float a, float b) {
    return (b < a || isnan(a)) ? b : a;
}

float mesh_fmax(float a, float b) {
    return (b > a || isnan(a)) ? b : a;
}

// ---- the field ----------------------------------------------------------------------------

float mesh_cell_value(int i, int j, int k) {
    if (i < 0 || j < 0 || k < 0 || i >= NX || j >= NY || k >= NZ) return 0.0f;
    return volume_values[i + NX * (j + NY * k)];
}

#define MESH_DUAL_CORNER(n) \
    corners[n] = mesh_cell_value(c.x + ((n) & 1), c.y + (((n) >> 1) & 1), c.z + ((n) >> 2))

void mesh_dual_corners(ivec3 c, out float corners[8]) {
    if (c.x >= 0 && c.y >= 0 && c.z >= 0 && c.x + 1 < NX && c.y + 1 < NY && c.z + 1 < NZ) {
        // Inside the domain: no bounds tests.
        const int p = c.x + NX * (c.y + NY * c.z);
        corners[0] = volume_values[p];
        corners[1] = volume_values[p + 1];
        corners[2] = volume_values[p + NX];
        corners[3] = volume_values[p + NX + 1];
        corners[4] = volume_values[p + NX * NY];
        corners[5] = volume_values[p + NX * NY + 1];
        corners[6] = volume_values[p + NX * NY + NX];
        corners[7] = volume_values[p + NX * NY + NX + 1];
        return;
    }
    MESH_DUAL_CORNER(0);
    MESH_DUAL_CORNER(1);
    MESH_DUAL_CORNER(2);
    MESH_DUAL_CORNER(3);
    MESH_DUAL_CORNER(4);
    MESH_DUAL_CORNER(5);
    MESH_DUAL_CORNER(6);
    MESH_DUAL_CORNER(7);
}

// a + t (b - a), b itself at t = 1: a lattice point on a face that two dual cells share gets
// the same bits from both (at t = 0 it is a already), so their face decisions agree.
float mesh_lerp_exact(float a, float b, float t) {
    precise float r = t == 1.0f ? b : a + t * (b - a);
    return r;
}

float mesh_trilinear_exact(float c[8], float x, float y, float z) {
    precise float c00 = mesh_lerp_exact(c[0], c[1], x), c10 = mesh_lerp_exact(c[2], c[3], x);
    precise float c01 = mesh_lerp_exact(c[4], c[5], x), c11 = mesh_lerp_exact(c[6], c[7], x);
    precise float r =
        mesh_lerp_exact(mesh_lerp_exact(c00, c10, y), mesh_lerp_exact(c01, c11, y), z);
    return r;
}

// volume.h's trilinear and normals.h's trilinear_gradient, in their order of operations.
float mesh_trilinear(float c[8], vec3 q) {
    precise float c00 = c[0] + q.x * (c[1] - c[0]), c10 = c[2] + q.x * (c[3] - c[2]);
    precise float c01 = c[4] + q.x * (c[5] - c[4]), c11 = c[6] + q.x * (c[7] - c[6]);
    precise float c0 = c00 + q.y * (c10 - c00), c1 = c01 + q.y * (c11 - c01);
    precise float r = c0 + q.z * (c1 - c0);
    return r;
}

vec3 mesh_trilinear_gradient(float c[8], vec3 q) {
    precise float x = q.x, y = q.y, z = q.z;
    precise float dx = (1 - y) * (1 - z) * (c[1] - c[0]) + y * (1 - z) * (c[3] - c[2]) +
                       (1 - y) * z * (c[5] - c[4]) + y * z * (c[7] - c[6]);
    precise float dy = (1 - x) * (1 - z) * (c[2] - c[0]) + x * (1 - z) * (c[3] - c[1]) +
                       (1 - x) * z * (c[6] - c[4]) + x * z * (c[7] - c[5]);
    precise float dz = (1 - x) * (1 - y) * (c[4] - c[0]) + x * (1 - y) * (c[5] - c[1]) +
                       (1 - x) * y * (c[6] - c[2]) + x * y * (c[7] - c[3]);
    return vec3(dx, dy, dz);
}

float mesh_dot3(vec3 a, vec3 b) {
    precise float x = a.x * b.x, y = a.y * b.y, z = a.z * b.z;
    precise float r = x + y + z;
    return r;
}

#if NORMALS_SMOOTH
#define MESH_CORNER_GRADIENT(n)                                                         \
    {                                                                                   \
        const int i = c.x + ((n) & 1), j = c.y + (((n) >> 1) & 1), k = c.z + ((n) >> 2); \
        gx[n] = 0.5f * (mesh_cell_value(i + 1, j, k) - mesh_cell_value(i - 1, j, k));   \
        gy[n] = 0.5f * (mesh_cell_value(i, j + 1, k) - mesh_cell_value(i, j - 1, k));   \
        gz[n] = 0.5f * (mesh_cell_value(i, j, k + 1) - mesh_cell_value(i, j, k - 1));   \
    }
#endif

// The outward unit normal at world point p (cells) in dual cell c; zero where the gradient is.
vec3 mesh_surface_normal(ivec3 c, vec3 p) {
    precise vec3 q = p - (vec3(c) + 0.5f);
    precise vec3 g;
#if NORMALS_SMOOTH
    precise float gx[8], gy[8], gz[8];
    MESH_CORNER_GRADIENT(0)
    MESH_CORNER_GRADIENT(1)
    MESH_CORNER_GRADIENT(2)
    MESH_CORNER_GRADIENT(3)
    MESH_CORNER_GRADIENT(4)
    MESH_CORNER_GRADIENT(5)
    MESH_CORNER_GRADIENT(6)
    MESH_CORNER_GRADIENT(7)
    g = vec3(mesh_trilinear(gx, q), mesh_trilinear(gy, q), mesh_trilinear(gz, q));
#else
    float corners[8];
    mesh_dual_corners(c, corners);
    g = mesh_trilinear_gradient(corners, q);
#endif
    precise float len = sqrt(mesh_dot3(g, g));  // the CL's `length`
    precise vec3 n = -g / len;
    return len > 0.0f ? n : vec3(0.0f);
}

// ---- one sub-cell -------------------------------------------------------------------------

#define MESH_SUB_CORNER(n)                                                                  \
    {                                                                                       \
        precise float x = float(s.x + ((n) & 1)) * inv, y = float(s.y + (((n) >> 1) & 1)) * inv, \
                      z = float(s.z + ((n) >> 2)) * inv;                                    \
        w[n] = mesh_trilinear_exact(c, x, y, z);                                            \
    }

// The corner values of sub-cell s (x fastest) of a dual cell with corners c (the CL's `out`
// is w: `out` is a GLSL keyword).
void mesh_sub_cell_corners(float c[8], ivec3 s, out float w[8]) {
    precise float inv = 1.0f / float(REFINE);
    MESH_SUB_CORNER(0)
    MESH_SUB_CORNER(1)
    MESH_SUB_CORNER(2)
    MESH_SUB_CORNER(3)
    MESH_SUB_CORNER(4)
    MESH_SUB_CORNER(5)
    MESH_SUB_CORNER(6)
    MESH_SUB_CORNER(7)
}

// Walking the corners counter-clockwise, an edge from outside to inside is where a segment
// enters the face, the other way where one leaves; segments run entry -> exit.
#define MESH_FACE_CROSSING(k)                  \
    if (ins[k] != ins[((k) + 1) & 3]) {        \
        ++crossings;                           \
        if (ins[((k) + 1) & 3] != 0)           \
            entry = k;                         \
        else                                   \
            exit = k;                          \
    }

#define MESH_SADDLE_SEGMENT(k)                                                              \
    if (!(ins[k] != 0 || ins[((k) + 1) & 3] == 0))                                          \
        next[MESH_FACE_EDGES[4 * f + (k)]] =                                                \
            MESH_FACE_EDGES[4 * f + (joined ? ((k) + 3) & 3 : ((k) + 1) & 3)];

// Face f's corners inside (the CL's `in`, a GLSL keyword), in the face's order.
#define MESH_FACE_INSIDE                                  \
    int ins[4];                                           \
    ins[0] = (inside >> MESH_FACE_CORNERS[4 * f]) & 1;     \
    ins[1] = (inside >> MESH_FACE_CORNERS[4 * f + 1]) & 1; \
    ins[2] = (inside >> MESH_FACE_CORNERS[4 * f + 2]) & 1; \
    ins[3] = (inside >> MESH_FACE_CORNERS[4 * f + 3]) & 1;

// Whether face f has its inside corners on a diagonal (4 crossings): the one case its segments
// depend on the values, through the asymptotic decider, and not on the inside mask alone.
bool mesh_face_ambiguous(int f, int inside) {
    MESH_FACE_INSIDE
    return ins[0] == ins[2] && ins[1] == ins[3] && ins[0] != ins[1];
}

// The asymptotic decider of an ambiguous face f: whether the face's bilinear interpolant, its
// corners in ascending index order (the same order, so the same bits, in both cells that share
// the face), is above ISO at its saddle: then the inside corners join through the face's centre.
bool mesh_face_joined(int f, float w[8]) {
    const float a00 = w[MESH_FACE_SORTED[4 * f]], a10 = w[MESH_FACE_SORTED[4 * f + 1]],
                a01 = w[MESH_FACE_SORTED[4 * f + 2]], a11 = w[MESH_FACE_SORTED[4 * f + 3]];
    precise float saddle = (a00 * a11 - a10 * a01) / (a00 + a11 - a10 - a01);
    return saddle > ISO;
}

// Face f of face_segments (the CL's loop body over f), the decider's answer given: `joined`
// matters only where the face is ambiguous.
void mesh_face_segment(int f, int inside, bool joined, inout int next[12]) {
    MESH_FACE_INSIDE
    int crossings = 0, entry = 0, exit = 0;
    MESH_FACE_CROSSING(0)
    MESH_FACE_CROSSING(1)
    MESH_FACE_CROSSING(2)
    MESH_FACE_CROSSING(3)
    if (crossings == 2) {
        next[MESH_FACE_EDGES[4 * f + entry]] = MESH_FACE_EDGES[4 * f + exit];
    } else if (crossings == 4) {
        // Above ISO each segment cuts off an outside corner (entry k to the exit before it);
        // else each cuts off an inside corner (entry k to the exit after it).
        MESH_SADDLE_SEGMENT(0)
        MESH_SADDLE_SEGMENT(1)
        MESH_SADDLE_SEGMENT(2)
        MESH_SADDLE_SEGMENT(3)
    }
}

#define MESH_INSIDE_BIT(n) \
    if (w[n] > ISO) inside |= 1 << (n);

// The inside mask of a cube's corners (inside is value > ISO).
int mesh_inside_mask(float w[8]) {
    int inside = 0;
    MESH_INSIDE_BIT(0)
    MESH_INSIDE_BIT(1)
    MESH_INSIDE_BIT(2)
    MESH_INSIDE_BIT(3)
    MESH_INSIDE_BIT(4)
    MESH_INSIDE_BIT(5)
    MESH_INSIDE_BIT(6)
    MESH_INSIDE_BIT(7)
    return inside;
}

#define MESH_DECIDE(f) \
    if (mesh_face_ambiguous(f, inside) && mesh_face_joined(f, w)) joined |= 1 << (f);

// Bit f: the ambiguous face f joins its inside corners (mesh_face_joined); 0 for the others.
int mesh_joined_faces(int inside, float w[8]) {
    int joined = 0;
    if (inside == 0 || inside == 255) return 0;
    MESH_DECIDE(0)
    MESH_DECIDE(1)
    MESH_DECIDE(2)
    MESH_DECIDE(3)
    MESH_DECIDE(4)
    MESH_DECIDE(5)
    return joined;
}

// The face segments of a cube from its inside mask and its faces' decisions (bit f of
// `joined`): next[e] is the crossed edge where the segment that starts at crossed edge e ends
// (-1: e not crossed).
void mesh_decided_segments(int inside, int joined, out int next[12]) {
    next = int[12](-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1);
    if (inside == 0 || inside == 255) return;
    mesh_face_segment(0, inside, (joined & 1) != 0, next);
    mesh_face_segment(1, inside, (joined & 2) != 0, next);
    mesh_face_segment(2, inside, (joined & 4) != 0, next);
    mesh_face_segment(3, inside, (joined & 8) != 0, next);
    mesh_face_segment(4, inside, (joined & 16) != 0, next);
    mesh_face_segment(5, inside, (joined & 32) != 0, next);
}

// The fan apex of a loop: the first position s whose diagonals join no two edges on a common
// face (a neighbour across that face could make the same diagonal, and that edge would carry
// four triangles); -1 where there is none, and the loop goes around a centre vertex.
int mesh_fan_apex(int loop[12], int m) {
    for (int s = 0; s < m; ++s) {
        bool ok = true;
        for (int i = 2; i + 1 < m && ok; ++i)
            ok = ((MESH_SHARE_FACE[loop[s]] >> loop[(s + i) % m]) & 1) == 0;
        if (ok) return s;
    }
    return -1;
}

// The next loop of the face segments, from the lowest edge not yet used; its length, 0 when
// none is left. Loops run in the segments' direction.
int mesh_next_loop(int next[12], inout bool used[12], inout int loop[12]) {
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

#define MESH_NO_EDGES bool[12](false, false, false, false, false, false, false, false, false, \
                               false, false, false)
#define MESH_ZERO_LOOP int[12](0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0)

// Triangle r of a loop (the CL's write_triangles picks its vertices so): a fan from the apex,
// or, with no apex (-1), a fan around the loop's centre (MESH_CENTRE as the first edge).
// Bits 0-3, 4-7, 8-11: the three vertices' edges; 12-15: where the loop starts among the case's
// loop edges; 16-19: its length m; bit 20: the centre fan's first triangle (counts the centre).
uint mesh_table_word(int loop[12], int m, int apex, int r, int start) {
    int e0 = MESH_CENTRE, e1 = loop[r], e2 = loop[(r + 1) % m];
    if (apex >= 0) {
        e0 = loop[apex];
        e1 = loop[(apex + r + 1) % m];
        e2 = loop[(apex + r + 2) % m];
    }
    const uint first = apex < 0 && r == 0 ? 1u : 0u;
    return uint(e0) | uint(e1) << 4 | uint(e2) << 8 | uint(start) << 12 | uint(m) << 16 |
           first << 20;
}

// The triangle table's entry of the cube case inside + 256 joined (mesh_decided_segments), at
// triangle_table[at]; returns the case's triangle count (the count_table entry). Loops come in
// mesh_next_loop's order, each loop's triangles in the order write_triangles numbers them.
int mesh_write_case(int inside, int joined, int at) {
    int next[12];
    mesh_decided_segments(inside, joined, next);
    bool used[12] = MESH_NO_EDGES;
    int loop[12] = MESH_ZERO_LOOP, count = 0, start = 0, m;
    uint64_t edges = 0ul;
    while ((m = mesh_next_loop(next, used, loop)) > 0) {
        for (int k = 0; k < m; ++k) edges |= uint64_t(loop[k]) << (4 * (start + k));
        const int apex = mesh_fan_apex(loop, m);
        const int n = apex >= 0 ? m - 2 : m;
        for (int r = 0; r < n; ++r)
            triangle_table[at + 2 + count++] = mesh_table_word(loop, m, apex, r, start);
        start += m;
    }
    for (int t = count; t < MAX_CUBE_TRIANGLES; ++t) triangle_table[at + 2 + t] = 0u;
    const uvec2 halves = unpackUint2x32(edges);
    triangle_table[at] = halves.x;
    triangle_table[at + 1] = halves.y;
    return count;
}

// The cube case of corner values w: its inside mask and its ambiguous faces' decisions, the
// tables' index (the case analysis is done once per case, not per cube).
int mesh_cube_case(float w[8]) {
    const int inside = mesh_inside_mask(w);
    return inside + 256 * mesh_joined_faces(inside, w);
}

// The triangles of a cube with corner values w: the count table's entry for its case.
int mesh_cube_triangles(float w[8]) {
    return int(count_table[mesh_cube_case(w)]);
}

// ---- level 0 and the sums -----------------------------------------------------------------

ivec3 mesh_dual_cell_of(int d) {
    return ivec3(d % DX - 1, (d / DX) % DY - 1, d / (DX * DY) - 1);
}

#define MESH_RANGE(n)              \
    lo = mesh_fmin(lo, c[n]);      \
    hi = mesh_fmax(hi, c[n]);

bool mesh_crosses(float c[8]) {
    float lo = c[0], hi = c[0];
    MESH_RANGE(1)
    MESH_RANGE(2)
    MESH_RANGE(3)
    MESH_RANGE(4)
    MESH_RANGE(5)
    MESH_RANGE(6)
    MESH_RANGE(7)
    // The interpolant stays in [lo, hi]: no crossing at any refinement outside it.
    return hi > ISO && lo <= ISO;
}

// Entry i of level l: level 0 is `base`, level l > 0 starts at sums[level_at[l]].
// (Indices are 64-bit as in the CL; GLSL indexes with 32 bits, so they go through uint.)
uint mesh_level_entry(int l, int64_t i) {
    if (l == 0) return MESH_BASE_PACKED ? (base[uint(i >> 2)] >> (8 * int(i & 3l))) & 255u
                                        : base[uint(i)];
    return sums[uint(level_at[l] + i)];
}

// ---- one invocation per triangle ----------------------------------------------------------

// World position (cells) of refined lattice point g: dual cell c's corner 0 is lattice point
// (c + 1) REFINE, at c + 0.5.
vec3 mesh_lattice_position(ivec3 g) {
    precise vec3 r = vec3(g) / float(REFINE) - 0.5f;
    return r;
}

#define MESH_VERTEX_AXIS(a)                                                 \
    {                                                                       \
        const int q = c[a] / REFINE; /* g >= 0 */                           \
        c[a] = (a) != axis && c[a] % REFINE == 0 ? q - 2 : q - 1;           \
    }

// The lowest dual cell (each axis, clamped to the grid) that holds the vertex on the edge from
// lattice point g along `axis`: every dual cell that holds the edge makes that vertex.
ivec3 mesh_vertex_cell(ivec3 g, int axis) {
    int c[3] = int[3](g.x, g.y, g.z);
    MESH_VERTEX_AXIS(0)
    MESH_VERTEX_AXIS(1)
    MESH_VERTEX_AXIS(2)
    return clamp(ivec3(c[0], c[1], c[2]), ivec3(-1), ivec3(NX - 1, NY - 1, NZ - 1));
}

// The vertex on crossed edge e of a sub-cell with corner values w whose corner 0 is lattice
// point origin, in world cells; g: the edge's lower lattice point.
vec3 mesh_edge_vertex(int e, float w[8], ivec3 origin, out ivec3 g) {
    const int axis = e / 4, lo = MESH_EDGE_LOWER[e], hi = lo | (1 << axis);
    const float a = w[lo], b = w[hi];
    precise float along = (ISO - a) / (b - a);
    g = origin + ivec3(lo & 1, (lo >> 1) & 1, lo >> 2);
    precise vec3 q = mesh_lattice_position(g);
    if (axis == 0) q.x += along / float(REFINE);
    if (axis == 1) q.y += along / float(REFINE);
    if (axis == 2) q.z += along / float(REFINE);
    return q;
}
