// GLSL translation of gpu/cl/kernels/trace/camera.cl: the camera's rays and their samples.
// Reference counterparts: common/camera.h (the rays and their samples), reference/render/tracer.h
// (render, and the ray debugger's trace).
//
// Differs from camera.cl: the two kernels that trace these rays, render_frame and record_ray,
// are the entries trace_frame.comp and record_ray.comp; the double literals carry GLSL's lf
// suffix.

uint mix32(uint x) {
    x ^= x >> 16;
    x *= 0x7feb352du;
    x ^= x >> 15;
    x *= 0x846ca68bu;
    x ^= x >> 16;
    return x;
}

vec2 sample_offset(int px, int py, int s) {
    if (SPP <= 1) return vec2(0.5f, 0.5f);
    uint h = mix32(uint(SEED) + 0x9e3779b9u);
    h = mix32(h ^ uint(px));
    h = mix32(h ^ uint(py));
    h = mix32(h ^ uint(s));
    precise float jx = float(h >> 8) * (1.0f / 16777216.0f);
    precise float jy = float(mix32(h + 1u) >> 8) * (1.0f / 16777216.0f);
    int column = s % STRATA_X, row = s / STRATA_X;
    precise vec2 offset = vec2((float(column) + jx) / STRATA_X, (float(row) + jy) / STRATA_Y);
    return offset;
}

// The camera ray's direction through image point (x, y), pixels. Where the device has doubles
// the direction is computed in double and rounded once, as the reference's is: a camera ray
// runs 100 cells and more before it meets the liquid, where float rounding of the direction
// alone would move the hit by 1e-5 cells.
#if USE_DOUBLE
#define EYE (real3(CAMD_PX, CAMD_PY, CAMD_PZ))
real3 camera_direction(int px, int py, vec2 offset) {
    precise double ndc_x = 2.0lf * (double(px) + double(offset.x)) / WIDTH - 1.0lf;
    precise double ndc_y = 1.0lf - 2.0lf * (double(py) + double(offset.y)) / HEIGHT;
    precise dvec3 dir = dvec3(CAMD_FX, CAMD_FY, CAMD_FZ) +
                        (ndc_x * CAMD_TAN_W) * dvec3(CAMD_RX, CAMD_RY, CAMD_RZ) +
                        (ndc_y * CAMD_TAN_H) * dvec3(CAMD_UX, CAMD_UY, CAMD_UZ);
    precise double x = dir.x * dir.x, y = dir.y * dir.y, z = dir.z * dir.z;
    precise dvec3 unit = dir * (1.0lf / sqrt(x + y + z));  // glm::normalize
    return unit;
}
#else
#define EYE (real3(CAM_PX, CAM_PY, CAM_PZ))
vec3 camera_direction(int px, int py, vec2 offset) {
    precise float ndc_x = 2.0f * (float(px) + offset.x) / WIDTH - 1.0f;
    precise float ndc_y = 1.0f - 2.0f * (float(py) + offset.y) / HEIGHT;
    precise vec3 dir = vec3(CAM_FX, CAM_FY, CAM_FZ) +
                       (ndc_x * CAM_TAN_W) * vec3(CAM_RX, CAM_RY, CAM_RZ) +
                       (ndc_y * CAM_TAN_H) * vec3(CAM_UX, CAM_UY, CAM_UZ);
    return normalize3(dir);
}
#endif
