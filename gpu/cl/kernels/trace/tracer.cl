// The Whitted tracer, iteratively: an explicit stack of rays in place of the recursion.
// Reference counterpart: reference/render/tracer.h (Tracer::radiance, Tracer::liquid_surface).

// Stack entries: a ray to trace (its spawning event kind: camera, reflected or refracted), and,
// only when recording, the markers that let a recording close a liquid hit's subtree in the
// reference's order: total internal reflection (in place of the refracted ray) and the end of
// the hit (its absorption and the radiance it carries back).
#define ENTRY_RAY 0
#define ENTRY_TIR 1
#define ENTRY_FINISH 2

typedef struct {
    real3 origin;       // ray: its origin
    float3 a;           // TIR: (cosine, n1, n2); finish: absorption factor
    real3 b;            // ray: direction; finish: (t, absorbed?, 0)
    float3 throughput;  // the ray's weight in the pixel (before its own absorption)
    float weight;       // R or T: the factor from the parent's radiance to this one
    int level;
    int type;
    int spawn;   // ray: the event kind that spawned it
    int medium;  // ray: 1 in the liquid, 0 outside (from its path, tracer.h), -1 not known
} Entry;

#define STACK_SIZE (2 * MAX_DEPTH + 3)

typedef struct {
    int camera, secondary, shadow, contact;
} Counts;

