// write_triangles (mesh.cl): one invocation per triangle t < u_total: down the pyramid to its
// sub-cell and its index there, then the triangle as 3 positions and 3 normals (18 floats) at
// mesh_out[u_at + 18 t]; a loop's centre vertex is counted in centres[0]. Where the CL runs
// the sub-cell's case analysis (face segments, loops, fan apexes) for each triangle, this reads
// the triangle's edges from the triangle table (count_table.comp), so it computes the three
// vertices it writes (and, for a centre, its loop's), not every vertex of the loop.
// Dispatch ceil(u_total / 64) groups (none when u_total is 0, as the host skips the CL kernel).
layout(local_size_x = 64) in;

layout(location = 0) uniform int u_levels;
layout(location = 1) uniform uint u_total;
layout(location = 2) uniform int64_t u_at;

// Vertex r of the triangle: on crossed edge e (its normal from the dual cell that makes that
// vertex, mesh_vertex_cell), as the CL's `for (int r = 0; r < 3; ++r) if (ks[r] == k)` takes it.
#define MESH_TAKE_VERTEX(r, e)                                               \
    {                                                                        \
        ivec3 g;                                                             \
        p[r] = mesh_edge_vertex(e, w, origin, g);                            \
        normal[r] = mesh_surface_normal(mesh_vertex_cell(g, (e) / 4), p[r]); \
    }

#define MESH_STORE_VERTEX(r)                                \
    mesh_out[uint(o + 3 * (r))] = p[r].x;                   \
    mesh_out[uint(o + 3 * (r) + 1)] = p[r].y;               \
    mesh_out[uint(o + 3 * (r) + 2)] = p[r].z;               \
    mesh_out[uint(o + 3 * (3 + (r)))] = normal[r].x;        \
    mesh_out[uint(o + 3 * (3 + (r)) + 1)] = normal[r].y;    \
    mesh_out[uint(o + 3 * (3 + (r)) + 2)] = normal[r].z;

void main() {
    const uint t = gl_GlobalInvocationID.x;
    if (t >= u_total) return;
    // Down the pyramid: at each level, the child whose running sum passes t.
    int64_t i = 0l;
    uint rest = t;
    for (int l = u_levels - 1; l >= 0; --l) {
        const int64_t end = min(8l * i + 8l, level_size[l]);
        int64_t j = 8l * i;
        for (; j + 1l < end; ++j) {
            const uint n = mesh_level_entry(l, j);
            if (rest < n) break;
            rest -= n;
        }
        i = j;
    }
    const int d = int(i / int64_t(SUB)), s = int(i % int64_t(SUB));
    const ivec3 cell = mesh_dual_cell_of(d);
    const ivec3 sub = ivec3(s % REFINE, (s / REFINE) % REFINE, s / (REFINE * REFINE));
    float c[8], w[8];
    mesh_dual_corners(cell, c);
    mesh_sub_cell_corners(c, sub, w);

    // The case's triangle `rest` (count_table.comp): its edges, and its loop for a centre.
    const int at = MESH_TABLE_STRIDE * mesh_cube_case(w);
    const uint word = triangle_table[uint(at + 2 + int(rest))];
    const int e0 = int(word & 15u), e1 = int((word >> 4) & 15u), e2 = int((word >> 8) & 15u);
    const ivec3 origin = (cell + 1) * REFINE + sub;  // lattice point of the sub-cell's corner 0
    vec3 p[3] = vec3[3](vec3(0.0f), vec3(0.0f), vec3(0.0f));
    vec3 normal[3] = vec3[3](vec3(0.0f), vec3(0.0f), vec3(0.0f));
    MESH_TAKE_VERTEX(1, e1)
    MESH_TAKE_VERTEX(2, e2)
    if (e0 != MESH_CENTRE) {
        MESH_TAKE_VERTEX(0, e0)
    } else {
        // The centre: the mean of the loop's vertices (in loop order, as the CL sums them),
        // moved onto the surface by Newton steps on this sub-cell's interpolant, kept inside
        // the sub-cell.
        const int start = int((word >> 12) & 15u), m = int((word >> 16) & 15u);
        const uint64_t edges =
            packUint2x32(uvec2(triangle_table[uint(at)], triangle_table[uint(at + 1)]));
        precise vec3 mean = vec3(0.0f);
        for (int k = 0; k < m; ++k) {
            ivec3 g;
            mean += mesh_edge_vertex(int((edges >> (4 * (start + k))) & 15ul), w, origin, g);
        }
        const vec3 corner = mesh_lattice_position(origin);
        precise vec3 q = (mean / float(m) - corner) * float(REFINE);
        for (int newton_step = 0; newton_step < 16; ++newton_step) {  // the CL's `step`
            precise float f = mesh_trilinear(w, q) - ISO;
            const vec3 g = mesh_trilinear_gradient(w, q);
            const float g2 = mesh_dot3(g, g);
            if (f == 0.0f || !(g2 > 0.0f)) break;
            q = clamp(q - g * (f / g2), 0.0f, 1.0f);
        }
        precise vec3 centre = corner + q / float(REFINE);
        p[0] = centre;
        normal[0] = mesh_surface_normal(cell, p[0]);
        if (((word >> 20) & 1u) != 0u) atomicAdd(centres[0], 1u);  // the CL's atomic_inc
    }
    const int64_t o = u_at + 18l * int64_t(t);
    MESH_STORE_VERTEX(0)
    MESH_STORE_VERTEX(1)
    MESH_STORE_VERTEX(2)
}
