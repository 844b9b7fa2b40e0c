// The camera's rays and the two kernels that trace them: the frame (one work-item per pixel,
// hearing nothing) and one sample's recorded path. Reference counterparts: common/camera.h (the
// rays and their samples), reference/render/tracer.h (render, and the ray debugger's trace).

uint mix32(uint x) {
    x ^= x >> 16;
    x *= 0x7feb352du;
    x ^= x >> 15;
    x *= 0x846ca68bu;
    x ^= x >> 16;
    return x;
}

float2 sample_offset(int px, int py, int s) {
    if (SPP <= 1) return (float2)(0.5f, 0.5f);
    uint h = mix32((uint)SEED + 0x9e3779b9u);
    h = mix32(h ^ (uint)px);
    h = mix32(h ^ (uint)py);
    h = mix32(h ^ (uint)s);
    const float jx = (float)(h >> 8) * (1.0f / 16777216.0f);
    const float jy = (float)(mix32(h + 1u) >> 8) * (1.0f / 16777216.0f);
    const int column = s % STRATA_X, row = s / STRATA_X;
    return (float2)(((float)column + jx) / STRATA_X, ((float)row + jy) / STRATA_Y);
}

// The camera ray's direction through image point (x, y), pixels. Where the device has doubles
// the direction is computed in double and rounded once, as the reference's is: a camera ray
// runs 100 cells and more before it meets the liquid, where float rounding of the direction
// alone would move the hit by 1e-5 cells.
#if USE_DOUBLE
#define EYE ((real3)(CAMD_PX, CAMD_PY, CAMD_PZ))
real3 camera_direction(int px, int py, float2 offset) {
    const double ndc_x = 2.0 * ((double)px + (double)offset.x) / WIDTH - 1.0;
    const double ndc_y = 1.0 - 2.0 * ((double)py + (double)offset.y) / HEIGHT;
    const double3 dir = (double3)(CAMD_FX, CAMD_FY, CAMD_FZ) +
                        (ndc_x * CAMD_TAN_W) * (double3)(CAMD_RX, CAMD_RY, CAMD_RZ) +
                        (ndc_y * CAMD_TAN_H) * (double3)(CAMD_UX, CAMD_UY, CAMD_UZ);
    const double x = dir.x * dir.x, y = dir.y * dir.y, z = dir.z * dir.z;
    return dir * (1.0 / sqrt(x + y + z));  // glm::normalize
}
#else
#define EYE ((real3)(CAM_PX, CAM_PY, CAM_PZ))
float3 camera_direction(int px, int py, float2 offset) {
    const float ndc_x = 2.0f * ((float)px + offset.x) / WIDTH - 1.0f;
    const float ndc_y = 1.0f - 2.0f * ((float)py + offset.y) / HEIGHT;
    const float3 dir = (float3)(CAM_FX, CAM_FY, CAM_FZ) +
                       (ndc_x * CAM_TAN_W) * (float3)(CAM_RX, CAM_RY, CAM_RZ) +
                       (ndc_y * CAM_TAN_H) * (float3)(CAM_UX, CAM_UY, CAM_UZ);
    return normalize3(dir);
}
#endif

// One work-item per pixel; counts: camera, secondary, shadow and contact rays per pixel.
__kernel void render_frame(__global const float* v, __global const float2* ranges,
                           __global const float* boxes, __global const float* env,
                           __global const float* map, __global float* image, __global int* counts) {
    const int px = get_global_id(0), py = get_global_id(1);
    if (px >= WIDTH || py >= HEIGHT) return;
    Counts c = {0, 0, 0, 0};
    Events none = NO_EVENTS;
    float3 sum = (float3)(0.0f);
    const real3 eye = EYE;
    for (int s = 0; s < SPP; ++s) {
        const float2 offset = sample_offset(px, py, s);
        const real3 d = camera_direction(px, py, offset);
        sum += trace_ray(v, ranges, boxes, env, map, eye, d, &c, &none);
    }
    const int pixel = px + WIDTH * py;
    vstore3(sum / (float)SPP, pixel, image);
    vstore4((int4)(c.camera, c.secondary, c.shadow, c.contact), pixel, counts);
}

// One sample's path as events (a single work-item). log_count: events written (may exceed
// capacity: the host reports the overflow); result: the sample's radiance.
__kernel void record_ray(__global const float* v, __global const float2* ranges,
                         __global const float* boxes, __global const float* env,
                         __global const float* map, int px, int py, int s, __global float* events,
                         int capacity, __global int* log_count, __global float* result) {
    Counts c = {0, 0, 0, 0};
    Events log = {events, 0, capacity};
    const float2 offset = sample_offset(px, py, s);
    const real3 eye = EYE;
    const real3 d = camera_direction(px, py, offset);
    const float3 out = trace_ray(v, ranges, boxes, env, map, eye, d, &c, &log);
    if (capacity > 0) {
        events[LOG_PIXEL] = px;
        events[LOG_PIXEL + 1] = py;
        events[LOG_PIXEL + 2] = s;
    }
    log_count[0] = log.count;
    vstore3(out, 0, result);
}
