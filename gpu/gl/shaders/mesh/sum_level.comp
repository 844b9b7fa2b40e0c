// sum_level (mesh.cl): level l >= 2 of the pyramid, each entry the sum of 8 consecutive
// entries of level l - 1 (n entries from sums[u_in_at]), written at sums[u_out_at + i].
// Dispatch ceil(size[l] / 64) groups, once per level l = 2 .. levels - 1, in that order, with
// a shader-storage barrier between (the CL's in-order queue).
layout(local_size_x = 64) in;

layout(location = 0) uniform int64_t u_in_at;
layout(location = 1) uniform int64_t u_n;
layout(location = 2) uniform int64_t u_out_at;

void main() {
    const int64_t i = int64_t(gl_GlobalInvocationID.x);
    if (i >= (u_n + 7l) / 8l) return;
    uint total = 0u;
    for (int64_t j = 8l * i; j < min(8l * i + 8l, u_n); ++j) total += sums[uint(u_in_at + j)];
    sums[uint(u_out_at + i)] = total;
}
