// count_table (no CL counterpart: the OpenCL port runs the case analysis per sub-cell): one
// invocation per cube case, the triangles a cube with inside mask i % 256 and ambiguous-face
// decisions i / 256 makes (mesh_decided_triangles, the analysis the other entries run). Decision
// bits of faces that are not ambiguous for the mask change nothing: those entries repeat the
// entry without them. count_triangles then reads its sub-cells' counts from the table.
// Dispatch 256 groups (256 x 64 cases).
layout(local_size_x = 64) in;

void main() {
    const int i = int(gl_GlobalInvocationID.x);
    if (i >= 256 * 64) return;
    count_table[i] = uint(mesh_decided_triangles(i & 255, i >> 8));
}
