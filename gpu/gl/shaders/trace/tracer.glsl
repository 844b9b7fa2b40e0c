// GLSL translation of gpu/cl/kernels/trace/tracer.cl: the Whitted tracer, iteratively, an
// explicit stack of rays in place of the recursion. Reference counterpart:
// reference/render/tracer.h (Tracer::radiance, Tracer::liquid_surface).
//
// Differs from tracer.cl: buffers are the global SSBOs; the counts and the sink are inout
// parameters; a box's colour is read from boxes[] in place of vload3; the sums into the pixel
// and into each level's parent are `precise` (unfused multiply-adds, as the CL's).

// Stack entries: a ray to trace (its spawning event kind: camera, reflected or refracted), and,
// only when recording, the markers that let a recording close a liquid hit's subtree in the
// reference's order: total internal reflection (in place of the refracted ray) and the end of
// the hit (its absorption and the radiance it carries back).
#define ENTRY_RAY 0
#define ENTRY_TIR 1
#define ENTRY_FINISH 2

struct Entry {
    real3 origin;     // ray: its origin
    vec3 a;           // TIR: (cosine, n1, n2); finish: absorption factor
    real3 b;          // ray: direction; finish: (t, absorbed?, 0)
    vec3 throughput;  // the ray's weight in the pixel (before its own absorption)
    float weight;     // R or T: the factor from the parent's radiance to this one
    int level;
    int type;
    int spawn;   // ray: the event kind that spawned it
    int medium;  // ray: 1 in the liquid, 0 outside (from its path, tracer.h), -1 not known
};

#define STACK_SIZE (2 * MAX_DEPTH + 3)

struct Counts {
    int camera, secondary, shadow, contact;
};

