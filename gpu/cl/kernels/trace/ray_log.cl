// The ray log as the tracer's event sink. Reference counterparts: common/ray_log.h (the events and
// their fields), reference/render/trace_events.h (the sinks).
//
// The tracing code tells the sink each step through the on_* hooks below, one call per event,
// and does nothing else for the log. A sink with no buffer (NO_EVENTS: the frame and photon
// kernels) hears nothing: every hook returns at once on a null `events`, which those kernels
// pass as a constant, so that once the hooks are inlined the compiler can drop them with their
// arguments (as it drops trace_events.h's NoRayEvents). Only record_ray's work-item passes a buffer
// (BoundedRayLog): the tracer then also keeps the markers that close a liquid hit's subtree in
// the reference's order (tracer.cl).
//
// One event is LOG_FLOATS floats (slots LOG_*; integers stored exactly as floats); the host
// reads them back (cl_renderer.cpp). An event past the capacity is counted, not written: the
// host reports the overflow.

#define LOG_FLOATS 48
#define LOG_KIND 0
#define LOG_LEVEL 1
#define LOG_PIXEL 2
#define LOG_ORIGIN 5
#define LOG_DIRECTION 8
#define LOG_CELL 11
#define LOG_T_IN 14
#define LOG_T_OUT 15
#define LOG_CORNERS 16
#define LOG_CANDIDATE 24
#define LOG_T 25
#define LOG_POSITION 26
#define LOG_NORMAL 29
#define LOG_INSIDE 32
#define LOG_COSINE 33
#define LOG_N1 34
#define LOG_N2 35
#define LOG_R 36
#define LOG_T_FRESNEL 37
#define LOG_COLOR 38
#define LOG_BOX 41
#define LOG_VISIBLE 42
#define LOG_THROUGHPUT 43
#define LOG_DETAIL 46
// LOG_DETAIL codes: roots as ROOT_*; contact: 10 + hit kind.

typedef struct {
    __global float* events;  // null: hears nothing
    int count;
    int capacity;
} Events;

#define NO_EVENTS \
    { 0, 0, 0 }

bool events_enabled(const Events* sink) {
    return sink->events != 0;
}

// A new event's slots, its defaults set; null when not recording or past the capacity.
__global float* new_event(Events* sink, int kind, int level) {
    if (!sink->events) return 0;
    const int index = sink->count++;
    if (index >= sink->capacity) return 0;
    __global float* e = sink->events + (size_t)index * LOG_FLOATS;
    for (int i = 0; i < LOG_FLOATS; ++i) e[i] = 0.0f;
    e[LOG_KIND] = (float)kind;
    e[LOG_LEVEL] = (float)level;
    e[LOG_N1] = 1.0f;
    e[LOG_N2] = 1.0f;
    e[LOG_BOX] = -1.0f;
    e[LOG_THROUGHPUT] = e[LOG_THROUGHPUT + 1] = e[LOG_THROUGHPUT + 2] = 1.0f;
    return e;
}

void put3r(__global float* e, int slot, real3 v) {
    e[slot] = (float)v.x;
    e[slot + 1] = (float)v.y;
    e[slot + 2] = (float)v.z;
}

void put3(__global float* e, int slot, float3 v) {
    e[slot] = v.x;
    e[slot + 1] = v.y;
    e[slot + 2] = v.z;
}

// ---- the hooks, in the order of ray_log.h's kinds ---------------------------------------------

// camera_ray, reflected, refracted: a ray to trace (a camera ray's throughput is 1).
void on_ray(Events* sink, int kind, int level, real3 origin, real3 direction, float3 throughput) {
    __global float* e = new_event(sink, kind, level);
    if (!e) return;
    put3r(e, LOG_ORIGIN, origin);
    put3r(e, LOG_DIRECTION, direction);
    if (kind != EV_CAMERA_RAY) put3(e, LOG_THROUGHPUT, throughput);
}

void on_dual_cell(Events* sink, int level, int3 c, float t_in, float t_out, const float corners[8],
                  bool candidate) {
    __global float* e = new_event(sink, EV_DUAL_CELL, level);
    if (!e) return;
    put3(e, LOG_CELL, convert_float3(c));
    e[LOG_T_IN] = t_in;
    e[LOG_T_OUT] = t_out;
    for (int n = 0; n < 8; ++n) e[LOG_CORNERS + n] = corners[n];
    e[LOG_CANDIDATE] = candidate;
}

