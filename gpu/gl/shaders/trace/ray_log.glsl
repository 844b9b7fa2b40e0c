// GLSL translation of gpu/cl/kernels/trace/ray_log.cl: the ray log as the tracer's event sink.
// Reference counterparts: common/ray_log.h (the events and their fields),
// reference/render/trace_events.h (the sinks).
//
// The tracing code tells the sink each step through the on_* hooks below, one call per event.
// A sink that is not enabled (NO_EVENTS: the frame and photon entries) hears nothing: every
// hook returns at once, and as those entries pass the constant NO_EVENTS the compiler drops the
// hooks with their arguments. Only record_ray's invocation passes an enabled sink.
//
// One event is LOG_FLOATS floats (slots LOG_*; integers stored exactly as floats) in log_events
// (binding 9); the host reads them back. An event past the capacity is counted, not written.
//
// Differs from ray_log.cl: the sink holds a flag in place of the buffer pointer (GLSL has no
// pointers; the buffer is the global log_events), and an event is its first slot's index in
// log_events (-1: none) in place of a pointer to it; sinks are inout parameters.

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

layout(std430, binding = 9) buffer LogEventsBuffer {
    float log_events[];
};

struct Events {
    bool enabled;  // false: hears nothing
    int count;
    int capacity;
};

#define NO_EVENTS Events(false, 0, 0)

bool events_enabled(Events sink) {
    return sink.enabled;
}

// A new event's first slot in log_events, its defaults set; -1 when not recording or past the
// capacity.
int new_event(inout Events sink, int kind, int level) {
    if (!sink.enabled) return -1;
    int index = sink.count++;
    if (index >= sink.capacity) return -1;
    int e = index * LOG_FLOATS;
    // Cleared unrolled (base.glsl, "the loop guard": 48 iterations an event would be most of
    // a long path's budget).
#define LOG_ZERO4(i)                  \
    log_events[e + (i)] = 0.0f;       \
    log_events[e + (i) + 1] = 0.0f;   \
    log_events[e + (i) + 2] = 0.0f;   \
    log_events[e + (i) + 3] = 0.0f
    LOG_ZERO4(0);
    LOG_ZERO4(4);
    LOG_ZERO4(8);
    LOG_ZERO4(12);
    LOG_ZERO4(16);
    LOG_ZERO4(20);
    LOG_ZERO4(24);
    LOG_ZERO4(28);
    LOG_ZERO4(32);
    LOG_ZERO4(36);
    LOG_ZERO4(40);
    LOG_ZERO4(44);
    log_events[e + LOG_KIND] = float(kind);
    log_events[e + LOG_LEVEL] = float(level);
    log_events[e + LOG_N1] = 1.0f;
    log_events[e + LOG_N2] = 1.0f;
    log_events[e + LOG_BOX] = -1.0f;
    log_events[e + LOG_THROUGHPUT] = log_events[e + LOG_THROUGHPUT + 1] =
        log_events[e + LOG_THROUGHPUT + 2] = 1.0f;
    return e;
}

void put3r(int e, int slot, real3 v) {
    log_events[e + slot] = float(v.x);
    log_events[e + slot + 1] = float(v.y);
    log_events[e + slot + 2] = float(v.z);
}

void put3(int e, int slot, vec3 v) {
    log_events[e + slot] = v.x;
    log_events[e + slot + 1] = v.y;
    log_events[e + slot + 2] = v.z;
}

// ---- the hooks, in the order of ray_log.h's kinds ---------------------------------------------

// camera_ray, reflected, refracted: a ray to trace (a camera ray's throughput is 1).
void on_ray(inout Events sink, int kind, int level, real3 origin, real3 direction,
            vec3 throughput) {
    int e = new_event(sink, kind, level);
    if (e < 0) return;
    put3r(e, LOG_ORIGIN, origin);
    put3r(e, LOG_DIRECTION, direction);
    if (kind != EV_CAMERA_RAY) put3(e, LOG_THROUGHPUT, throughput);
}

void on_dual_cell(inout Events sink, int level, ivec3 c, float t_in, float t_out,
                  float corners[8], bool candidate) {
    int e = new_event(sink, EV_DUAL_CELL, level);
    if (e < 0) return;
    put3(e, LOG_CELL, vec3(c));
    log_events[e + LOG_T_IN] = t_in;
    log_events[e + LOG_T_OUT] = t_out;
#define LOG_CORNER(n) log_events[e + LOG_CORNERS + (n)] = corners[n]
    LOG_CORNER(0);
    LOG_CORNER(1);
    LOG_CORNER(2);
    LOG_CORNER(3);
    LOG_CORNER(4);
    LOG_CORNER(5);
    LOG_CORNER(6);
    LOG_CORNER(7);
    log_events[e + LOG_CANDIDATE] = float(candidate);
}

