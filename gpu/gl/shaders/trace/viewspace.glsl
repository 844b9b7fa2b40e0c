// The view-space method (the paper's 2.5D baseline, `--method viewspace`, GL only): no
// reference counterpart, so it is measured against `trace`, never gated against it.
//
// Two passes, one invocation per pixel, one ray through each pixel's centre:
// 1. viewspace_layers.comp: the surface's two layers as the camera sees them, the front face
//    (the first liquid hit along the pixel's ray) and the back face (the last one: the first hit
//    of the reversed ray from where the ray leaves the liquid's box), each as its distance from
//    the eye and its outward normal. Both come from the exact surface (the trace method's walk
//    and root), so the method's error is the 2.5D approximation's alone.
// 2. viewspace_frame.comp: at the front face, exact Fresnel; the reflected ray sees the opaque
//    scene and the sky only; the refracted ray is marched in screen space, a point at a time,
//    until it lies behind the back layer of the pixel it projects to, the crossing refined by
//    bisection; there it refracts out with the back layer's normal and sees the opaque scene and
//    the sky. Absorption over the path in between. A floor or box met before the crossing is
//    seen through the liquid.
// What it cannot see, by construction: every interface but these two (a drop in front of the
// pool is one thick body from its front to the pool's floor), reflections inside the liquid
// (the exit's reflected share is dropped; total internal reflection leaves along the reflected
// direction as if it were the exit), the liquid in reflections and in what the exit ray sees,
// and refracted rays that leave the screen (they go on unbent from the screen's edge).
//
// Layers buffer (binding 17): per pixel, x fastest, 8 floats: front t, front normal (x, y, z),
// back t, back normal (x, y, z); t < 0 where the pixel's ray meets no liquid before the opaque
// scene (then both are < 0); a back normal of 0 where the back layer is the opaque scene (the
// liquid reaches the floor or a box there).

#if METHOD_VIEWSPACE && WITH_LIQUID
layout(std430, binding = 17) buffer ViewspaceLayersBuffer {
    float vs_layers[];
};

#define VS_LAYER_FLOATS 8

// The range of t over which the ray o + t d lies in the liquid's box (padded by 1e-4 cells),
// clipped to [t_min, t_max]; false where it is empty or a single point.
bool liquid_box_range(real3 o, vec3 d, float t_min, float t_max, out float t0, out float t1) {
    vec3 lo = vec3(VOLUME_ORIGIN_X, VOLUME_ORIGIN_Y, VOLUME_ORIGIN_Z);
    precise vec3 hi = lo + CELL_SIZE * vec3(NX, NY, NZ);
    precise float pad = 1e-4f * CELL_SIZE;
    precise vec3 lo_padded = lo - pad, hi_padded = hi + pad;
    t0 = t_min;
    t1 = t_max;
    return ray_box_range(vec3(o), d, lo_padded, hi_padded, t0, t1) && t0 < t1;
}

// Where a world point lies in the image: its pixel, and false off the screen or behind the eye
// (the inverse of camera_direction for the camera's orthonormal basis).
bool project_to_pixel(real3 p, out int px, out int py) {
    vec3 v = vec3(p - real3(CAM_PX, CAM_PY, CAM_PZ));
    float z = dot3(v, vec3(CAM_FX, CAM_FY, CAM_FZ));
    if (!(z > 0.0f)) return false;
    precise float ndc_x = dot3(v, vec3(CAM_RX, CAM_RY, CAM_RZ)) / (z * CAM_TAN_W);
    precise float ndc_y = dot3(v, vec3(CAM_UX, CAM_UY, CAM_UZ)) / (z * CAM_TAN_H);
    precise float x = (ndc_x + 1.0f) * (0.5f * float(WIDTH));
    precise float y = (1.0f - ndc_y) * (0.5f * float(HEIGHT));
    if (!(x >= 0.0f && y >= 0.0f && x < float(WIDTH) && y < float(HEIGHT))) return false;
    px = int(x);
    py = int(y);
    return true;
}

// The lit radiance of a floor or box hit (as trace_ray shades one), at recursion level `level`.
vec3 opaque_radiance(Hit hit, inout Counts rays, int level) {
    Events none = NO_EVENTS;
    vec3 color;
    if (hit.kind == HIT_FLOOR) {
        color = board_color(hit.position.x, hit.position.z);
    } else {
        int box = 9 * hit.box + 6;  // the box's colour (floor_boxes.glsl's layout)
        color = vec3(boxes[box], boxes[box + 1], boxes[box + 2]);
    }
    return shade(hit, color, rays.shadow, none, level);
}

