// GLSL translation of gpu/cl/kernels/trace/mesh_intersect.cl: the mesh method, the port's
// marching-cubes triangles, traced. Reference counterparts: reference/render/surface_methods.h
// (the mesh method), reference/render/marching_cubes.h (the triangles; the OpenCL port extracts
// them with gpu/cl/kernels/mesh.cl).
//
// Differs from mesh_intersect.cl: the mesh is read from volume_values (binding 0) as the CL reads
// it from `v`, in the same layout (no separate buffer); results through inout parameters; the
// double literals carry GLSL's lf suffix (an unsuffixed GLSL literal is a float); index
// arithmetic in int (the host refuses a mesh past 2^31 floats).

#if WITH_LIQUID && METHOD_MESH
// The `mesh` baseline: the port's marching-cubes mesh (extracted on the device before this
// program runs), traced here. Its data follow the fill levels in the volume buffer, from MESH_AT
// on: per dual cell (x fastest, from -1) the first triangle and the count of those it made (2
// ints, stored as their bits), then the triangles in that order, 18 floats each (3 positions,
// then the 3 unit vertex normals, in cells). A triangle lies in the dual cell that made it, so
// the walk over dual cells is the mesh's acceleration structure: the first cell with a triangle
// hit in its t range holds the nearest.
#define MESH_CELLS(c) (MESH_AT + 2 * ((c.x + 1) + (NX + 1) * ((c.y + 1) + (NY + 1) * (c.z + 1))))
#define MESH_TRIS (MESH_AT + 2 * (NX + 1) * (NY + 1) * (NZ + 1))
#define MESH_TRIANGLE_FLOATS 18

#if USE_DOUBLE
#define MESH_EDGE_MARGIN 1e-7lf
#define MESH_MIN_NORMAL 1e-12lf
#define MESH_SLACK 1e-4lf
#else
#define MESH_EDGE_MARGIN 1e-7f
#define MESH_MIN_NORMAL 1e-12f
#define MESH_SLACK 1e-4f
#endif

// Slot r (0..2 positions, 3..5 normals) of triangle k.
real3 mesh_vertex(int k, int r) {
    int at = MESH_TRIS + MESH_TRIANGLE_FLOATS * k + 3 * r;
    return real3(vec3(volume_values[at], volume_values[at + 1], volume_values[at + 2]));
}

// The ray o + t d (cells) against triangle k: 0 where its line misses the triangle, 1 where it
// meets it at t within [lo, hi], 2 where it meets it outside. From the triangle's plane as the
// reference recomputes it: t, the side (1: the ray leaves the liquid), the barycentrics u, w and
// the unnormalised geometric normal.
int mesh_triangle(int k, real3 o, real3 d, real lo, real hi, out real t, out int side,
                  out real u_out, out real w_out, out real3 outward_out) {
    real3 p0 = mesh_vertex(k, 0), p1 = mesh_vertex(k, 1), p2 = mesh_vertex(k, 2);
    // Moller-Trumbore for the barycentrics, with a rounding margin on the edges so that
    // rays through a shared edge do not slip between its two triangles.
    precise real3 e1 = p1 - p0, e2 = p2 - p0;
    precise real3 pv = cross(d, e2);
    precise real det = dot(e1, pv);
    if (det == real(0)) return 0;
    precise real inv = real(1) / det;
    precise real3 tv = o - p0;
    precise real u = dot(tv, pv) * inv;
    precise real3 qv = cross(tv, e1);
    precise real w = dot(d, qv) * inv;
    real margin = MESH_EDGE_MARGIN;
    precise real uw = u + w, upper = real(1) + margin;
    if (u < -margin || w < -margin || uw > upper) return 0;
    precise real3 outward = cross(e1, e2);
    precise real along = dot(d, outward);
    precise real th = along != real(0) ? dot(p0 - o, outward) / along : dot(e2, qv) * inv;
    t = th;
    side = int(along > real(0));
    u_out = u;
    w_out = w;
    outward_out = outward;
    return th >= lo && th <= hi ? 1 : 2;
}

// The shading normal of triangle k at barycentrics (u, w): its vertex normals blended, else the
// geometric one.
vec3 mesh_normal(int k, real u, real w, real3 outward) {
    precise real3 blend = (real(1) - u - w) * mesh_vertex(k, 3) + u * mesh_vertex(k, 4) +
                          w * mesh_vertex(k, 5);
    precise real len = sqrt(dot(blend, blend));
    precise real area2 = sqrt(dot(outward, outward));
    return len > MESH_MIN_NORMAL ? vec3(blend / len)
           : area2 > real(0)    ? vec3(outward / area2)
                                : vec3(0.0f);
}

// The ray o + t d (cells) against the triangles of dual cell c over [lo, hi]: the nearest hit's
// t, its normal and side.
bool mesh_cell_hit(ivec3 c, real3 o, real3 d, real lo, real hi, inout real t, inout vec3 normal,
                   inout int inside) {
    int at = MESH_CELLS(c);
    int first = floatBitsToInt(volume_values[at]), count = floatBitsToInt(volume_values[at + 1]);
    bool found = false;
    for (int k = first; k < first + count; ++k) {
        LOOP_TICK;
        real th, u, w;
        real3 outward;
        int side;
        if (mesh_triangle(k, o, d, lo, hi, th, side, u, w, outward) != 1 ||
            (found && !(th < t)))
            continue;
        found = true;
        t = th;
        inside = side;
        normal = mesh_normal(k, u, w, outward);
    }
    return found;
}

