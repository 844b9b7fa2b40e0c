// The liquid's surface by the chosen method: its normals, the cast method, the exact method's walk
// and root, and the dispatch. Reference counterparts: reference/render/surface_methods.h (the
// methods), reference/render/normals.h, reference/render/volume_cast.h,
// reference/render/liquid_intersector.h (the exact method's walk and its events).

#if WITH_LIQUID
float3 to_cells(real3 world) {
    return convert_float3((world - (real3)(VOLUME_ORIGIN_X, VOLUME_ORIGIN_Y, VOLUME_ORIGIN_Z)) /
                          (real)CELL_SIZE);
}

bool liquid_contains(__global const float* v, real3 world) {
    return sample_volume(v, to_cells(world)) >= ISO;
}

// normals.h: the gradient of the interpolant (NORMALS_SMOOTH: of the central differences).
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

#if !METHOD_CAST && !METHOD_MESH
// The exact method (liquid_intersector.h): the min/max blocks, then the dual cells of a block
// that may hold the iso value, each cell's cubic along the ray and its first root. Tells the sink
// each dual cell and the root. *t the root, *inside the side at t_min, *normal the outward
// gradient (0 where it vanishes).
bool trace_cells(__global const float* v, __global const float2* ranges, float3 o, float3 d,
                 float t_min, float t_max, float* t_out, float3* normal, int* inside, Events* sink,
                 int level) {
    const float of[3] = {o.x, o.y, o.z}, df[3] = {d.x, d.y, d.z};
    const Lattice grid = {{0, 0, 0}, 1, {-1, -1, -1}, {NX, NY, NZ}};
    const Lattice blocks = {{-1, -1, -1}, BLOCK, {0, 0, 0}, {BX, BY, BZ}};
    float seg_in = t_min, seg_out = t_max;
    if (!clip_lattice(&grid, of, df, &seg_in, &seg_out)) return false;
    const float tolerance = ROOT_TOLERANCE / length3(d);
    bool found = false;
    float t;
    int3 found_cell = (int3)(0);
    // One walk over the whole grid goes on through a run of entered blocks (block planes are
    // dual-cell planes, so it leaves a block at the block walk's t); it restarts only at the
    // first entered block after a skipped one (dda.h).
    Walk block, walk;
    bool restart = true;
    for (walk_init(&block, &blocks, of, df, seg_in, seg_out); !block.done && !found;
         walk_advance(&block)) {
        const int b = block.cell.x + BX * (block.cell.y + BY * block.cell.z);
        const float2 range = ranges[b];
        if (!(range.x <= ISO && ISO <= range.y)) {
            restart = true;
            continue;
        }
        if (restart) {
            walk_init(&walk, &grid, of, df, block.t_in, seg_out);
            restart = false;
        }
        for (; !walk.done && walk.t_in < block.t_out; walk_advance(&walk)) {
            const int3 c = walk.cell.xyz;
            // A ray log records every cell; otherwise one bit tells what the corners would.
            if (!events_enabled(sink) && !may_hold_iso(ranges, c)) continue;
            float corners[8];
            dual_corners(v, c, corners);
            const bool candidate = corners_hold_iso(corners);
            on_dual_cell(sink, level, c, walk.t_in, walk.t_out, corners, candidate);
            if (!candidate) continue;
            const float3 entry_local = (o + walk.t_in * d) - dual_origin(c);
            float f[4];
            ray_cubic(corners, entry_local, d, f);
            float scale = 0.0f;
            for (int n = 0; n < 8; ++n) scale = fmax(scale, fabs(corners[n] - ISO));
            float s;
            const float s_end = walk.t_out - walk.t_in;
            if (clear_of_zero(f, s_end, scale)) continue;  // most candidates: no root
            const int kind = first_root(f, s_end, tolerance, scale, &s);
            if (kind == ROOT_NONE) continue;
            t = walk.t_in + fmin(s, s_end);
            found = true;
            found_cell = c;
            on_root(sink, level, c, t, kind);
            break;
        }
    }
    if (!found) return false;
    *t_out = t;
    *inside = sample_volume(v, o + t_min * d) >= ISO;
    const float3 g = gradient_at(v, found_cell, o + t * d);
    const float len = length3(g);
    *normal = len > 0.0f ? -g / len : (float3)(0.0f);
    return true;
}
#endif

// The first hit of the world ray over [t_min, t_max] with the liquid, by the chosen method. The
// normal is the outward one (against the ray on entry where it vanishes).
bool intersect_liquid(__global const float* v, __global const float2* ranges, real3 origin,
                      real3 direction, float t_min, float t_max, Hit* hit, Events* sink,
                      int level) {
    const float3 o = to_cells(origin);
    const float3 d = convert_float3(direction / (real)CELL_SIZE);
    float t;
    float3 normal;
    int inside;
#if METHOD_CAST
    if (!cast_cells(v, o, d, t_min, t_max, &t, &normal, &inside)) return false;
    t = clamp(t, t_min, t_max);
#elif METHOD_MESH
    if (!mesh_walk(v, origin, direction, o, d, t_min, t_max, &t, &normal, &inside)) return false;
#else
    if (!trace_cells(v, ranges, o, d, t_min, t_max, &t, &normal, &inside, sink, level))
        return false;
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