// The radiance along a ray that sees the opaque scene and the sky only.
vec3 dry_radiance(real3 o, vec3 d, inout Counts rays) {
    Hit hit;
    intersect_opaque(o, real3(d), 0.0f, INF_F, hit);
    ++rays.secondary;
    if (hit.kind == HIT_NONE) return sky(d);
    return opaque_radiance(hit, rays, 2);
}

// Beer-Lambert over a distance in the liquid.
vec3 absorbed_over(float distance) {
    precise vec3 absorb = vec3(1.0f);
#if WITH_ABSORPTION
    if (ABSORPTION_R > 0) absorb.x = exp(-ABSORPTION_R * distance);
    if (ABSORPTION_G > 0) absorb.y = exp(-ABSORPTION_G * distance);
    if (ABSORPTION_B > 0) absorb.z = exp(-ABSORPTION_B * distance);
#endif
    return absorb;
}

// 1 where o + s d lies behind the back layer of the pixel it projects to (or in a pixel with no
// liquid), 0 in front of it, -1 off the screen. `normal`: that pixel's back normal, if it has one.
int behind_back_layer(real3 o, vec3 d, float s, inout vec3 normal) {
    precise real3 p = o + real(s) * real3(d);
    int px, py;
    if (!project_to_pixel(p, px, py)) return -1;
    int at = VS_LAYER_FLOATS * (px + WIDTH * py);
    float back = vs_layers[at + 4];
    if (back < 0.0f) return 1;
    normal = vec3(vs_layers[at + 5], vs_layers[at + 6], vs_layers[at + 7]);
    precise real3 v = p - real3(CAM_PX, CAM_PY, CAM_PZ);
    real distance = sqrt(dot(v, v));
    return distance >= real(back) ? 1 : 0;
}

// The screen-space march of the refracted ray o + s d over (0, s_stop]: the first s where it
// lies behind the back layer, refined by VS_BISECTION halvings, and the normal there. False
// where it reaches s_stop in front of the layer or leaves the screen (s_exit: where it stopped).
bool march_to_back_layer(real3 o, vec3 d, float s_stop, out float s_exit, out vec3 normal) {
    normal = vec3(0.0f);
    float lo = 0.0f;
    s_exit = s_stop;
    int steps = int(ceil(s_stop / VS_STEP));
    for (int i = 1; i <= steps; ++i) {
        LOOP_TICK;
        float s = min(float(i) * VS_STEP, s_stop);
        vec3 n = normal;
        int state = behind_back_layer(o, d, s, n);
        if (state < 0) {
            s_exit = lo;
            return false;
        }
        if (state == 0) {
            lo = s;
            normal = n;
            continue;
        }
        float hi = s;
        vec3 n_hi = n;
        for (int b = 0; b < VS_BISECTION; ++b) {
            LOOP_TICK;
            float mid = 0.5f * (lo + hi);
            vec3 m = n_hi;
            int at_mid = behind_back_layer(o, d, mid, m);
            if (at_mid == 0) {
                lo = mid;
            } else {
                hi = mid;
                if (at_mid > 0) n_hi = m;
            }
        }
        s_exit = hi;
        normal = n_hi;
        return true;
    }
    return false;
}

// The radiance the refracted ray o + s d (in the liquid) carries back to the front face.
vec3 through_liquid(real3 o, vec3 d, inout Counts rays) {
    ++rays.secondary;
    Hit opaque;
    intersect_opaque(o, real3(d), 0.0f, INF_F, opaque);
    float s_opaque = opaque.kind == HIT_NONE ? INF_F : opaque.t;
    float box_in, box_out;
    // Outside the box (a float sliver at its face) the ray has left the liquid: s_stop 0.
    float s_stop = 0.0f;
    if (liquid_box_range(o, d, 0.0f, s_opaque, box_in, box_out)) s_stop = box_out;
    float s_exit;
    vec3 normal;
    bool crossed = march_to_back_layer(o, d, min(s_stop, s_opaque), s_exit, normal);
    bool on_opaque = !(dot3(normal, normal) > 0.0f);  // a back layer on the opaque scene
    if (opaque.kind != HIT_NONE && ((!crossed && s_exit >= s_opaque) || (crossed && on_opaque))) {
        // The floor or a box, seen through the liquid: the march reached it, or crossed a back
        // layer that is the opaque scene itself.
        return opaque_radiance(opaque, rays, 2) * absorbed_over(s_opaque);
    }
    precise real3 exit = o + real(s_exit) * real3(d);
    vec3 absorb = absorbed_over(s_exit);
    if (!crossed || on_opaque) {
        // Off the screen or out of the box in front of the layer: on, unbent.
        return dry_radiance(exit, d, rays) * absorb;
    }
    vec3 facing = dot3(d, normal) < 0.0f ? normal : -normal;
    float cosine = -dot3(d, facing);
    float R, T;
    fresnel(cosine, IOR, 1.0f, R, T);
    vec3 out_dir;
    if (refract_ray(d, facing, IOR, 1.0f, out_dir))
        return T * dry_radiance(leave(exit, -facing, out_dir), out_dir, rays) * absorb;
    precise float twice = 2.0f * dot3(d, facing);
    precise vec3 reflected = d - twice * facing;
    return dry_radiance(leave(exit, facing, reflected), reflected, rays) * absorb;
}

