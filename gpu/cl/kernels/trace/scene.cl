// The tracer's scene query: the nearest of the opaque scene and the liquid, with the contact rule,
// and the shadow rays' occlusion. Reference counterpart: reference/render/tracer.h (the scene
// query, "Contact", LiquidShadow).

// The nearest surface (the tracer's scene query with the contact rule, tracer.h): a liquid hit
// from inside with an opaque surface within 2 OFFSET past it is that surface.
void intersect_scene(__global const float* v, __global const float2* ranges,
                     __global const float* boxes, real3 o, real3 d, Hit* hit, Events* sink,
                     int level, float3 throughput, int* contacts) {
    intersect_opaque(boxes, o, d, 0.0f, INF_F, hit);
#if WITH_LIQUID
    const float t_far = hit->kind == HIT_NONE ? INF_F : hit->t;
    Hit liquid;
    if (meets_liquid_box(o, d, 0.0f, t_far) &&
        intersect_liquid(v, ranges, o, d, 0.0f, t_far, &liquid, sink, level)) {
        const Hit opaque = *hit;
        if (opaque.kind == HIT_NONE || liquid.t <= opaque.t) {
            *hit = liquid;
            on_liquid_hit(sink, level, &liquid, throughput);
            if (liquid.inside) {
                ++*contacts;
                if (opaque.kind != HIT_NONE && opaque.t <= liquid.t + 2.0f * OFFSET) {
                    on_contact(sink, level, opaque.t, opaque.kind);
                    *hit = opaque;
                }
            }
        }
    }
#endif
}

// Whether anything blocks origin + t d over [0, t_stop]; the liquid counts only with caustics.
bool occluded(__global const float* v, __global const float2* ranges, __global const float* boxes,
              real3 o, real3 d, float t_stop) {
    Hit hit;
    intersect_opaque(boxes, o, d, 0.0f, t_stop, &hit);
    if (hit.kind != HIT_NONE) return true;
#if WITH_LIQUID && WITH_CAUSTICS
    Events none = NO_EVENTS;
    Hit liquid;
    if (meets_liquid_box(o, d, 0.0f, t_stop) &&
        intersect_liquid(v, ranges, o, d, 0.0f, t_stop, &liquid, &none, 0))
        return true;
#endif
    return false;
}
