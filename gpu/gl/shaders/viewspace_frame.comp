// The view-space method's second pass (trace/viewspace.glsl): each pixel shaded from the layers
// of viewspace_layers.comp, one invocation per pixel, dispatch ceil(WIDTH / 8) x
// ceil(HEIGHT / 8), once (one sample per pixel, at its centre).
// Counts: camera, secondary (the rays that see the opaque scene and the march), shadow and
// contact (none) rays per pixel, as trace_frame.comp's.

layout(local_size_x = 8, local_size_y = 8) in;

layout(std430, binding = 5) writeonly buffer ImageBuffer {
    float image[];
};
layout(std430, binding = 6) buffer CountsBuffer {
    int counts[];
};

void main() {
    loop_guard_start();
#if METHOD_VIEWSPACE && WITH_LIQUID
    int px = int(gl_GlobalInvocationID.x), py = int(gl_GlobalInvocationID.y);
    if (px >= WIDTH || py >= HEIGHT) return;
    int pixel = px + WIDTH * py;
    Counts c = Counts(0, 0, 0, 0);
    vec3 radiance = viewspace_pixel(px, py, c);
    report_loop_ticks();
    image[3 * pixel] = radiance.x;
    image[3 * pixel + 1] = radiance.y;
    image[3 * pixel + 2] = radiance.z;
    counts[4 * pixel] = c.camera;
    counts[4 * pixel + 1] = c.secondary;
    counts[4 * pixel + 2] = c.shadow;
    counts[4 * pixel + 3] = c.contact;
#endif
}
