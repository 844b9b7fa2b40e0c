// GLSL translation of gpu/cl/kernels/trace/floor_boxes.cl: the opaque scene, analytic, the floor
// plane, the boxes, and the liquid's bounding box. Reference counterparts:
// reference/render/embree_scene.h (the same geometry as Embree's, and a floor or box hit's t
// recomputed in real, as the reference recomputes it in double), reference/render/tracer.h
// ("Floor": the plane beyond the board).
//
// Differs from floor_boxes.cl: the boxes are the global SSBO below; the hit is an inout
// parameter; ray_box_range's loop over the axes is a function per axis (box_axis).

// The boxes: 9 floats each, min (x, y, z), max (x, y, z), colour (r, g, b).
layout(std430, binding = 2) readonly buffer BoxesBuffer {
    float boxes[];
};

// Axis a of ray_box_range (the CL's loop body): narrows [t0, t1] to the slab; false when the
// ray misses the slab or the range is empty. Called once per axis with a literal, so every
// array index is a constant (dda.glsl's clip_axis says why).
bool box_axis(int a, float of[3], float df[3], float lf[3], float hf[3], inout float t0,
              inout float t1) {
    LOOP_TICK;
    if (df[a] == 0.0f) return !(of[a] < lf[a] || of[a] > hf[a]);
    precise float ta = (lf[a] - of[a]) / df[a], tb = (hf[a] - of[a]) / df[a];
    if (ta > tb) {
        float s = ta;
        ta = tb;
        tb = s;
    }
    t0 = cl_fmax(t0, ta);
    t1 = cl_fmin(t1, tb);
    return !(t0 > t1);
}

// Narrows [t0, t1] to where the ray o + t d is in the closed box [lo, hi] (slabs; a zero
// component keeps the ray in or out of its slab); false as soon as the range is empty.
bool ray_box_range(vec3 o, vec3 d, vec3 lo, vec3 hi, inout float t0, inout float t1) {
    float of[3] = float[3](o.x, o.y, o.z), df[3] = float[3](d.x, d.y, d.z);
    float lf[3] = float[3](lo.x, lo.y, lo.z), hf[3] = float[3](hi.x, hi.y, hi.z);
    // The axes in order; && stops at the first that fails, as the CL loop's return does.
    return box_axis(0, of, df, lf, hf, t0, t1) && box_axis(1, of, df, lf, hf, t0, t1) &&
           box_axis(2, of, df, lf, hf, t0, t1);
}

// Whether the ray o + t d meets the closed box [lo, hi] for some t in [t_min, t_max].
bool ray_meets_box(vec3 o, vec3 d, vec3 lo, vec3 hi, float t_min, float t_max) {
    float t0 = t_min, t1 = t_max;
    return ray_box_range(o, d, lo, hi, t0, t1);
}

#if WITH_LIQUID
// Whether the ray meets the liquid's box over [t_min, t_max] (the reference's user geometry
// bounds, rounded outward).
bool meets_liquid_box(real3 origin, real3 direction, float t_min, float t_max) {
    vec3 lo = vec3(VOLUME_ORIGIN_X, VOLUME_ORIGIN_Y, VOLUME_ORIGIN_Z);
    precise vec3 hi = lo + CELL_SIZE * vec3(NX, NY, NZ);
    precise float pad = 1e-5f * CELL_SIZE;
    precise vec3 lo_padded = lo - pad, hi_padded = hi + pad;
    return ray_meets_box(vec3(origin), vec3(direction), lo_padded, hi_padded, t_min, t_max);
}
#endif

// Whether a floor point lies on the board, [FLOOR_X0, FLOOR_X1] x [FLOOR_Z0, FLOOR_Z1] (the
// reference's floor quad): the photon map covers it alone.
bool on_board(real3 p) {
    return p.x >= FLOOR_X0 && p.x <= FLOOR_X1 && p.z >= FLOOR_Z0 && p.z <= FLOOR_Z1;
}

// The nearest of floor and boxes over [t_min, t_max]: their geometric normals face the ray. The
// floor is the whole plane y = FLOOR_Y (tracer.h, "Floor"): the board on its extent, the outside
// colour beyond (shading.glsl).
void intersect_opaque(real3 o, real3 d, float t_min, float t_max, out Hit hit) {
    hit.kind = HIT_NONE;
    hit.t = t_max;
    hit.box = -1;
    hit.inside = 0;
    if (d.y != real(0)) {
        precise real t = (real(FLOOR_Y) - o.y) / d.y;
        if (t >= t_min && t <= hit.t) {
            precise real3 p = o + t * d;
            hit.kind = HIT_FLOOR;
            hit.t = float(t);
            hit.position = real3(p.x, FLOOR_Y, p.z);
            hit.normal = vec3(0.0f, d.y > 0.0f ? -1.0f : 1.0f, 0.0f);
        }
    }
    real of[3] = real[3](o.x, o.y, o.z), df[3] = real[3](d.x, d.y, d.z);
    for (int b = 0; b < BOX_COUNT; ++b) {
        LOOP_TICK;
        int box = 9 * b;
        real t_enter = real(-INF_F), t_exit = real(INF_F);
        int axis_enter = -1, axis_exit = -1;
        bool miss = false;
        for (int a = 0; a < 3; ++a) {
            LOOP_TICK;
            real lo = real(boxes[box + a]), hi = real(boxes[box + 3 + a]);
            if (df[a] == real(0)) {
                if (of[a] < lo || of[a] > hi) miss = true;
                continue;
            }
            precise real ta = (lo - of[a]) / df[a], tb = (hi - of[a]) / df[a];
            if (ta > tb) {
                real s = ta;
                ta = tb;
                tb = s;
            }
            if (ta > t_enter) {
                t_enter = ta;
                axis_enter = a;
            }
            if (tb < t_exit) {
                t_exit = tb;
                axis_exit = a;
            }
        }
        if (miss || !(t_enter <= t_exit)) continue;
        real t;
        int axis;
        if (t_enter >= t_min && axis_enter >= 0) {
            t = t_enter;
            axis = axis_enter;
        } else if (t_exit >= t_min && axis_exit >= 0) {
            t = t_exit;  // from inside the box: its far face
            axis = axis_exit;
        } else {
            continue;
        }
        if (!(t <= hit.t) || (hit.kind != HIT_NONE && float(t) == hit.t)) continue;
        float plane = (df[axis] > 0.0f) == (t == t_enter) ? boxes[box + axis] : boxes[box + 3 + axis];
        precise real3 p = o + t * d;
        vec3 n = vec3(0.0f);
        if (axis == 0) {
            p.x = plane;
            n.x = df[0] > 0.0f ? -1.0f : 1.0f;
        } else if (axis == 1) {
            p.y = plane;
            n.y = df[1] > 0.0f ? -1.0f : 1.0f;
        } else {
            p.z = plane;
            n.z = df[2] > 0.0f ? -1.0f : 1.0f;
        }
        hit.kind = HIT_BOX;
        hit.t = float(t);
        hit.position = p;
        hit.normal = n;
        hit.box = b;
    }
}
