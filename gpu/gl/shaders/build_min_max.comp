// The min/max grid: GLSL translation of build_min_max (gpu/cl/kernels/trace/volume.cl), one
// invocation per block of BLOCK^3 dual cells (dual cells -1 .. N-1 per axis, whose corners are
// cells -1 .. N). Dispatch ceil(BX / 4) x ceil(BY / 4) x ceil(BZ / 4) groups.
// Extensions: none of its own (the host's GL_ARB_gpu_shader_int64 line serves photons.glsl).

layout(local_size_x = 4, local_size_y = 4, local_size_z = 4) in;

#if defined(FILL_TEXTURE) && FILL_TEXTURE
// The min/max blocks' texture (volume.glsl's ranges_texture), written here.
layout(binding = 0, rg32f) uniform writeonly image3D ranges_image;
#endif

void main() {
    int bx = int(gl_GlobalInvocationID.x), by = int(gl_GlobalInvocationID.y),
        bz = int(gl_GlobalInvocationID.z);
    if (bx >= BX || by >= BY || bz >= BZ) return;
    ivec3 lo = ivec3(-1, -1, -1) + BLOCK * ivec3(bx, by, bz);
    ivec3 hi = min(lo + BLOCK, ivec3(NX, NY, NZ));
    float a = cell_value(lo.x, lo.y, lo.z), b = a;
    for (int k = lo.z; k <= hi.z; ++k)
        for (int j = lo.y; j <= hi.y; ++j)
            for (int i = lo.x; i <= hi.x; ++i) {  // (BLOCK + 1)^3 iterations: no guard needed
                float x = cell_value(i, j, k);
                a = cl_fmin(a, x);
                b = cl_fmax(b, x);
            }
#if defined(FILL_TEXTURE) && FILL_TEXTURE
    imageStore(ranges_image, ivec3(bx, by, bz), vec4(a, b, 0.0f, 0.0f));
#else
    ranges[bx + BX * (by + BY * bz)] = vec2(a, b);
#endif
}