// root: how it was found, as ROOT_* (cubic_root.glsl).
void on_root(inout Events sink, int level, ivec3 c, float t, int how) {
    int e = new_event(sink, EV_ROOT, level);
    if (e < 0) return;
    put3(e, LOG_CELL, vec3(c));
    log_events[e + LOG_T] = t;
    log_events[e + LOG_DETAIL] = float(how);
}

void on_liquid_hit(inout Events sink, int level, Hit hit, vec3 throughput) {
    int e = new_event(sink, EV_LIQUID_HIT, level);
    if (e < 0) return;
    put3r(e, LOG_POSITION, hit.position);
    put3(e, LOG_THROUGHPUT, throughput);
    log_events[e + LOG_T] = hit.t;
    log_events[e + LOG_INSIDE] = float(hit.inside);
}

// normal and fresnel: the liquid surface's split.
void on_fresnel(inout Events sink, int level, vec3 normal, float cosine, float n1, float n2,
                float R, float T) {
    int e = new_event(sink, EV_NORMAL, level);
    if (e >= 0) put3(e, LOG_NORMAL, normal);
    int f = new_event(sink, EV_FRESNEL, level);
    if (f < 0) return;
    log_events[f + LOG_COSINE] = cosine;
    log_events[f + LOG_N1] = n1;
    log_events[f + LOG_N2] = n2;
    log_events[f + LOG_R] = R;
    log_events[f + LOG_T_FRESNEL] = T;
}

void on_total_internal_reflection(inout Events sink, int level, float cosine, float n1,
                                  float n2) {
    int e = new_event(sink, EV_TOTAL_INTERNAL_REFLECTION, level);
    if (e < 0) return;
    log_events[e + LOG_COSINE] = cosine;
    log_events[e + LOG_N1] = n1;
    log_events[e + LOG_N2] = n2;
}

// contact: the opaque surface (HIT_*) at t that a liquid exit hands over to; detail 10 + kind.
void on_contact(inout Events sink, int level, float t, int kind) {
    int e = new_event(sink, EV_CONTACT, level);
    if (e < 0) return;
    log_events[e + LOG_T] = t;
    log_events[e + LOG_DETAIL] = float(10 + kind);
}

// floor_hit or box_hit, before its shading (whose shadow event follows it).
void on_opaque_hit(inout Events sink, int level, Hit hit, vec3 color, vec3 throughput) {
    int e = new_event(sink, hit.kind == HIT_FLOOR ? EV_FLOOR_HIT : EV_BOX_HIT, level);
    if (e < 0) return;
    put3r(e, LOG_POSITION, hit.position);
    put3(e, LOG_NORMAL, hit.normal);
    put3(e, LOG_COLOR, color);
    log_events[e + LOG_T] = hit.t;
    if (hit.kind == HIT_BOX) log_events[e + LOG_BOX] = float(hit.box);
    put3(e, LOG_THROUGHPUT, throughput);
}

void on_shadow(inout Events sink, int level, vec3 direction, bool visible) {
    int e = new_event(sink, EV_SHADOW, level);
    if (e < 0) return;
    put3(e, LOG_DIRECTION, direction);
    if (visible) log_events[e + LOG_VISIBLE] = 1.0f;
}

void on_sky(inout Events sink, int level, vec3 direction, vec3 color, vec3 throughput) {
    int e = new_event(sink, EV_SKY, level);
    if (e < 0) return;
    put3(e, LOG_DIRECTION, direction);
    put3(e, LOG_COLOR, color);
    put3(e, LOG_THROUGHPUT, throughput);
}

void on_absorbed(inout Events sink, int level, float t, vec3 factor, vec3 throughput) {
    int e = new_event(sink, EV_ABSORBED, level);
    if (e < 0) return;
    put3(e, LOG_COLOR, factor);
    put3(e, LOG_THROUGHPUT, throughput);
    log_events[e + LOG_T] = t;
}

void on_depth_limit(inout Events sink, int level) {
    new_event(sink, EV_DEPTH_LIMIT, level);
}

void on_radiance(inout Events sink, int level, vec3 color, vec3 throughput) {
    int e = new_event(sink, EV_RADIANCE, level);
    if (e < 0) return;
    put3(e, LOG_COLOR, color);
    put3(e, LOG_THROUGHPUT, throughput);
}