// The radiance of one camera ray (Tracer::radiance, iteratively). A recording sink hears the
// reference's events in its order, with each ray's radiance; its result is then summed in the
// reference's order too (acc), where the frame's is summed as rays finish (pixel).
float3 trace_ray(__global const float* v, __global const float2* ranges,
                 __global const float* boxes, __global const float* env, __global const float* map,
                 real3 origin, real3 direction, Counts* counts, Events* sink) {
    Entry stack[STACK_SIZE];
    float3 acc[MAX_DEPTH + 2];  // recording: the radiance summed into each level's parent
    int top = 0;
    float3 pixel = (float3)(0.0f);
    const bool recording = events_enabled(sink);
    stack[top].origin = origin;
    stack[top].b = direction;
    stack[top].throughput = (float3)(1.0f);
    stack[top].weight = 1.0f;
    stack[top].level = 1;
    stack[top].type = ENTRY_RAY;
    stack[top].spawn = EV_CAMERA_RAY;
    stack[top].medium = -1;
    ++top;
    acc[0] = (float3)(0.0f);
    while (top > 0) {
        const Entry entry = stack[--top];
        const int level = entry.level;
        if (entry.type == ENTRY_TIR) {
            on_total_internal_reflection(sink, level, entry.a.x, entry.a.y, entry.a.z);
            continue;
        }
        if (entry.type == ENTRY_FINISH) {
            float3 out = acc[level] * entry.a;
            if (entry.b.y != 0)
                on_absorbed(sink, level, (float)entry.b.x, entry.a, entry.throughput);
            on_radiance(sink, level, out, entry.throughput);
            acc[level - 1] += entry.weight * out;
            continue;
        }
        on_ray(sink, entry.spawn, level, entry.origin, entry.b, entry.throughput);
        if (level > MAX_DEPTH) {
            on_depth_limit(sink, level);
            on_radiance(sink, level, (float3)(0.0f), entry.throughput);
            continue;  // black: adds nothing
        }
        if (level == 1)
            ++counts->camera;
        else
            ++counts->secondary;
        const real3 o = entry.origin;
        const real3 dr = entry.b;
        const float3 d = convert_float3(dr);
        Hit hit;
        intersect_scene(v, ranges, boxes, o, dr, &hit, sink, level, entry.throughput,
                        &counts->contact);
        // Beer-Lambert over this ray's segment (Tracer::radiance).
        float3 absorb = (float3)(1.0f);
        bool absorbed = false;
#if WITH_LIQUID && WITH_ABSORPTION
        {
            const bool inside = hit.kind == HIT_LIQUID ? hit.inside
                                : entry.medium >= 0    ? entry.medium
                                                       : liquid_contains(v, o);
            if (inside) {
                absorbed = true;
                if (hit.kind == HIT_NONE) {
                    absorb = (float3)(0.0f);
                } else {
                    if (ABSORPTION_R > 0) absorb.x = exp(-ABSORPTION_R * hit.t);
                    if (ABSORPTION_G > 0) absorb.y = exp(-ABSORPTION_G * hit.t);
                    if (ABSORPTION_B > 0) absorb.z = exp(-ABSORPTION_B * hit.t);
                }
            }
        }
#endif
        if (hit.kind != HIT_LIQUID) {
            float3 out;
            if (hit.kind == HIT_NONE) {
                out = sky(env, d);
                on_sky(sink, level, d, out * absorb, entry.throughput);
            } else {
                const float3 color = hit.kind == HIT_FLOOR
                                         ? board_color(hit.position.x, hit.position.z)
                                         : vload3(3 * hit.box + 2, boxes);
                on_opaque_hit(sink, level, &hit, color, entry.throughput);
                out = shade(v, ranges, boxes, map, &hit, color, &counts->shadow, sink, level);
            }
            out *= absorb;
            if (absorbed)
                on_absorbed(sink, level, hit.kind == HIT_NONE ? INF_F : hit.t, absorb,
                            entry.throughput);
            pixel += entry.throughput * out;
            if (recording) {
                on_radiance(sink, level, out, entry.throughput);
                acc[level - 1] += entry.weight * out;
            }
            continue;
        }

        // A liquid hit (Tracer::liquid_surface): exact Fresnel, both branches traced.
        const bool inside = hit.inside;
        const float n1 = inside ? IOR : 1.0f, n2 = inside ? 1.0f : IOR;
        const float3 facing = dot3(d, hit.normal) < 0.0f ? hit.normal : -hit.normal;
        const float cosine = -dot3(d, facing);
        float R, T;
        fresnel(cosine, n1, n2, &R, &T);
        on_fresnel(sink, level, hit.normal, cosine, n1, n2, R, T);
        const float3 carried = entry.throughput * absorb;
        if (recording) {
            acc[level] = (float3)(0.0f);
            Entry finish;
            finish.a = absorb;
            finish.b = (real3)(hit.t, absorbed ? 1.0f : 0.0f, 0.0f);
            finish.throughput = entry.throughput;
            finish.weight = entry.weight;
            finish.level = level;
            finish.type = ENTRY_FINISH;
            finish.spawn = 0;
            finish.medium = -1;
            stack[top++] = finish;
        }
        float3 t_dir;
        const bool refracts = T > 0.0f && refract(d, facing, n1, n2, &t_dir);
        if (refracts && (recording || level + 1 <= MAX_DEPTH)) {
            Entry e;
            e.origin = leave(hit.position, -facing, t_dir);
            e.b = convert_real3(t_dir);
            e.throughput = carried * T;
            e.weight = T;
            e.level = level + 1;
            e.type = ENTRY_RAY;
            e.spawn = EV_REFRACTED;
            e.medium = !inside;
            stack[top++] = e;
        } else if (!refracts && recording) {
            Entry e;
            e.a = (float3)(cosine, n1, n2);
            e.b = (real3)(0.0f);
            e.throughput = entry.throughput;
            e.weight = 0.0f;
            e.level = level;
            e.type = ENTRY_TIR;
            e.spawn = 0;
            e.medium = -1;
            stack[top++] = e;
        }
        if (R > 0.0f && (recording || level + 1 <= MAX_DEPTH)) {
            const float3 r_dir = d - 2.0f * dot3(d, facing) * facing;
            Entry e;
            e.origin = leave(hit.position, facing, r_dir);
            e.b = convert_real3(r_dir);
            e.throughput = carried * R;
            e.weight = R;
            e.level = level + 1;
            e.type = ENTRY_RAY;
            e.spawn = EV_REFLECTED;
            e.medium = inside;
            stack[top++] = e;
        }
    }
    return recording ? acc[0] : pixel;
}
