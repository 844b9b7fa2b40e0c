// GLSL translation of gpu/cl/kernels/trace/surface_methods.cl: the liquid's surface by the chosen
// method, its normals, the cast method, the exact method's walk and root, and the dispatch.
// Reference counterparts: reference/render/surface_methods.h (the methods),
// reference/render/normals.h, reference/render/volume_cast.h,
// reference/render/liquid_intersector.h (the exact method's walk and its events).
//
// Differs from surface_methods.cl: the volume and the min/max blocks are the global SSBOs;
// results and the sink through inout parameters; fmin/fmax/isfinite are base.glsl's cl_* forms.
// The exact walk is loops nested by stage (trace_cells says why); with them the candidate bits
// (volume.glsl's may_hold_iso) pay on llvmpipe as they do on PoCL. In one loop with the cubic and
// the root they had made the frame slower (drop_splash 64^3 step 700 at 256 x 256: 603-786
// against 569-597 ms without; again after dda.glsl's per-axis calls, 438-528 against 413-424 ms).

#if WITH_LIQUID
vec3 to_cells(real3 world) {
    precise real3 cells =
        (world - real3(VOLUME_ORIGIN_X, VOLUME_ORIGIN_Y, VOLUME_ORIGIN_Z)) / real(CELL_SIZE);
    return vec3(cells);
}

bool liquid_contains(real3 world) {
    return sample_volume(to_cells(world)) >= ISO;
}

// normals.h: the gradient of the interpolant (NORMALS_SMOOTH: of the central differences).
vec3 gradient_at(ivec3 cell, vec3 p) {
    float c[8];
    dual_corners(cell, c);
    precise vec3 l = p - dual_origin(cell);
#if NORMALS_SMOOTH
    precise float gx[8], gy[8], gz[8];
    // The CL's loop over the 8 corners, unrolled (a constant index each: dda.glsl's clip_axis
    // says why), with its LOOP_TICKs.
#define CORNER_GRADIENT(n)                                                                  \
    {                                                                                       \
        int i = cell.x + ((n)&1), j = cell.y + (((n) >> 1) & 1), k = cell.z + (((n) >> 2) & 1); \
        gx[n] = 0.5f * (cell_value(i + 1, j, k) - cell_value(i - 1, j, k));                 \
        gy[n] = 0.5f * (cell_value(i, j + 1, k) - cell_value(i, j - 1, k));                 \
        gz[n] = 0.5f * (cell_value(i, j, k + 1) - cell_value(i, j, k - 1));                 \
    }
    LOOP_TICKS(8);
    CORNER_GRADIENT(0)
    CORNER_GRADIENT(1)
    CORNER_GRADIENT(2)
    CORNER_GRADIENT(3)
    CORNER_GRADIENT(4)
    CORNER_GRADIENT(5)
    CORNER_GRADIENT(6)
    CORNER_GRADIENT(7)
    return vec3(trilinear8(gx, l), trilinear8(gy, l), trilinear8(gz, l));
#else
    float x = l.x, y = l.y, z = l.z;
    precise float dx = (1.0f - y) * (1.0f - z) * (c[1] - c[0]) + y * (1.0f - z) * (c[3] - c[2]) +
                       (1.0f - y) * z * (c[5] - c[4]) + y * z * (c[7] - c[6]);
    precise float dy = (1.0f - x) * (1.0f - z) * (c[2] - c[0]) + x * (1.0f - z) * (c[3] - c[1]) +
                       (1.0f - x) * z * (c[6] - c[4]) + x * z * (c[7] - c[5]);
    precise float dz = (1.0f - x) * (1.0f - y) * (c[4] - c[0]) + x * (1.0f - y) * (c[5] - c[1]) +
                       (1.0f - x) * y * (c[6] - c[2]) + x * y * (c[7] - c[3]);
    return vec3(dx, dy, dz);
#endif
}

