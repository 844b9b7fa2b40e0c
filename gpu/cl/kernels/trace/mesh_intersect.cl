// The mesh method: the port's marching-cubes triangles, traced. Reference counterparts:
// reference/render/surface_methods.h (the mesh method), reference/render/marching_cubes.h (the
// triangles; here gpu/cl/kernels/mesh.cl extracts them on the device).

#if WITH_LIQUID && METHOD_MESH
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
// The first triangle hit of the ray over [t_min, t_max]: o + t d in cells (float, for the walk),
// origin and direction the world ray (the triangles are tested in real). *t clamped to the range.
bool mesh_walk(__global const float* v, real3 origin, real3 direction, float3 o, float3 d,
               float t_min, float t_max, float* t, float3* normal, int* inside) {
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
        const int3 c = walk.cell.xyz;
        found = mesh_cell_hit(v, c, od, dd, fmax((real)t_min, walk.t_in - slack),
                              fmin((real)t_max, walk.t_out + slack), &th, normal, inside);
        if (!found) continue;
        // A nearer triangle of the next cells may still lie within the slack.
        Walk next = walk;
        for (int n = 0; n < 2; ++n) {
            walk_advance(&next);
            if (next.done) break;
            const int3 cn = next.cell.xyz;
            real tn;
            float3 nn;
            int in;
            if (mesh_cell_hit(v, cn, od, dd, fmax((real)t_min, next.t_in - slack), th, &tn, &nn,
                              &in) &&
                tn < th) {
                th = tn;
                *normal = nn;
                *inside = in;
            }
        }
    }
    if (!found) return false;
    *t = (float)clamp(th, (real)t_min, (real)t_max);
    return true;
}
#endif