// root: how it was found, as ROOT_* (cubic_root.cl).
void on_root(Events* sink, int level, int3 c, float t, int how) {
    __global float* e = new_event(sink, EV_ROOT, level);
    if (!e) return;
    put3(e, LOG_CELL, convert_float3(c));
    e[LOG_T] = t;
    e[LOG_DETAIL] = how;
}

void on_liquid_hit(Events* sink, int level, const Hit* hit, float3 throughput) {
    __global float* e = new_event(sink, EV_LIQUID_HIT, level);
    if (!e) return;
    put3r(e, LOG_POSITION, hit->position);
    put3(e, LOG_THROUGHPUT, throughput);
    e[LOG_T] = hit->t;
    e[LOG_INSIDE] = hit->inside;
}

// normal and fresnel: the liquid surface's split.
void on_fresnel(Events* sink, int level, float3 normal, float cosine, float n1, float n2, float R,
                float T) {
    __global float* e = new_event(sink, EV_NORMAL, level);
    if (e) put3(e, LOG_NORMAL, normal);
    __global float* f = new_event(sink, EV_FRESNEL, level);
    if (!f) return;
    f[LOG_COSINE] = cosine;
    f[LOG_N1] = n1;
    f[LOG_N2] = n2;
    f[LOG_R] = R;
    f[LOG_T_FRESNEL] = T;
}

void on_total_internal_reflection(Events* sink, int level, float cosine, float n1, float n2) {
    __global float* e = new_event(sink, EV_TOTAL_INTERNAL_REFLECTION, level);
    if (!e) return;
    e[LOG_COSINE] = cosine;
    e[LOG_N1] = n1;
    e[LOG_N2] = n2;
}

// contact: the opaque surface (HIT_*) at t that a liquid exit hands over to; detail 10 + kind.
void on_contact(Events* sink, int level, float t, int kind) {
    __global float* e = new_event(sink, EV_CONTACT, level);
    if (!e) return;
    e[LOG_T] = t;
    e[LOG_DETAIL] = 10 + kind;
}

// floor_hit or box_hit, before its shading (whose shadow event follows it).
void on_opaque_hit(Events* sink, int level, const Hit* hit, float3 color, float3 throughput) {
    __global float* e = new_event(sink, hit->kind == HIT_FLOOR ? EV_FLOOR_HIT : EV_BOX_HIT, level);
    if (!e) return;
    put3r(e, LOG_POSITION, hit->position);
    put3(e, LOG_NORMAL, hit->normal);
    put3(e, LOG_COLOR, color);
    e[LOG_T] = hit->t;
    if (hit->kind == HIT_BOX) e[LOG_BOX] = hit->box;
    put3(e, LOG_THROUGHPUT, throughput);
}

void on_shadow(Events* sink, int level, float3 direction, bool visible) {
    __global float* e = new_event(sink, EV_SHADOW, level);
    if (!e) return;
    put3(e, LOG_DIRECTION, direction);
    if (visible) e[LOG_VISIBLE] = 1.0f;
}

void on_sky(Events* sink, int level, float3 direction, float3 color, float3 throughput) {
    __global float* e = new_event(sink, EV_SKY, level);
    if (!e) return;
    put3(e, LOG_DIRECTION, direction);
    put3(e, LOG_COLOR, color);
    put3(e, LOG_THROUGHPUT, throughput);
}

void on_absorbed(Events* sink, int level, float t, float3 factor, float3 throughput) {
    __global float* e = new_event(sink, EV_ABSORBED, level);
    if (!e) return;
    put3(e, LOG_COLOR, factor);
    put3(e, LOG_THROUGHPUT, throughput);
    e[LOG_T] = t;
}

void on_depth_limit(Events* sink, int level) {
    new_event(sink, EV_DEPTH_LIMIT, level);
}

void on_radiance(Events* sink, int level, float3 color, float3 throughput) {
    __global float* e = new_event(sink, EV_RADIANCE, level);
    if (!e) return;
    put3(e, LOG_COLOR, color);
    put3(e, LOG_THROUGHPUT, throughput);
}
