// GLSL translation of gpu/cl/kernels/trace/cubic_root.cl: the exact root in one dual cell, the
// interpolant along the ray as a cubic, its first root by monotone pieces and safeguarded Newton.
// Reference counterpart: reference/render/iso_intersect.h.
//
// Differs from cubic_root.cl: arrays passed by value, results through out/inout parameters;
// every intermediate is `precise`, as the CL's FP_CONTRACT OFF keeps them unfused; copysign is
// base.glsl's cl_copysign.

#define ROOT_NONE 0
#define ROOT_AT_START 1
#define ROOT_CROSSING 2
#define ROOT_TANGENT 3

float cubic_at(float c[4], float s) {
    precise float value = ((c[3] * s + c[2]) * s + c[1]) * s + c[0];
    return value;
}
float cubic_slope(float c[4], float s) {
    precise float slope = (3.0f * c[3] * s + 2.0f * c[2]) * s + c[1];
    return slope;
}

float zero_band(float c[4], float s, float scale) {
    precise float a = abs(s);
    precise float h = ((abs(c[3]) * a + abs(c[2])) * a + abs(c[1])) * a + abs(c[0]);
    precise float band = 16.0f * FLT_EPSILON * (abs(scale) + h);
    return band;
}

// Whether the cubic stays beyond twice its zero band at s_end over all of [0, s_end]: its
// Bernstein coefficients there, which bound it, share a sign with that margin, so first_root
// finds no root of any kind. No division, no square root (cubic_root.cl).
bool clear_of_zero(float c[4], float s_end, float scale) {
    if (!(s_end >= 0.0f)) return false;
    precise float a0 = c[0], a1 = c[1] * s_end, a2 = c[2] * s_end * s_end;
    precise float a3 = c[3] * s_end * s_end * s_end;
    precise float b1 = a0 + a1 / 3.0f, b2 = a0 + (2.0f * a1 + a2) / 3.0f;
    precise float b3 = a0 + a1 + a2 + a3;
    precise float margin = 2.0f * zero_band(c, s_end, scale);
    float lowest = cl_fmin(cl_fmin(a0, b1), cl_fmin(b2, b3));
    float highest = cl_fmax(cl_fmax(a0, b1), cl_fmax(b2, b3));
    return lowest > margin || highest < -margin;
}

// The derivative's roots inside (0, s_end), ascending, a double root once. The candidates and
// the roots kept are scalars, not the CL's arrays filled at a running index: such an index puts
// the arrays in per-lane memory on llvmpipe (dda.glsl's clip_axis); the same values result.
int derivative_roots(float c[4], float s_end, out float roots[2]) {
    precise float a = 3.0f * c[3], half_b = c[2], cc = c[1];
    float cand0 = 0.0f, cand1 = 0.0f;
    int n = 0;
    if (a == 0.0f) {
        if (half_b != 0.0f) {
            precise float root = -cc / (2.0f * half_b);
            cand0 = root;
            n = 1;
        }
    } else {
        precise float disc = half_b * half_b - a * cc;
        if (disc >= 0.0f) {
            precise float q = -(half_b + cl_copysign(sqrt(disc), half_b));
            if (q != 0.0f) {
                precise float r0 = q / a, r1 = cc / q;
                cand0 = r0;
                cand1 = r1;
                n = 2;
            }
        }
    }
    // The CL's loop over the n candidates, in order, keeping those inside.
    float root0 = 0.0f, root1 = 0.0f;
    int count = 0;
    if (n >= 1) {
        LOOP_TICK;
        if (cand0 > 0.0f && cand0 < s_end) {
            root0 = cand0;
            count = 1;
        }
    }
    if (n >= 2) {
        LOOP_TICK;
        if (cand1 > 0.0f && cand1 < s_end) {
            if (count == 0)
                root0 = cand1;
            else
                root1 = cand1;
            ++count;
        }
    }
    if (count == 2) {
        if (root1 < root0) {
            float s = root0;
            root0 = root1;
            root1 = s;
        }
        if (root0 == root1) count = 1;
    }
    roots[0] = root0;
    roots[1] = root1;
    return count;
}

