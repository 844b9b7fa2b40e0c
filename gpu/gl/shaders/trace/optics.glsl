// GLSL translation of gpu/cl/kernels/trace/optics.cl: Fresnel, refraction and the origin a new
// ray leaves a surface from. Reference counterparts: reference/render/optics.h,
// reference/render/tracer.h ("Origins after a hit").
//
// Differs from optics.cl: refract is refract_ray (GLSL has a built-in refract with another
// meaning); R, T and the refracted direction are out parameters.

float cos2_transmitted(float cos_i, float eta) {
    precise float e = eta * cos_i;
    precise float k = (1.0f - eta) * (1.0f + eta) + e * e;
    return k;
}

void fresnel(float cos_theta, float n1, float n2, out float R, out float T) {
    float cos_i = cl_fmin(abs(cos_theta), 1.0f);
    precise float eta = n1 / n2;
    float k = cos2_transmitted(cos_i, eta);
    if (k < 0.0f) {
        R = 1.0f;
        T = 0.0f;
        return;
    }
    precise float cos_t = sqrt(k);
    precise float a = n1 * cos_i, b = n2 * cos_t, c = n2 * cos_i, e = n1 * cos_t;
    precise float ab = a + b, ce = c + e;
    precise float r_s = ab > 0.0f ? (a - b) / ab : 0.0f;
    precise float r_p = ce > 0.0f ? (c - e) / ce : 0.0f;
    precise float reflectance = (r_s * r_s + r_p * r_p) / 2.0f;
    R = reflectance;
    precise float transmittance = 1.0f - reflectance;
    T = transmittance;
}

bool refract_ray(vec3 incident, vec3 normal, float n1, float n2, out vec3 refracted) {
    float dt = dot3(incident, normal);
    vec3 facing = dt > 0.0f ? -normal : normal;
    float cos_i = cl_fmin(abs(dt), 1.0f);
    precise float eta = n1 / n2;
    float k = cos2_transmitted(cos_i, eta);
    if (k < 0.0f) return false;
    precise vec3 direction = eta * incident + (eta * cos_i - sqrt(k)) * facing;
    refracted = direction;
    return true;
}

real3 leave(real3 point, vec3 side_normal, vec3 direction) {
    float cosine = dot3(direction, side_normal);
    if (cosine >= MIN_OFFSET_COSINE) {
        precise real3 along = point + (real(OFFSET) / real(cosine)) * real3(direction);
        return along;
    }
    precise real3 off = point + real(OFFSET) * real3(side_normal);
    return off;
}