#if METHOD_CAST
// volume_cast.h: samples every CAST_STEP cells from the dual grid's entry to its exit, the first
// sign change bracketed, CAST_BISECTION bisections, then one secant step; central-difference
// normals of half a cell.
bool cast_cells(vec3 o, vec3 d, float t_min, float t_max, out float t, out vec3 normal,
                out int inside_out) {
    Lattice grid = Lattice(int[3](0, 0, 0), 1, int[3](-1, -1, -1), int[3](NX, NY, NZ));
    float of[3] = float[3](o.x, o.y, o.z), df[3] = float[3](d.x, d.y, d.z);
    float t_in = t_min, t_out = t_max;
    if (!clip_lattice(grid, of, df, t_in, t_out)) return false;
    precise float dt = float(CAST_STEP) / length3(d);
    precise float span = t_out - t_in;
    precise float steps_real = ceil(span / dt);
    int steps = max(1, int(steps_real));
    precise float t_a = t_in;
    precise vec3 p_a = o + t_a * d;
    precise float v_a = sample_volume(p_a) - ISO;
    bool inside = v_a >= 0.0f;
    inside_out = int(inside);
    // The march finds the first bracket and stops; the bisection and the normal follow it once,
    // outside the loop: inside, llvmpipe would run them (masked) at every step, and the
    // bisection loop's empty pass at every step would count against the vector's loop limit
    // (base.glsl), which the cast's quarter-cell steps at 128^3 reached.
    precise float t_b = t_in, v_b = v_a;
    bool found = false;
    for (int k = 1; k <= steps; ++k) {
        LOOP_TICK;
        t_b = k >= steps ? t_out : t_in + float(k) * dt;
        precise vec3 p_b = o + t_b * d;
        v_b = sample_volume(p_b) - ISO;
        if ((v_b >= 0.0f) != inside) {
            found = true;
            break;
        }
        t_a = t_b;
        v_a = v_b;
    }
    if (!found) return false;
    precise float lo = t_a, hi = t_b;
    for (int n = 0; n < CAST_BISECTION; ++n) {
        LOOP_TICK;
        precise float mid = lo + (hi - lo) / 2.0f;
        if (!(mid > lo && mid < hi)) break;
        precise vec3 p_mid = o + mid * d;
        precise float v_mid = sample_volume(p_mid) - ISO;
        if ((v_mid >= 0.0f) == inside) {
            lo = mid;
            v_a = v_mid;
        } else {
            hi = mid;
            v_b = v_mid;
        }
    }
    precise float weight = clamp(v_a / (v_a - v_b), 0.0f, 1.0f);
    precise float t_root = clamp(lo + (hi - lo) * weight, lo, hi);
    t = t_root;
    precise vec3 p = o + t_root * d;
    float h = 0.5f;
    precise vec3 px = p + vec3(h, 0, 0), mx = p - vec3(h, 0, 0);
    precise vec3 py = p + vec3(0, h, 0), my = p - vec3(0, h, 0);
    precise vec3 pz = p + vec3(0, 0, h), mz = p - vec3(0, 0, h);
    precise vec3 g = vec3(sample_volume(px) - sample_volume(mx),
                          sample_volume(py) - sample_volume(my),
                          sample_volume(pz) - sample_volume(mz)) /
                     (2.0f * h);
    float len = length3(g);
    normal = len > 0.0f && cl_isfinite(len) ? -g / len : vec3(0.0f);
    return true;
}
#endif