// The pixel's radiance from its layers (the camera outside the liquid).
vec3 viewspace_pixel(int px, int py, inout Counts rays) {
    real3 eye = EYE;
    real3 dr = camera_direction(px, py, vec2(0.5f, 0.5f));
    vec3 d = vec3(dr);
    ++rays.camera;
    int at = VS_LAYER_FLOATS * (px + WIDTH * py);
    float front = vs_layers[at];
    if (!(front >= 0.0f)) {
        // No liquid in front: as the trace method's camera ray that meets none.
        Hit hit;
        intersect_opaque(eye, dr, 0.0f, INF_F, hit);
        if (hit.kind == HIT_NONE) return sky(d);
        return opaque_radiance(hit, rays, 1);
    }
    vec3 n = vec3(vs_layers[at + 1], vs_layers[at + 2], vs_layers[at + 3]);
    precise real3 p = eye + real(front) * dr;
    vec3 facing = dot3(d, n) < 0.0f ? n : -n;
    float cosine = -dot3(d, facing);
    float R, T;
    fresnel(cosine, 1.0f, IOR, R, T);
    precise vec3 radiance = vec3(0.0f);
    if (R > 0.0f) {
        precise float twice = 2.0f * dot3(d, facing);
        precise vec3 r_dir = d - twice * facing;
        radiance += R * dry_radiance(leave(p, facing, r_dir), r_dir, rays);
    }
    vec3 t_dir;
    if (T > 0.0f && refract_ray(d, facing, 1.0f, IOR, t_dir))
        radiance += T * through_liquid(leave(p, -facing, t_dir), t_dir, rays);
    return radiance;
}

// Pass 1: the pixel's front and back layers.
void viewspace_layers(int px, int py) {
    real3 eye = EYE;
    real3 dr = camera_direction(px, py, vec2(0.5f, 0.5f));
    vec3 d = vec3(dr);
    int at = VS_LAYER_FLOATS * (px + WIDTH * py);
    for (int i = 0; i < VS_LAYER_FLOATS; ++i) {
        LOOP_TICK;
        vs_layers[at + i] = 0.0f;
    }
    vs_layers[at] = -1.0f;
    vs_layers[at + 4] = -1.0f;
    Hit opaque;
    intersect_opaque(eye, dr, 0.0f, INF_F, opaque);
    float t_far = opaque.kind == HIT_NONE ? INF_F : opaque.t;
    float t0, t1;
    if (!liquid_box_range(eye, d, 0.0f, INF_F, t0, t1)) return;
    Events none = NO_EVENTS;
    Hit front;
    if (!(meets_liquid_box(eye, dr, 0.0f, t_far) &&
          intersect_liquid(eye, dr, 0.0f, t_far, front, none, 1)))
        return;
    // Behind the front: the first hit of the reversed ray from past the box's far side, or from
    // just before the opaque scene where that lies in the box. Where the liquid reaches the
    // opaque surface (a pool on the floor) the back layer is that surface, with normal 0.
    float t_start = t1;
    float t_back = t_far;
    vec3 n_back = vec3(0.0f);
    if (opaque.kind != HIT_NONE && t_far < t1) t_start = cl_fmax(front.t, t_far - 2.0f * OFFSET);
    precise real3 start = eye + real(t_start) * dr;
    Hit back;
    if (!(t_start < t1 && liquid_contains(start))) {
        t_back = front.t;
        n_back = -front.normal;
        if (intersect_liquid(start, -dr, 0.0f, t_start - front.t, back, none, 1)) {
            t_back = t_start - back.t;
            n_back = back.normal;
        }
    }
    vs_layers[at] = front.t;
    vs_layers[at + 1] = front.normal.x;
    vs_layers[at + 2] = front.normal.y;
    vs_layers[at + 3] = front.normal.z;
    vs_layers[at + 4] = t_back;
    vs_layers[at + 5] = n_back.x;
    vs_layers[at + 6] = n_back.y;
    vs_layers[at + 7] = n_back.z;
}
#endif
