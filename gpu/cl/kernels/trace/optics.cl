// Fresnel, refraction and the origin a new ray leaves a surface from. Reference counterparts:
// reference/render/optics.h, reference/render/tracer.h ("Origins after a hit").

float cos2_transmitted(float cos_i, float eta) {
    const float e = eta * cos_i;
    return (1.0f - eta) * (1.0f + eta) + e * e;
}

void fresnel(float cos_theta, float n1, float n2, float* R, float* T) {
    const float cos_i = fmin(fabs(cos_theta), 1.0f);
    const float k = cos2_transmitted(cos_i, n1 / n2);
    if (k < 0.0f) {
        *R = 1.0f;
        *T = 0.0f;
        return;
    }
    const float cos_t = sqrt(k);
    const float a = n1 * cos_i, b = n2 * cos_t, c = n2 * cos_i, e = n1 * cos_t;
    const float r_s = a + b > 0.0f ? (a - b) / (a + b) : 0.0f;
    const float r_p = c + e > 0.0f ? (c - e) / (c + e) : 0.0f;
    *R = (r_s * r_s + r_p * r_p) / 2.0f;
    *T = 1.0f - *R;
}

bool refract(float3 incident, float3 normal, float n1, float n2, float3* out) {
    const float dt = dot3(incident, normal);
    const float3 facing = dt > 0.0f ? -normal : normal;
    const float cos_i = fmin(fabs(dt), 1.0f);
    const float eta = n1 / n2;
    const float k = cos2_transmitted(cos_i, eta);
    if (k < 0.0f) return false;
    *out = eta * incident + (eta * cos_i - sqrt(k)) * facing;
    return true;
}

real3 leave(real3 point, float3 side_normal, float3 direction) {
    const float cosine = dot3(direction, side_normal);
    if (cosine >= MIN_OFFSET_COSINE)
        return point + ((real)OFFSET / (real)cosine) * convert_real3(direction);
    return point + (real)OFFSET * convert_real3(side_normal);
}
