// The view-space method's first pass (trace/viewspace.glsl): each pixel's front and back layer
// of the liquid, one invocation per pixel, dispatch ceil(WIDTH / 8) x ceil(HEIGHT / 8).

layout(local_size_x = 8, local_size_y = 8) in;

void main() {
    loop_guard_start();
#if METHOD_VIEWSPACE && WITH_LIQUID
    int px = int(gl_GlobalInvocationID.x), py = int(gl_GlobalInvocationID.y);
    if (px >= WIDTH || py >= HEIGHT) return;
    viewspace_layers(px, py);
    report_loop_ticks();
#endif
}
