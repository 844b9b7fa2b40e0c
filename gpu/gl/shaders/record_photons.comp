// The paths of listed photons: GLSL translation of record_photons
// (gpu/cl/kernels/trace/photons.cl), one invocation per listed photon (dispatch
// ceil(u_count / 64) groups); 10 floats each in record_out: outcome, liquid hits, the first
// liquid hit (x, y, z), the deposit (x, z) and its power (r, g, b).
// Extensions: GL_ARB_gpu_shader_int64 (required; the host puts it after #version).

#if !WITH_CAUSTICS || !WITH_LIQUID
#error "record_photons needs WITH_CAUSTICS 1 and a liquid"
#elif !defined(WITH_PHOTONS)
#error "record_photons needs GL_ARB_gpu_shader_int64, enabled by the host's extension lines"
#endif

layout(local_size_x = 64) in;

layout(location = 0) uniform int64_t u_count;

// The photon indices to follow (the CL `photons`).
layout(std430, binding = 13) readonly buffer RecordIdsBuffer {
    int64_t record_ids[];
};
// Their records, 10 floats each (the CL `out`).
layout(std430, binding = 14) writeonly buffer RecordOutBuffer {
    float record_out[];
};

void main() {
    loop_guard_start();
    int64_t id = int64_t(gl_GlobalInvocationID.x);
    if (id >= u_count) return;
    int index = int(gl_GlobalInvocationID.x);
    PhotonPath path;
    follow_photon(uint64_t(record_ids[index]), path);
    report_loop_ticks();
    int o = 10 * index;
    record_out[o] = float(path.outcome);
    record_out[o + 1] = float(path.liquid_hits);
    bool hit = path.liquid_hits > 0, deposited = path.outcome == 2;
    record_out[o + 2] = hit ? float(path.first_liquid_hit.x) : 0.0f;
    record_out[o + 3] = hit ? float(path.first_liquid_hit.y) : 0.0f;
    record_out[o + 4] = hit ? float(path.first_liquid_hit.z) : 0.0f;
    record_out[o + 5] = deposited ? float(path.deposit.x) : 0.0f;
    record_out[o + 6] = deposited ? float(path.deposit.z) : 0.0f;
    record_out[o + 7] = deposited ? path.power.x : 0.0f;
    record_out[o + 8] = deposited ? path.power.y : 0.0f;
    record_out[o + 9] = deposited ? path.power.z : 0.0f;
}
