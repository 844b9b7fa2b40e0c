// The candidate bits: GLSL translation of build_candidates (gpu/cl/kernels/trace/volume.cl),
// one invocation per word of 32 dual cells along x (trace/volume.glsl gives the layout).
// Dispatch ceil(CANDIDATE_WORDS * CANDIDATE_ROWS / 64) groups.

layout(local_size_x = 64) in;

void main() {
    int w = int(gl_GlobalInvocationID.x);
    if (w >= CANDIDATE_WORDS * CANDIDATE_ROWS) return;
    int row = w / CANDIDATE_WORDS, first = 32 * (w % CANDIDATE_WORDS);
    int y = row % (NY + 1) - 1, z = row / (NY + 1) - 1;
    uint bits = 0u;
    for (int b = 0; b < 32 && first + b <= NX; ++b) {  // 32 iterations: no guard needed
        float corners[8];
        dual_corners(ivec3(first + b - 1, y, z), corners);
        if (corners_hold_iso(corners)) bits |= 1u << uint(b);
    }
    candidate_words[w] = bits;
}