float refine_root(float c[4], float lo, float hi, float f_lo, float f_hi, float tol) {
    bool lo_inside = f_lo >= 0.0f;
    precise float x = lo + (hi - lo) * (f_lo / (f_lo - f_hi));
    precise float step_before_last = hi - lo, last_step = hi - lo;
    for (int i = 0; i < MAX_REFINEMENT_STEPS; ++i) {
        LOOP_TICK;
        if (!(x > lo && x < hi)) x = lo + (hi - lo) / 2.0f;
        float fx = cubic_at(c, x);
        if ((fx >= 0.0f) == lo_inside)
            lo = x;
        else
            hi = x;
        precise float mid = lo + (hi - lo) / 2.0f;
        precise float width = hi - lo;
        if (width <= tol || mid <= lo || mid >= hi) break;
        precise float newton_step = -fx / cubic_slope(c, x);
        precise float next = x + newton_step;
        if (!(next > lo && next < hi) ||
            !(abs(newton_step) <= abs(step_before_last) / 2.0f)) {
            newton_step = mid - x;
        } else if (abs(newton_step) < tol / 4.0f) {
            newton_step = cl_copysign(tol / 4.0f, newton_step);
        }
        step_before_last = last_step;
        last_step = newton_step;
        x += newton_step;
    }
    precise float root = lo + (hi - lo) / 2.0f;
    return root;
}

// The first root on [0, s_end]; its kind, s the root (set only when there is one).
int first_root(float c[4], float s_end, float tol, float scale, out float s) {
    if (!(s_end >= 0.0f)) return ROOT_NONE;
    float extrema[2];
    int count = derivative_roots(c, s_end, extrema);
    if (abs(c[0]) <= zero_band(c, 0.0f, scale)) {
        s = 0.0f;
        return ROOT_AT_START;
    }
    // The pieces end at the extrema, then at s_end (the CL's `ends`, chosen here by selects, not
    // by an index into an array; derivative_roots says why).
    int pieces = count + 1;
    LOOP_TICKS(count);  // the CL's copy loop
    float lo = 0.0f, f_lo = c[0];
    for (int i = 0; i < pieces; ++i) {
        LOOP_TICK;
        float hi = i == count ? s_end : i == 0 ? extrema[0] : extrema[1];
        float f_hi = cubic_at(c, hi);
        if (i + 1 < pieces && abs(f_hi) <= zero_band(c, hi, scale)) {
            s = hi;
            return ROOT_TANGENT;
        }
        if ((f_lo >= 0.0f) != (f_hi >= 0.0f)) {
            s = refine_root(c, lo, hi, f_lo, f_hi, tol);
            return ROOT_CROSSING;
        }
        lo = hi;
        f_lo = f_hi;
    }
    return ROOT_NONE;
}

// The interpolant minus ISO along p + s d (local coordinates, p the segment's entry).
void ray_cubic(float corners[8], vec3 p, vec3 d, out float f[4]) {
    // Unrolled (base.glsl, "the loop guard"), in the CL loops' order.
    precise float g[8];
#define RAY_CUBIC_G(n) g[n] = corners[n] - float(ISO)
    RAY_CUBIC_G(0);
    RAY_CUBIC_G(1);
    RAY_CUBIC_G(2);
    RAY_CUBIC_G(3);
    RAY_CUBIC_G(4);
    RAY_CUBIC_G(5);
    RAY_CUBIC_G(6);
    RAY_CUBIC_G(7);
    precise float edge[4][2];
#define RAY_CUBIC_EDGE(jk)                                             \
    {                                                                  \
        precise float g0 = g[2 * (jk)], du = g[2 * (jk) + 1] - g0;     \
        edge[jk][0] = g0 + du * p.x;                                   \
        edge[jk][1] = du * d.x;                                        \
    }
    RAY_CUBIC_EDGE(0)
    RAY_CUBIC_EDGE(1)
    RAY_CUBIC_EDGE(2)
    RAY_CUBIC_EDGE(3)
    precise float face[2][3];
#define RAY_CUBIC_FACE(k)                                                   \
    {                                                                       \
        precise float dv0 = edge[2 * (k) + 1][0] - edge[2 * (k)][0];        \
        precise float dv1 = edge[2 * (k) + 1][1] - edge[2 * (k)][1];        \
        face[k][0] = edge[2 * (k)][0] + dv0 * p.y;                          \
        face[k][1] = edge[2 * (k)][1] + dv0 * d.y + dv1 * p.y;              \
        face[k][2] = dv1 * d.y;                                             \
    }
    RAY_CUBIC_FACE(0)
    RAY_CUBIC_FACE(1)
    precise float dw0 = face[1][0] - face[0][0], dw1 = face[1][1] - face[0][1],
                  dw2 = face[1][2] - face[0][2];
    precise float f0 = face[0][0] + dw0 * p.z;
    precise float f1 = face[0][1] + dw0 * d.z + dw1 * p.z;
    precise float f2 = face[0][2] + dw1 * d.z + dw2 * p.z;
    precise float f3 = dw2 * d.z;
    f[0] = f0;
    f[1] = f1;
    f[2] = f2;
    f[3] = f3;
}
