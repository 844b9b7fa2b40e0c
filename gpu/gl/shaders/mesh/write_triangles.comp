// write_triangles (mesh.cl): one invocation per triangle t < u_total: down the pyramid to its
// sub-cell and its index there, then the triangle as 3 positions and 3 normals (18 floats) at
// mesh_out[u_at + 18 t]; a loop's centre vertex is counted in centres[0].
// Dispatch ceil(u_total / 64) groups (none when u_total is 0, as the host skips the CL kernel).
layout(local_size_x = 64) in;

layout(location = 0) uniform int u_levels;
layout(location = 1) uniform uint u_total;
layout(location = 2) uniform int64_t u_at;

// The CL's `for (int r = 0; r < 3; ++r) if (ks[r] == k) {...}`, unrolled.
#define MESH_TAKE_VERTEX(r)                                          \
    if (ks[r] == k) {                                                \
        p[r] = q;                                                    \
        normal[r] = mesh_surface_normal(mesh_vertex_cell(g, axis), q); \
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

    int next[12];
    mesh_face_segments(w, next);
    bool used[12] = MESH_NO_EDGES;
    int loop[12] = MESH_ZERO_LOOP, m, apex = 0;
    // The loop that holds triangle `rest` of this sub-cell, and rest becomes its index there.
    while ((m = mesh_next_loop(next, used, loop)) > 0) {
        apex = mesh_fan_apex(loop, m);
        const int n = apex >= 0 ? m - 2 : m;
        if (rest < uint(n)) break;
        rest -= uint(n);
    }
    const ivec3 origin = (cell + 1) * REFINE + sub;  // lattice point of the sub-cell's corner 0
    // The loop's vertices that this triangle uses (k = -1: the centre).
    vec3 p[3] = vec3[3](vec3(0.0f), vec3(0.0f), vec3(0.0f));
    vec3 normal[3] = vec3[3](vec3(0.0f), vec3(0.0f), vec3(0.0f));
    int ks[3];
    if (apex >= 0) {
        ks[0] = apex;
        ks[1] = (apex + int(rest) + 1) % m;
        ks[2] = (apex + int(rest) + 2) % m;
    } else {
        ks[0] = -1;
        ks[1] = int(rest);
        ks[2] = (int(rest) + 1) % m;
    }
    precise vec3 mean = vec3(0.0f);
    for (int k = 0; k < m; ++k) {
        const int e = loop[k], axis = e / 4, lo = MESH_EDGE_LOWER[e], hi = lo | (1 << axis);
        const float a = w[lo], b = w[hi];
        precise float along = (ISO - a) / (b - a);
        const ivec3 g = origin + ivec3(lo & 1, (lo >> 1) & 1, lo >> 2);
        precise vec3 q = mesh_lattice_position(g);
        if (axis == 0) q.x += along / float(REFINE);
        if (axis == 1) q.y += along / float(REFINE);
        if (axis == 2) q.z += along / float(REFINE);
        mean += q;
        MESH_TAKE_VERTEX(0)
        MESH_TAKE_VERTEX(1)
        MESH_TAKE_VERTEX(2)
    }
    if (apex < 0) {
        // The centre: the loop's mean, moved onto the surface by Newton steps on this
        // sub-cell's interpolant, kept inside the sub-cell.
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
        if (rest == 0u) atomicAdd(centres[0], 1u);  // the CL's atomic_inc
    }
    const int64_t o = u_at + 18l * int64_t(t);
    MESH_STORE_VERTEX(0)
    MESH_STORE_VERTEX(1)
    MESH_STORE_VERTEX(2)
}