// The radiance of one camera ray (Tracer::radiance, iteratively). A recording sink hears the
// reference's events in its order, with each ray's radiance; its result is then summed in the
// reference's order too (acc), where the frame's is summed as rays finish (pixel).
vec3 trace_ray(real3 origin, real3 direction, inout Counts rays, inout Events sink) {
    Entry stack[STACK_SIZE];
    precise vec3 acc[MAX_DEPTH + 2];  // recording: the radiance summed into each level's parent
    int top = 0;
    precise vec3 pixel = vec3(0.0f);
    bool recording = events_enabled(sink);
    stack[top].origin = origin;
    stack[top].b = direction;
    stack[top].throughput = vec3(1.0f);
    stack[top].weight = 1.0f;
    stack[top].level = 1;
    stack[top].type = ENTRY_RAY;
    stack[top].spawn = EV_CAMERA_RAY;
    stack[top].medium = -1;
    ++top;
    acc[0] = vec3(0.0f);
#if WITH_LIQUID && WITH_ABSORPTION
    // Whether the camera ray starts in the liquid (the only ray whose medium is not known from
    // its path), sampled once here: in the loop llvmpipe would sample it at every iteration.
    bool camera_inside = liquid_contains(origin);
#endif
    // The reflected ray goes on in `next`, not on the stack: it is the entry the stack would
    // give back next (pushed last), so the order is the same, and the loop stores one ray per
    // liquid hit instead of two (llvmpipe writes every store of the loop at every iteration, for
    // every lane, masked).
    Entry next;
    bool have_next = false;
    while (top > 0 || have_next) {
        LOOP_TICK;
        Entry entry;
        if (have_next) {
            entry = next;
            have_next = false;
        } else {
            entry = stack[--top];
        }
        int level = entry.level;
        if (entry.type == ENTRY_TIR) {
            on_total_internal_reflection(sink, level, entry.a.x, entry.a.y, entry.a.z);
            continue;
        }
        if (entry.type == ENTRY_FINISH) {
            precise vec3 radiance = acc[level] * entry.a;
            if (entry.b.y != real(0))
                on_absorbed(sink, level, float(entry.b.x), entry.a, entry.throughput);
            on_radiance(sink, level, radiance, entry.throughput);
            acc[level - 1] += entry.weight * radiance;
            continue;
        }
        on_ray(sink, entry.spawn, level, entry.origin, entry.b, entry.throughput);
        if (level > MAX_DEPTH) {
            on_depth_limit(sink, level);
            on_radiance(sink, level, vec3(0.0f), entry.throughput);
            continue;  // black: adds nothing
        }
        if (level == 1)
            ++rays.camera;
        else
            ++rays.secondary;
        real3 o = entry.origin;
        real3 dr = entry.b;
        vec3 d = vec3(dr);
        Hit hit;
        intersect_scene(o, dr, hit, sink, level, entry.throughput, rays.contact);
        // Beer-Lambert over this ray's segment (Tracer::radiance).
        precise vec3 absorb = vec3(1.0f);
        bool absorbed = false;
#if WITH_LIQUID && WITH_ABSORPTION
        {
            bool inside = hit.kind == HIT_LIQUID ? hit.inside != 0
                          : entry.medium >= 0    ? entry.medium != 0
                                                 : camera_inside;
            if (inside) {
                absorbed = true;
                if (hit.kind == HIT_NONE) {
                    absorb = vec3(0.0f);
                } else {
                    if (ABSORPTION_R > 0) absorb.x = exp(-ABSORPTION_R * hit.t);
                    if (ABSORPTION_G > 0) absorb.y = exp(-ABSORPTION_G * hit.t);
                    if (ABSORPTION_B > 0) absorb.z = exp(-ABSORPTION_B * hit.t);
                }
            }
        }
#endif
        if (hit.kind != HIT_LIQUID) {
            precise vec3 radiance;
            if (hit.kind == HIT_NONE) {
                radiance = sky(d);
                on_sky(sink, level, d, radiance * absorb, entry.throughput);
            } else {
                vec3 color;
                if (hit.kind == HIT_FLOOR) {
                    color = board_color(hit.position.x, hit.position.z);
                } else {
                    int box = 9 * hit.box + 6;  // the CL's vload3(3 * box + 2, boxes)
                    color = vec3(boxes[box], boxes[box + 1], boxes[box + 2]);
                }
                on_opaque_hit(sink, level, hit, color, entry.throughput);
                radiance = shade(hit, color, rays.shadow, sink, level);
            }
            radiance *= absorb;
            if (absorbed)
                on_absorbed(sink, level, hit.kind == HIT_NONE ? INF_F : hit.t, absorb,
                            entry.throughput);
            pixel += entry.throughput * radiance;
            if (recording) {
                on_radiance(sink, level, radiance, entry.throughput);
                acc[level - 1] += entry.weight * radiance;
            }
            continue;
        }

        // A liquid hit (Tracer::liquid_surface): exact Fresnel, both branches traced.
        bool inside = hit.inside != 0;
        float n1 = inside ? IOR : 1.0f, n2 = inside ? 1.0f : IOR;
        vec3 facing = dot3(d, hit.normal) < 0.0f ? hit.normal : -hit.normal;
        float cosine = -dot3(d, facing);
        float R, T;
        fresnel(cosine, n1, n2, R, T);
        on_fresnel(sink, level, hit.normal, cosine, n1, n2, R, T);
        precise vec3 carried = entry.throughput * absorb;
        if (recording) {
            acc[level] = vec3(0.0f);
            Entry finish;
            finish.a = absorb;
            finish.b = real3(hit.t, absorbed ? 1.0f : 0.0f, 0.0f);
            finish.throughput = entry.throughput;
            finish.weight = entry.weight;
            finish.level = level;
            finish.type = ENTRY_FINISH;
            finish.spawn = 0;
            finish.medium = -1;
            stack[top++] = finish;
        }
        vec3 t_dir;
        bool refracts = T > 0.0f && refract_ray(d, facing, n1, n2, t_dir);
        if (refracts && (recording || level + 1 <= MAX_DEPTH)) {
            Entry e;
            e.origin = leave(hit.position, -facing, t_dir);
            e.b = real3(t_dir);
            e.throughput = carried * T;
            e.weight = T;
            e.level = level + 1;
            e.type = ENTRY_RAY;
            e.spawn = EV_REFRACTED;
            e.medium = int(!inside);
            stack[top++] = e;
        } else if (!refracts && recording) {
            Entry e;
            e.a = vec3(cosine, n1, n2);
            e.b = real3(0.0f);
            e.throughput = entry.throughput;
            e.weight = 0.0f;
            e.level = level;
            e.type = ENTRY_TIR;
            e.spawn = 0;
            e.medium = -1;
            stack[top++] = e;
        }
        if (R > 0.0f && (recording || level + 1 <= MAX_DEPTH)) {
            precise float twice = 2.0f * dot3(d, facing);
            precise vec3 r_dir = d - twice * facing;
            Entry e;
            e.origin = leave(hit.position, facing, r_dir);
            e.b = real3(r_dir);
            e.throughput = carried * R;
            e.weight = R;
            e.level = level + 1;
            e.type = ENTRY_RAY;
            e.spawn = EV_REFLECTED;
            e.medium = int(inside);
            next = e;
            have_next = true;
        }
    }
    return recording ? acc[0] : pixel;
}