#if !METHOD_CAST && !METHOD_MESH
// The exact method (liquid_intersector.h): the min/max blocks, then the dual cells of a block
// that may hold the iso value, each cell's cubic along the ray and its first root. Tells the sink
// each dual cell and the root. t_root the root, inside the side at t_min, normal the outward
// gradient (0 where it vanishes).
bool trace_cells(vec3 o, vec3 d, float t_min, float t_max, out float t_root,
                 out vec3 normal, out int inside, inout Events sink, int level) {
    float of[3] = float[3](o.x, o.y, o.z), df[3] = float[3](d.x, d.y, d.z);
    Lattice grid = Lattice(int[3](0, 0, 0), 1, int[3](-1, -1, -1), int[3](NX, NY, NZ));
    Lattice blocks = Lattice(int[3](-1, -1, -1), BLOCK, int[3](0, 0, 0), int[3](BX, BY, BZ));
    float seg_in = t_min, seg_out = t_max;
    if (!clip_lattice(grid, of, df, seg_in, seg_out)) return false;
    precise float tolerance = ROOT_TOLERANCE / length3(d);
    bool found = false;
    precise float t;
    ivec3 found_cell = ivec3(0);
    // One walk over the whole grid goes on through a run of entered blocks (block planes are
    // dual-cell planes, so it leaves a block at the block walk's t); it restarts only at the
    // first entered block after a skipped one (dda.h).
    Walk block, walk;
    bool restart = true;
    // The recording walk tells the sink every cell with its corners; the others read one
    // candidate bit a cell (a constant per entry point: the compiler keeps one branch).
    bool recording = events_enabled(sink);
    // The blocks the iso value cannot be in are skipped by a loop of their own, so the cell
    // walk below (its restart included) runs once for each block that is entered, not for
    // every block the ray crosses (llvmpipe: the cell walk's comment).
    walk_init(block, blocks, of, df, seg_in, seg_out);
    while (block.done == 0 && !found) {
        LOOP_TICK;
        for (; block.done == 0; walk_advance(block)) {
            LOOP_TICK;
            vec2 range = RANGE_AT(block.cell[0], block.cell[1], block.cell[2]);
            if (range.x <= ISO && ISO <= range.y) break;
            restart = true;
        }
        if (block.done != 0) break;
        if (restart) {
            walk_init(walk, grid, of, df, block.t_in, seg_out);
            restart = false;
        }
        // Loops inside loops: llvmpipe (Mesa 22.3) runs the body of an `if`, and what follows a
        // `continue`, for every SIMD vector of invocations, masked, whether or not any lane
        // takes it; a loop's body runs at least once, and again only while a lane goes on. So
        // the innermost loop only steps over the cells until every lane has found a candidate
        // (its bit set) or left the block; the one around it takes each candidate's cubic and
        // goes on past those that clear_of_zero rules out (most); the outer one finds the
        // first root of a candidate that may hold one. Each stage then runs as often as the
        // lanes need it, not at every cell.
        while (walk_in_block(walk, block)) {
            LOOP_TICK;
            ivec3 c;
            float corners[8];
            float f[4];
            precise float scale, s_end;
            bool needs_root = false;
            while (walk_in_block(walk, block)) {
                LOOP_TICK;
                bool candidate = false;
                for (; walk_in_block(walk, block); walk_advance(walk)) {
                    LOOP_TICK;
                    c = ivec3(walk.cell[0], walk.cell[1], walk.cell[2]);
                    if (recording) {
                        dual_corners(c, corners);
                        candidate = corners_hold_iso(corners);
                        on_dual_cell(sink, level, c, walk.t_in, walk.t_out, corners, candidate);
                    } else {
                        candidate = may_hold_iso(c);
                    }
                    if (candidate) break;
                }
                if (!candidate) break;
                if (!recording) dual_corners(c, corners);
                precise vec3 entry_local = (o + walk.t_in * d) - dual_origin(c);
                ray_cubic(corners, entry_local, d, f);
                scale = 0.0f;
#define CORNER_SCALE(n) scale = cl_fmax(scale, abs(corners[n] - ISO))
                CORNER_SCALE(0);
                CORNER_SCALE(1);
                CORNER_SCALE(2);
                CORNER_SCALE(3);
                CORNER_SCALE(4);
                CORNER_SCALE(5);
                CORNER_SCALE(6);
                CORNER_SCALE(7);
                s_end = walk.t_out - walk.t_in;
                if (!clear_of_zero(f, s_end, scale)) {
                    needs_root = true;
                    break;
                }
                walk_advance(walk);  // most candidates: no root
            }
            if (!needs_root) break;
            float s;
            int kind = first_root(f, s_end, tolerance, scale, s);
            if (kind != ROOT_NONE) {
                t = walk.t_in + cl_fmin(s, s_end);
                found = true;
                found_cell = c;
                on_root(sink, level, c, t, kind);
                break;
            }
            walk_advance(walk);
        }
        walk_advance(block);
    }
    if (!found) return false;
    t_root = t;
    precise vec3 start = o + t_min * d;
    inside = int(sample_volume(start) >= ISO);
    precise vec3 at = o + t * d;
    vec3 g = gradient_at(found_cell, at);
    float len = length3(g);
    normal = len > 0.0f ? -g / len : vec3(0.0f);
    return true;
}
#endif

// The first hit of the world ray over [t_min, t_max] with the liquid, by the chosen method. The
// normal is the outward one (against the ray on entry where it vanishes).
bool intersect_liquid(real3 origin, real3 direction, float t_min, float t_max, out Hit hit,
                      inout Events sink, int level) {
    vec3 o = to_cells(origin);
    precise real3 d_cells = direction / real(CELL_SIZE);
    vec3 d = vec3(d_cells);
    float t;
    vec3 normal;
    int inside;
#if METHOD_CAST
    if (!cast_cells(o, d, t_min, t_max, t, normal, inside)) return false;
    t = clamp(t, t_min, t_max);
#elif METHOD_MESH
    if (!mesh_hit(origin, direction, o, d, t_min, t_max, level, t, normal, inside)) return false;
#else
    if (!trace_cells(o, d, t_min, t_max, t, normal, inside, sink, level)) return false;
#endif
    if (!(t >= t_min && t <= t_max)) return false;
    if (!(dot3(normal, normal) > 0.0f)) {
        vec3 along = normalize3(vec3(direction));
        normal = inside != 0 ? along : -along;
    }
    hit.kind = HIT_LIQUID;
    hit.t = t;
    precise real3 position = origin + real(t) * direction;
    hit.position = position;
    hit.normal = normal;
    hit.inside = inside;
    hit.box = -1;
    return true;
}
#endif
