// The mesh method's first hits by the raster pipeline (vertex stage): every triangle of the GL
// port's marching-cubes mesh, read from the volume buffer as the tracer reads it
// (trace/mesh_intersect.glsl: from MESH_TRIS on, 18 floats a triangle, 3 positions in cells
// first), projected by the tracer's own pinhole camera (trace/camera.glsl), so that a pixel's
// centre is covered by the triangles its camera ray passes through. No GL-only counterpart in
// OpenCL or the reference: the frame pass re-intersects the drawn triangle exactly, and walks
// where that fails (trace/mesh_intersect.glsl, "first hits").
//
// Vertex v is corner v % 3 of triangle v / 3 (glDrawArrays, no vertex attributes), so
// gl_PrimitiveID in the fragment stage is the triangle's index.

layout(std430, binding = 0) readonly buffer VolumeBuffer {
    float volume_values[];
};

void main() {
    int triangle = gl_VertexID / 3, corner = gl_VertexID % 3;
    int at = MESH_AT + 2 * (NX + 1) * (NY + 1) * (NZ + 1) + 18 * triangle + 3 * corner;
    vec3 cells = vec3(volume_values[at], volume_values[at + 1], volume_values[at + 2]);
    vec3 world = vec3(VOLUME_ORIGIN_X, VOLUME_ORIGIN_Y, VOLUME_ORIGIN_Z) + CELL_SIZE * cells;
    // Camera space: the ray through image point (x, y) is F + ndc_x TAN_W R + ndc_y TAN_H U.
    vec3 rel = world - vec3(CAM_PX, CAM_PY, CAM_PZ);
    float x = dot(rel, vec3(CAM_RX, CAM_RY, CAM_RZ));
    float y = dot(rel, vec3(CAM_UX, CAM_UY, CAM_UZ));
    float z = dot(rel, vec3(CAM_FX, CAM_FY, CAM_FZ));
    // Depth: perspective between RASTER_NEAR and RASTER_FAR (camera-space distances along F that
    // the host takes from the volume's box, which the eye lies in front of).
    float a = (RASTER_FAR + RASTER_NEAR) / (RASTER_FAR - RASTER_NEAR);
    float b = -2.0f * RASTER_FAR * RASTER_NEAR / (RASTER_FAR - RASTER_NEAR);
    gl_Position = vec4(x / CAM_TAN_W, y / CAM_TAN_H, a * z + b, z);
}
