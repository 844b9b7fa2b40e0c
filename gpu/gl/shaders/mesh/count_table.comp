// count_table (no CL counterpart: the OpenCL port runs the case analysis per sub-cell and per
// triangle): one invocation per cube case i, with inside mask i % 256 and ambiguous-face
// decisions i / 256: the triangles that case makes (count_table[i]) and which they are
// (triangle_table from MESH_TABLE_STRIDE i, mesh_write_case). Decision bits of faces that are
// not ambiguous for the mask change nothing: those entries repeat the entry without them.
// count_triangles then reads its sub-cells' counts from the table, write_triangles its
// triangles' edges. Dispatch 256 groups (256 x 64 cases).
layout(local_size_x = 64) in;

void main() {
    const int i = int(gl_GlobalInvocationID.x);
    if (i >= 256 * 64) return;
    count_table[i] = uint(mesh_write_case(i & 255, i >> 8, MESH_TABLE_STRIDE * i));
}