// The world ray in cells, in real: the triangles are tested in it.
void mesh_ray_cells(real3 origin, real3 direction, out real3 od, out real3 dd) {
    precise real3 o = (origin - real3(VOLUME_ORIGIN_X, VOLUME_ORIGIN_Y, VOLUME_ORIGIN_Z)) /
                      real(CELL_SIZE);
    precise real3 d = direction / real(CELL_SIZE);
    od = o;
    dd = d;
}

// The first triangle hit of the ray over [t_min, t_max]: o + t d in cells (float, for the walk),
// origin and direction the world ray (the triangles are tested in real). t clamped to the range.
bool mesh_walk(real3 origin, real3 direction, vec3 o, vec3 d, float t_min, float t_max,
               out float t, out vec3 normal, out int inside) {
    real3 od, dd;
    mesh_ray_cells(origin, direction, od, dd);
    float of[3] = float[3](o.x, o.y, o.z), df[3] = float[3](d.x, d.y, d.z);
    Lattice grid = Lattice(int[3](0, 0, 0), 1, int[3](-1, -1, -1), int[3](NX, NY, NZ));
    float seg_in = t_min, seg_out = t_max;
    if (!clip_lattice(grid, of, df, seg_in, seg_out)) return false;
    // A triangle on a face shared by two cells may be hit just outside its cell's range.
    precise real slack = MESH_SLACK / real(length3(d));
    bool found = false;
    real th = real(0);
    Walk walk;
    for (walk_init(walk, grid, of, df, seg_in, seg_out); walk.done == 0 && !found;
         walk_advance(walk)) {
        LOOP_TICK;
        ivec3 c = ivec3(walk.cell[0], walk.cell[1], walk.cell[2]);
        precise real lo = cl_fmax(real(t_min), real(walk.t_in) - slack);
        precise real hi = cl_fmin(real(t_max), real(walk.t_out) + slack);
        found = mesh_cell_hit(c, od, dd, lo, hi, th, normal, inside);
        if (!found) continue;
        // A nearer triangle of the next cells may still lie within the slack.
        Walk next = walk;
        for (int n = 0; n < 2; ++n) {
            LOOP_TICK;
            walk_advance(next);
            if (next.done != 0) break;
            ivec3 cn = ivec3(next.cell[0], next.cell[1], next.cell[2]);
            real tn = real(0);  // set (and read) only on a hit, as the CL's
            vec3 nn = vec3(0.0f);
            int side = 0;
            precise real next_lo = cl_fmax(real(t_min), real(next.t_in) - slack);
            if (mesh_cell_hit(cn, od, dd, next_lo, th, tn, nn, side) && tn < th) {
                th = tn;
                normal = nn;
                inside = side;
            }
        }
    }
    if (!found) return false;
    t = float(clamp(th, real(t_min), real(t_max)));
    return true;
}

// First hits. With RASTER_FIRST_HITS (one sample per pixel, the host's choice) the raster
// pipeline has drawn the mesh (raster/first_hits.vert, .frag): per pixel the index of the
// nearest triangle that covers its centre, -1 for none, bottom row first. The frame entry sets
// camera_triangle from it before tracing the pixel's camera ray (level 1):
// - MESH_NONE where neither the pixel nor its 8 neighbours show a triangle: the camera ray
//   meets no triangle (coverage at the pixel centre is the ray's test; the neighbours take up
//   the rounding of the projection at the mesh's silhouette);
// - the drawn triangle, re-intersected exactly as the walk does (mesh_triangle);
// - MESH_WALK elsewhere, and wherever that triangle's exact test fails (the ray passes through
//   an edge the raster gave to its neighbour): the walk over dual cells decides.
#define MESH_WALK (-2)
#define MESH_NONE (-1)
int camera_triangle = MESH_WALK;

#if RASTER_FIRST_HITS
layout(std430, binding = 18) readonly buffer RasterBuffer {
    int raster_ids[];
};

int raster_camera_triangle(int px, int py) {
    int row = HEIGHT - 1 - py;
    int drawn = raster_ids[px + WIDTH * row];
    if (drawn >= 0) return drawn;
    for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
            int x = px + dx, y = row + dy;
            if (x < 0 || y < 0 || x >= WIDTH || y >= HEIGHT) continue;
            if (raster_ids[x + WIDTH * y] >= 0) return MESH_WALK;
        }
    }
    return MESH_NONE;
}
#endif

// The mesh's first hit of the world ray over [t_min, t_max]: the camera ray's from the raster
// pipeline's triangle where there is one (above), every other ray's by the walk.
bool mesh_hit(real3 origin, real3 direction, vec3 o, vec3 d, float t_min, float t_max, int level,
              out float t, out vec3 normal, out int inside) {
    if (level == 1 && camera_triangle != MESH_WALK) {
        if (camera_triangle == MESH_NONE) return false;
        real3 od, dd;
        mesh_ray_cells(origin, direction, od, dd);
        real th, u, w;
        real3 outward;
        int side;
        int met = mesh_triangle(camera_triangle, od, dd, real(t_min), real(t_max), th, side, u,
                                w, outward);
        // Met beyond t_max: the nearest triangle lies behind the opaque scene.
        if (met == 2) return false;
        if (met == 1) {
            t = float(clamp(th, real(t_min), real(t_max)));
            inside = side;
            normal = mesh_normal(camera_triangle, u, w, outward);
            return true;
        }
    }
    return mesh_walk(origin, direction, o, d, t_min, t_max, t, normal, inside);
}
#endif
