// count_triangles (mesh.cl): one invocation per dual cell, over (DX, DY, DZ): the triangle
// counts of its sub-cells in `base` (the CL's uchar; packed four a uint at REFINE 2 and 4).
// Dispatch ceil(DX / 4) x ceil(DY / 4) x ceil(DZ / 4) groups; the CL's global size is exactly
// (DX, DY, DZ), so the guard below is new here.
layout(local_size_x = 4, local_size_y = 4, local_size_z = 4) in;

void main() {
    const ivec3 cell = ivec3(gl_GlobalInvocationID);
    if (cell.x >= DX || cell.y >= DY || cell.z >= DZ) return;
    const int d = cell.x + DX * (cell.y + DY * cell.z);
    float c[8];
    mesh_dual_corners(cell - 1, c);
    const int64_t out_at = int64_t(d) * SUB;  // the CL's `out` pointer: base + d SUB
    // MESH_BASE_WORD counts a uint (mesh.glsl): this dual cell's SUB / MESH_BASE_WORD uints are
    // its own.
    const int64_t word_at = out_at / MESH_BASE_WORD;
    if (!mesh_crosses(c)) {
        for (int s = 0; s < SUB / MESH_BASE_WORD; ++s) base[uint(word_at + s)] = 0u;
        return;
    }
    for (int s = 0; s < SUB; s += MESH_BASE_WORD) {
        uint word = 0u;
        for (int b = 0; b < MESH_BASE_WORD; ++b) {
            const int u = s + b;
            float w[8];
            mesh_sub_cell_corners(
                c, ivec3(u % REFINE, (u / REFINE) % REFINE, u / (REFINE * REFINE)), w);
            word |= uint(mesh_cube_triangles(w)) << (8 * b);
        }
        base[uint(word_at + s / MESH_BASE_WORD)] = word;
    }
}
