// The frame: GLSL translation of render_frame (gpu/cl/kernels/trace/camera.cl), one invocation
// per pixel, hearing nothing, one dispatch per sample: dispatch ceil(WIDTH / 8) x
// ceil(HEIGHT / 8) groups SPP times, u_sample = 0, 1, ..., SPP - 1, in order.
//
// Differs from render_frame: the CL loops over the samples inside the work-item; here each
// dispatch traces one sample and adds it to the pixel's running sum (binding 15), in the same
// order, so the sums are the CL's bit for bit, and the last divides by SPP. The loop inside one
// invocation ran wrong on Mesa 22.3's llvmpipe: with 4 samples and 8 x 8 groups, 1.4% of the
// camera rays (whole samples) were never traced, while every sample recorded alone
// (record_ray.comp) and every group of one invocation gave the OpenCL values: the samples'
// loops together ran past llvmpipe's loop limit of a SIMD vector (trace/base.glsl, the loop
// guard), which one sample a dispatch stays under.
// Counts: camera, secondary, shadow and contact rays per pixel, summed over the samples.

layout(local_size_x = 8, local_size_y = 8) in;

layout(location = 0) uniform int u_sample;

// The frame: WIDTH x HEIGHT pixels of (r, g, b), x fastest (the CL `image`).
layout(std430, binding = 5) writeonly buffer ImageBuffer {
    float image[];
};
// Per pixel: camera, secondary, shadow and contact rays (the CL `counts`).
layout(std430, binding = 6) buffer CountsBuffer {
    int counts[];
};
// Per pixel: the sum of its samples so far (r, g, b).
layout(std430, binding = 15) buffer SumBuffer {
    float sums[];
};

void main() {
    loop_guard_start();
    int px = int(gl_GlobalInvocationID.x), py = int(gl_GlobalInvocationID.y);
    if (px >= WIDTH || py >= HEIGHT) return;
    int pixel = px + WIDTH * py;
    Counts c = Counts(0, 0, 0, 0);
    precise vec3 sum = vec3(0.0f);
    if (u_sample > 0) {
        c = Counts(counts[4 * pixel], counts[4 * pixel + 1], counts[4 * pixel + 2],
                   counts[4 * pixel + 3]);
        sum = vec3(sums[3 * pixel], sums[3 * pixel + 1], sums[3 * pixel + 2]);
    }
    Events none = NO_EVENTS;
    real3 eye = EYE;
#if RASTER_FIRST_HITS
    camera_triangle = raster_camera_triangle(px, py);
#endif
    vec2 offset = sample_offset(px, py, u_sample);
    real3 d = camera_direction(px, py, offset);
    sum += trace_ray(eye, d, c, none);
    report_loop_ticks();
    if (u_sample + 1 < SPP) {
        sums[3 * pixel] = sum.x;
        sums[3 * pixel + 1] = sum.y;
        sums[3 * pixel + 2] = sum.z;
    } else {
        precise vec3 mean = sum / float(SPP);
        image[3 * pixel] = mean.x;
        image[3 * pixel + 1] = mean.y;
        image[3 * pixel + 2] = mean.z;
    }
    counts[4 * pixel] = c.camera;
    counts[4 * pixel + 1] = c.secondary;
    counts[4 * pixel + 2] = c.shadow;
    counts[4 * pixel + 3] = c.contact;
}
