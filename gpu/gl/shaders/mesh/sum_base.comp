// sum_base (mesh.cl): level 1 of the pyramid, each entry the sum of 8 consecutive counts of
// `base` (level 0, n entries), written at sums[u_out_at + i].
// Dispatch ceil(size[1] / 64) groups (the CL's round_up(size[1]) over 64).
layout(local_size_x = 64) in;

layout(location = 0) uniform int64_t u_n;
layout(location = 1) uniform int64_t u_out_at;
// 1: `base` holds four counts a uint (mesh.glsl's MESH_BASE_PACKED; this entry is built without
// the volume's defines, so the host says it).
layout(location = 2) uniform int u_packed;

void main() {
    const int64_t i = int64_t(gl_GlobalInvocationID.x);
    if (i >= (u_n + 7l) / 8l) return;
    uint total = 0u;
    if (u_packed != 0) {
        // n is a multiple of 8 (SUB is): the 8 counts are two whole uints.
        const uint a = base[uint(2l * i)], b = base[uint(2l * i + 1l)];
        for (int k = 0; k < 32; k += 8) total += ((a >> k) & 255u) + ((b >> k) & 255u);
    } else {
        for (int64_t j = 8l * i; j < min(8l * i + 8l, u_n); ++j) total += base[uint(j)];
    }
    sums[uint(u_out_at + i)] = total;
}
