// The exact root in one dual cell: the interpolant along the ray as a cubic, its first root by
// monotone pieces and safeguarded Newton. Reference counterpart: reference/render/iso_intersect.h.

#define ROOT_NONE 0
#define ROOT_AT_START 1
#define ROOT_CROSSING 2
#define ROOT_TANGENT 3

float cubic_at(const float c[4], float s) {
    return ((c[3] * s + c[2]) * s + c[1]) * s + c[0];
}
float cubic_slope(const float c[4], float s) {
    return (3.0f * c[3] * s + 2.0f * c[2]) * s + c[1];
}

float zero_band(const float c[4], float s, float scale) {
    const float a = fabs(s);
    const float h = ((fabs(c[3]) * a + fabs(c[2])) * a + fabs(c[1])) * a + fabs(c[0]);
    return 16.0f * FLT_EPSILON * (fabs(scale) + h);
}

// Whether the cubic stays beyond twice its zero band at s_end over all of [0, s_end]: its
// Bernstein coefficients there, which bound it, share a sign with that margin, so first_root
// finds no root of any kind. No division, no square root.
bool clear_of_zero(const float c[4], float s_end, float scale) {
    if (!(s_end >= 0.0f)) return false;
    const float a0 = c[0], a1 = c[1] * s_end, a2 = c[2] * s_end * s_end,
                a3 = c[3] * s_end * s_end * s_end;
    const float b1 = a0 + a1 / 3.0f, b2 = a0 + (2.0f * a1 + a2) / 3.0f, b3 = a0 + a1 + a2 + a3;
    const float margin = 2.0f * zero_band(c, s_end, scale);
    const float lowest = fmin(fmin(a0, b1), fmin(b2, b3));
    const float highest = fmax(fmax(a0, b1), fmax(b2, b3));
    return lowest > margin || highest < -margin;
}

int derivative_roots(const float c[4], float s_end, float roots[2]) {
    const float a = 3.0f * c[3], half_b = c[2], cc = c[1];
    float cand[2];
    int n = 0;
    if (a == 0.0f) {
        if (half_b != 0.0f) cand[n++] = -cc / (2.0f * half_b);
    } else {
        const float disc = half_b * half_b - a * cc;
        if (disc >= 0.0f) {
            const float q = -(half_b + copysign(sqrt(disc), half_b));
            if (q != 0.0f) {
                cand[n++] = q / a;
                cand[n++] = cc / q;
            }
        }
    }
    int count = 0;
    for (int i = 0; i < n; ++i)
        if (cand[i] > 0.0f && cand[i] < s_end) roots[count++] = cand[i];
    if (count == 2) {
        if (roots[1] < roots[0]) {
            const float s = roots[0];
            roots[0] = roots[1];
            roots[1] = s;
        }
        if (roots[0] == roots[1]) count = 1;
    }
    return count;
}

float refine_root(const float c[4], float lo, float hi, float f_lo, float f_hi, float tol) {
    const bool lo_inside = f_lo >= 0.0f;
    float x = lo + (hi - lo) * (f_lo / (f_lo - f_hi));
    float step_before_last = hi - lo, last_step = hi - lo;
    for (int i = 0; i < MAX_REFINEMENT_STEPS; ++i) {
        if (!(x > lo && x < hi)) x = lo + (hi - lo) / 2.0f;
        const float fx = cubic_at(c, x);
        if ((fx >= 0.0f) == lo_inside)
            lo = x;
        else
            hi = x;
        const float mid = lo + (hi - lo) / 2.0f;
        if (hi - lo <= tol || mid <= lo || mid >= hi) break;
        float step = -fx / cubic_slope(c, x);
        if (!(x + step > lo && x + step < hi) || !(fabs(step) <= fabs(step_before_last) / 2.0f)) {
            step = mid - x;
        } else if (fabs(step) < tol / 4.0f) {
            step = copysign(tol / 4.0f, step);
        }
        step_before_last = last_step;
        last_step = step;
        x += step;
    }
    return lo + (hi - lo) / 2.0f;
}

// The first root on [0, s_end]; its kind, *s the root.
int first_root(const float c[4], float s_end, float tol, float scale, float* s) {
    if (!(s_end >= 0.0f)) return ROOT_NONE;
    float extrema[2];
    const int count = derivative_roots(c, s_end, extrema);
    if (fabs(c[0]) <= zero_band(c, 0.0f, scale)) {
        *s = 0.0f;
        return ROOT_AT_START;
    }
    float ends[3];
    int pieces = 0;
    for (int i = 0; i < count; ++i) ends[pieces++] = extrema[i];
    ends[pieces++] = s_end;
    float lo = 0.0f, f_lo = c[0];
    for (int i = 0; i < pieces; ++i) {
        const float hi = ends[i], f_hi = cubic_at(c, hi);
        if (i + 1 < pieces && fabs(f_hi) <= zero_band(c, hi, scale)) {
            *s = hi;
            return ROOT_TANGENT;
        }
        if ((f_lo >= 0.0f) != (f_hi >= 0.0f)) {
            *s = refine_root(c, lo, hi, f_lo, f_hi, tol);
            return ROOT_CROSSING;
        }
        lo = hi;
        f_lo = f_hi;
    }
    return ROOT_NONE;
}

// The interpolant minus ISO along p + s d (local coordinates, p the segment's entry).
void ray_cubic(const float corners[8], float3 p, float3 d, float f[4]) {
    float g[8];
    for (int n = 0; n < 8; ++n) g[n] = corners[n] - (float)ISO;
    float edge[4][2];
    for (int jk = 0; jk < 4; ++jk) {
        const float g0 = g[2 * jk], du = g[2 * jk + 1] - g0;
        edge[jk][0] = g0 + du * p.x;
        edge[jk][1] = du * d.x;
    }
    float face[2][3];
    for (int k = 0; k < 2; ++k) {
        const float dv0 = edge[2 * k + 1][0] - edge[2 * k][0];
        const float dv1 = edge[2 * k + 1][1] - edge[2 * k][1];
        face[k][0] = edge[2 * k][0] + dv0 * p.y;
        face[k][1] = edge[2 * k][1] + dv0 * d.y + dv1 * p.y;
        face[k][2] = dv1 * d.y;
    }
    const float dw0 = face[1][0] - face[0][0], dw1 = face[1][1] - face[0][1],
                dw2 = face[1][2] - face[0][2];
    f[0] = face[0][0] + dw0 * p.z;
    f[1] = face[0][1] + dw0 * d.z + dw1 * p.z;
    f[2] = face[0][2] + dw1 * d.z + dw2 * p.z;
    f[3] = dw2 * d.z;
}
