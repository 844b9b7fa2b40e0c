// GLSL translation of gpu/cl/kernels/trace/scene.cl: the tracer's scene query, the nearest of the
// opaque scene and the liquid, with the contact rule, and the shadow rays' occlusion. Reference
// counterpart: reference/render/tracer.h (the scene query, "Contact", LiquidShadow).
//
// Differs from scene.cl: buffers are the global SSBOs; the hit, the sink and the contact count
// are inout parameters.

// The nearest surface (the tracer's scene query with the contact rule, tracer.h): a liquid hit
// from inside with an opaque surface within 2 OFFSET past it is that surface.
void intersect_scene(real3 o, real3 d, out Hit hit, inout Events sink, int level,
                     vec3 throughput, inout int contacts) {
    intersect_opaque(o, d, 0.0f, INF_F, hit);
#if WITH_LIQUID
    float t_far = hit.kind == HIT_NONE ? INF_F : hit.t;
    Hit liquid;
    if (meets_liquid_box(o, d, 0.0f, t_far) &&
        intersect_liquid(o, d, 0.0f, t_far, liquid, sink, level)) {
        Hit opaque = hit;
        if (opaque.kind == HIT_NONE || liquid.t <= opaque.t) {
            hit = liquid;
            on_liquid_hit(sink, level, liquid, throughput);
            if (liquid.inside != 0) {
                ++contacts;
                precise float reach = liquid.t + 2.0f * OFFSET;
                if (opaque.kind != HIT_NONE && opaque.t <= reach) {
                    on_contact(sink, level, opaque.t, opaque.kind);
                    hit = opaque;
                }
            }
        }
    }
#endif
}

// Whether anything blocks origin + t d over [0, t_stop]; the liquid counts only with caustics.
bool occluded(real3 o, real3 d, float t_stop) {
    Hit hit;
    intersect_opaque(o, d, 0.0f, t_stop, hit);
    if (hit.kind != HIT_NONE) return true;
#if WITH_LIQUID && WITH_CAUSTICS
    Events none = NO_EVENTS;
    Hit liquid;
    if (meets_liquid_box(o, d, 0.0f, t_stop) &&
        intersect_liquid(o, d, 0.0f, t_stop, liquid, none, 0))
        return true;
#endif
    return false;
}
