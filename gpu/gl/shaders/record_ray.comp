// One sample's path as events: GLSL translation of record_ray (gpu/cl/kernels/trace/camera.cl),
// a single invocation (dispatch 1 x 1 x 1). log_count: events written (may exceed the capacity:
// the host reports the overflow); log_result: the sample's radiance.
// Extensions: none of its own (the host's GL_ARB_gpu_shader_int64 line serves photons.glsl).

layout(local_size_x = 1, local_size_y = 1) in;

layout(location = 0) uniform int u_px;
layout(location = 1) uniform int u_py;
layout(location = 2) uniform int u_sample;
layout(location = 3) uniform int u_capacity;  // events log_events holds

layout(std430, binding = 10) writeonly buffer LogCountBuffer {
    int log_count[];
};
layout(std430, binding = 11) writeonly buffer LogResultBuffer {
    float log_result[];
};

void main() {
    loop_guard_start();
    if (gl_GlobalInvocationID != uvec3(0u)) return;
    Counts c = Counts(0, 0, 0, 0);
    Events recording = Events(true, 0, u_capacity);
    vec2 offset = sample_offset(u_px, u_py, u_sample);
    real3 eye = EYE;
    real3 d = camera_direction(u_px, u_py, offset);
    vec3 radiance = trace_ray(eye, d, c, recording);
    report_loop_ticks();
    if (u_capacity > 0) {
        log_events[LOG_PIXEL] = float(u_px);
        log_events[LOG_PIXEL + 1] = float(u_py);
        log_events[LOG_PIXEL + 2] = float(u_sample);
    }
    log_count[0] = recording.count;
    log_result[0] = radiance.x;
    log_result[1] = radiance.y;
    log_result[2] = radiance.z;
}
