// sum_base (mesh.cl): level 1 of the pyramid, each entry the sum of 8 consecutive counts of
// `base` (level 0, n entries), written at sums[u_out_at + i].
// Dispatch ceil(size[1] / 64) groups (the CL's round_up(size[1]) over 64).
layout(local_size_x = 64) in;

layout(location = 0) uniform int64_t u_n;
layout(location = 1) uniform int64_t u_out_at;

void main() {
    const int64_t i = int64_t(gl_GlobalInvocationID.x);
    if (i >= (u_n + 7l) / 8l) return;
    uint total = 0u;
    for (int64_t j = 8l * i; j < min(8l * i + 8l, u_n); ++j) total += base[uint(j)];
    sums[uint(u_out_at + i)] = total;
}
