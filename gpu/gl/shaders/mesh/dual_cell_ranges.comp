// dual_cell_ranges (mesh.cl): one invocation per dual cell: its first triangle and its count,
// as two uints by their bits at mesh_out[u_at + 2 d]. The count is the entry of the level
// whose entries are whole dual cells (8^CELL_LEVEL = SUB); the first is the sum of everything
// before it, gathered on the way up (0 for an empty cell).
// Dispatch ceil(DUAL_CELLS / 64) groups.
layout(local_size_x = 64) in;

layout(location = 0) uniform int u_levels;
layout(location = 1) uniform int64_t u_at;

void main() {
    const int d = int(gl_GlobalInvocationID.x);
    if (d >= DUAL_CELLS) return;
    const int cell_level = REFINE == 1 ? 0 : REFINE == 2 ? 1 : 2;
    const uint count = mesh_level_entry(cell_level, int64_t(d));
    uint first = 0u;
    if (count == 0u) {  // most cells: the tracer reads no triangle of theirs, the first is moot
        mesh_out[uint(u_at + 2l * int64_t(d))] = uintBitsToFloat(first);
        mesh_out[uint(u_at + 2l * int64_t(d) + 1l)] = uintBitsToFloat(count);
        return;
    }
    int64_t i = int64_t(d);
    for (int l = cell_level; l < u_levels; ++l) {
        for (int64_t j = i & ~7l; j < i; ++j) first += mesh_level_entry(l, j);
        i >>= 3;
    }
    mesh_out[uint(u_at + 2l * int64_t(d))] = uintBitsToFloat(first);
    mesh_out[uint(u_at + 2l * int64_t(d) + 1l)] = uintBitsToFloat(count);
}
