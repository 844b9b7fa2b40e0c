// GLSL translation of gpu/cl/kernels/trace/volume.cl: the volume's cell values (0 outside), the
// dual grid's trilinear interpolant and the min/max blocks the exact method skips by.
// Reference counterparts: reference/render/volume.h, reference/render/min_max_grid.h.
//
// Differs from volume.cl: the buffers are the global SSBOs below, not pointer parameters; the
// min/max kernel's body is the entry build_min_max.comp; with FILL_TEXTURE (the host's default
// but on llvmpipe) the fill levels are read from an R32F 3D texture and the min/max blocks from
// an RG32F one, texel by texel (texelFetch returns the stored floats, so the values, and every
// result, are the buffers' bit for bit).

#define WITH_LIQUID (NX > 0 && NY > 0 && NZ > 0)

// The CL `v`: the fill levels, x fastest; for the mesh method the mesh follows from MESH_AT on
// (mesh_intersect.glsl).
layout(std430, binding = 0) readonly buffer VolumeBuffer {
    float volume_values[];
};
// The min/max blocks: (min, max) per block of BLOCK^3 dual cells, x fastest.
layout(std430, binding = 1) buffer RangesBuffer {
    vec2 ranges[];
};

#if defined(FILL_TEXTURE) && FILL_TEXTURE
// The fill levels as NX x NY x NZ texels on texture unit 0; the buffer above then holds the
// mesh method's data only (from MESH_AT on). The min/max blocks as BX x BY x BZ RG32F texels
// on texture unit 1, written by build_min_max.comp through image unit 0 (RangesBuffer unused).
layout(binding = 0) uniform sampler3D fill_texture;
layout(binding = 1) uniform sampler3D ranges_texture;
#define FILL_AT(i, j, k) texelFetch(fill_texture, ivec3(i, j, k), 0).r
#define RANGE_AT(bx, by, bz) texelFetch(ranges_texture, ivec3(bx, by, bz), 0).rg
#else
#define FILL_AT(i, j, k) volume_values[(i) + NX * ((j) + NY * (k))]
#define RANGE_AT(bx, by, bz) ranges[(bx) + BX * ((by) + BY * (bz))]
#endif

// The candidate bits (volume.cl's may_hold_iso): corners_hold_iso of every dual cell, one bit
// each, dual cell (x, y, z), -1 .. N - 1 per axis, at bit (x + 1) % 32 of word (x + 1) / 32 +
// CANDIDATE_WORDS ((y + 1) + (NY + 1) (z + 1)); written by build_candidates.comp. Where no ray
// log records, the exact method's cell loop reads this word, not the cell's eight corners
// (surface_methods.glsl, trace_cells).
#define CANDIDATE_WORDS ((NX + 32) / 32)
#define CANDIDATE_ROWS ((NY + 1) * (NZ + 1))
layout(std430, binding = 19) buffer CandidatesBuffer {
    uint candidate_words[];
};

bool may_hold_iso(ivec3 c) {
    int x = c.x + 1;
    uint word = candidate_words[(x >> 5) + CANDIDATE_WORDS * ((c.y + 1) + (NY + 1) * (c.z + 1))];
    return ((word >> uint(x & 31)) & 1u) != 0u;
}

float cell_value(int i, int j, int k) {
    if (i < 0 || j < 0 || k < 0 || i >= NX || j >= NY || k >= NZ) return 0.0f;
    return FILL_AT(i, j, k);
}

// Unrolled, as the other per-cell loops: llvmpipe counts every loop iteration against a limit
// per invocation (base.glsl, "the loop guard").
#define DUAL_CORNER(n) \
    corners[n] = cell_value(c.x + ((n)&1), c.y + (((n) >> 1) & 1), c.z + (((n) >> 2) & 1))
void dual_corners(ivec3 c, out float corners[8]) {
    DUAL_CORNER(0);
    DUAL_CORNER(1);
    DUAL_CORNER(2);
    DUAL_CORNER(3);
    DUAL_CORNER(4);
    DUAL_CORNER(5);
    DUAL_CORNER(6);
    DUAL_CORNER(7);
}

// Whether a dual cell with these corner values may hold the iso value: the corners' range
// (fmin/fmax from corner 0 on) contains ISO; the interpolant stays inside that range.
bool corners_hold_iso(float corners[8]) {
    float lo = corners[0], hi = corners[0];
    // Unrolled (base.glsl, "the loop guard").
#define CORNER_RANGE(n)           \
    lo = cl_fmin(lo, corners[n]); \
    hi = cl_fmax(hi, corners[n])
    CORNER_RANGE(1);
    CORNER_RANGE(2);
    CORNER_RANGE(3);
    CORNER_RANGE(4);
    CORNER_RANGE(5);
    CORNER_RANGE(6);
    CORNER_RANGE(7);
    return lo <= ISO && ISO <= hi;
}

float trilinear8(float c[8], vec3 l) {
    precise float c00 = c[0] + l.x * (c[1] - c[0]), c10 = c[2] + l.x * (c[3] - c[2]);
    precise float c01 = c[4] + l.x * (c[5] - c[4]), c11 = c[6] + l.x * (c[7] - c[6]);
    precise float c0 = c00 + l.y * (c10 - c00), c1 = c01 + l.y * (c11 - c01);
    precise float value = c0 + l.z * (c1 - c0);
    return value;
}

ivec3 dual_cell_at(vec3 p) {
    precise float x = p.x - 0.5f, y = p.y - 0.5f, z = p.z - 0.5f;
    return ivec3(int(floor(x)), int(floor(y)), int(floor(z)));
}

vec3 dual_origin(ivec3 c) {
    precise vec3 origin = vec3(c) + 0.5f;
    return origin;
}

// The interpolant at p (cells), 0 outside the dual grid's box.
float sample_volume(vec3 p) {
    precise float hx = float(NX) + 0.5f, hy = float(NY) + 0.5f, hz = float(NZ) + 0.5f;
    if (!(p.x >= -0.5f && p.y >= -0.5f && p.z >= -0.5f && p.x <= hx && p.y <= hy && p.z <= hz))
        return 0.0f;
    ivec3 c = dual_cell_at(p);
    float corners[8];
    dual_corners(c, corners);
    precise vec3 local = p - dual_origin(c);
    return trilinear8(corners, local);
}
