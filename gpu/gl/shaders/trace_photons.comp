// The photon map: GLSL translation of trace_photons (gpu/cl/kernels/trace/photons.cl).
// Invocations first .. first + count - 1 of `total` (dispatch ceil(u_count / 64) groups): photon
// index = invocation, or, with u_reversed, total - 1 - invocation (the order-of-arrival test:
// the sums are fixed point, so the map is the same either way). photon_stats: [0] through the
// box, [1] on the floor, then the floor power as three 64-bit fixed-point words (scale
// FIXED_POWER_SCALE).
// Extensions: GL_ARB_gpu_shader_int64 (required; the host puts it after #version).

#if !WITH_CAUSTICS || !WITH_LIQUID
#error "trace_photons needs WITH_CAUSTICS 1 and a liquid"
#elif !defined(WITH_PHOTONS)
#error "trace_photons needs GL_ARB_gpu_shader_int64, enabled by the host's extension lines"
#endif

layout(local_size_x = 64) in;

layout(location = 0) uniform int64_t u_first;
layout(location = 1) uniform int64_t u_count;
layout(location = 2) uniform int64_t u_total;
layout(location = 3) uniform int u_reversed;

void main() {
    loop_guard_start();
    int64_t id = int64_t(gl_GlobalInvocationID.x);
    if (id >= u_count) return;
    uint64_t photon = uint64_t(u_reversed != 0 ? u_total - 1l - (u_first + id) : u_first + id);
    PhotonPath path;
    follow_photon(photon, path);
    if (path.outcome != 0) {
        atomicAdd(photon_stats[0], 1u);
        if (path.outcome == 2) {
            splat(float(path.deposit.x), float(path.deposit.z), path.power);
            atomicAdd(photon_stats[1], 1u);
            float pw[3] = float[3](path.power.x, path.power.y, path.power.z);
            for (int c = 0; c < 3; ++c) {
                LOOP_TICK;
                precise float fixed_value = pw[c] * FIXED_POWER_SCALE + 0.5f;
                add_fixed_stats(2 + 2 * c, uint64_t(fixed_value));
            }
        }
    }
    report_loop_ticks();
}
