// The lattice walk: the cells (or blocks of cells) a ray crosses, in order, with the t range in
// each. Reference counterpart: reference/render/dda.h.

typedef struct {
    int offset[3];
    int size;
    int lower[3];
    int upper[3];
} Lattice;

// The stepping state in vectors (lane 3 is padding that never moves: direction 1, t_next inf),
// as reference/render/dda.h keeps it: all three axes' next plane t's come from one division, a
// step before they are needed, and the stepping axis is a mask, not a branch.
typedef struct {
    float4 o, d;
    int4 offset, size;
    int4 cell, step;
    int4 ahead;              // the plane of t_after relative to the cell: 2 up, -1 down, 0 still
    float4 t_next, t_after;  // the next plane's t and the one after it, per axis
    float t_in, t_out, t_stop;
    int done;
} Walk;

float plane_t(const Lattice* lat, int a, int plane, const float* o, const float* d) {
    const float coordinate = (float)(lat->offset[a] + plane * lat->size) + 0.5f;
    return (coordinate - o[a]) / d[a];
}

// The part of [t0, t1] inside the lattice's closed box; false when empty or a point.
bool clip_lattice(const Lattice* lat, const float* o, const float* d, float* t0, float* t1) {
    float a0 = *t0, a1 = *t1;
    for (int a = 0; a < 3; ++a) {
        if (d[a] == 0.0f) {
            const float lo = (float)(lat->offset[a] + lat->lower[a] * lat->size) + 0.5f;
            const float hi = (float)(lat->offset[a] + lat->upper[a] * lat->size) + 0.5f;
            if (!(o[a] >= lo && o[a] <= hi)) return false;
            continue;
        }
        float t_lo = plane_t(lat, a, lat->lower[a], o, d);
        float t_hi = plane_t(lat, a, lat->upper[a], o, d);
        if (d[a] < 0.0f) {
            const float s = t_lo;
            t_lo = t_hi;
            t_hi = s;
        }
        a0 = fmax(a0, t_lo);
        a1 = fmin(a1, t_hi);
    }
    if (!(a0 < a1)) return false;
    *t0 = a0;
    *t1 = a1;
    return true;
}

// Each lane's plane t as plane_t computes it (inf or NaN where the direction is 0; masked).
float4 plane_ts(const Walk* w, int4 plane) {
    const float4 coordinate = convert_float4(w->offset + plane * w->size) + 0.5f;
    return (coordinate - w->o) / w->d;
}

void walk_init(Walk* w, const Lattice* lat, const float* o, const float* d, float t_start,
               float t_stop) {
    w->done = 1;
    w->o = (float4)(o[0], o[1], o[2], 0.0f);
    w->d = (float4)(d[0], d[1], d[2], 1.0f);
    w->offset = (int4)(lat->offset[0], lat->offset[1], lat->offset[2], 0);
    w->size = (int4)(lat->size, lat->size, lat->size, 0);
    w->cell = w->step = w->ahead = (int4)(0);
    w->t_next = w->t_after = (float4)(INF_F);
    float t0 = t_start, t1 = t_stop;
    if (!clip_lattice(lat, o, d, &t0, &t1)) return;
    w->t_in = t0;
    w->t_stop = t1;
    int cell[3] = {0, 0, 0}, step[3] = {0, 0, 0}, ahead[3] = {0, 0, 0};
    float t_next[3] = {INF_F, INF_F, INF_F}, t_after[3] = {INF_F, INF_F, INF_F};
    for (int a = 0; a < 3; ++a) {
        const int lower = lat->lower[a], upper = lat->upper[a];
        if (d[a] == 0.0f) {
            const float i = floor((o[a] - 0.5f - (float)lat->offset[a]) / (float)lat->size);
            cell[a] = (int)clamp(i, (float)lower, (float)(upper - 1));
            continue;
        }
        const float x = o[a] + t0 * d[a];
        const float i = floor((x - 0.5f - (float)lat->offset[a]) / (float)lat->size);
        int c = (int)clamp(i, (float)lower, (float)(upper - 1));
        // Each plane's t once: the last one compared is the box's exit plane.
        if (d[a] > 0.0f) {
            step[a] = 1;
            ahead[a] = 2;
            float t_exit = plane_t(lat, a, c + 1, o, d);
            while (c + 1 < upper && t_exit <= t0) t_exit = plane_t(lat, a, ++c + 1, o, d);
            float t_entry = plane_t(lat, a, c, o, d);
            while (c > lower && t_entry > t0) {
                t_exit = t_entry;
                t_entry = plane_t(lat, a, --c, o, d);
            }
            t_next[a] = t_exit;
            t_after[a] = plane_t(lat, a, c + 2, o, d);
        } else {
            step[a] = -1;
            ahead[a] = -1;
            float t_exit = plane_t(lat, a, c, o, d);
            while (c > lower && t_exit <= t0) t_exit = plane_t(lat, a, --c, o, d);
            float t_entry = plane_t(lat, a, c + 1, o, d);
            while (c + 1 < upper && t_entry > t0) {
                t_exit = t_entry;
                t_entry = plane_t(lat, a, ++c + 1, o, d);
            }
            t_next[a] = t_exit;
            t_after[a] = plane_t(lat, a, c - 1, o, d);
        }
        cell[a] = c;
    }
    w->cell = (int4)(cell[0], cell[1], cell[2], 0);
    w->step = (int4)(step[0], step[1], step[2], 0);
    w->ahead = (int4)(ahead[0], ahead[1], ahead[2], 0);
    w->t_next = (float4)(t_next[0], t_next[1], t_next[2], INF_F);
    w->t_after = (float4)(t_after[0], t_after[1], t_after[2], INF_F);
    w->t_out = fmin(fmin(t_next[0], t_next[1]), fmin(t_next[2], w->t_stop));
    w->done = 0;
}

// One step: every axis whose next plane is at t steps (ties together), takes the plane after as
// its next and computes the one after that. The walk never steps out of the lattice's box: its
// range was clipped to it, so it is done (t_out >= t_stop) first.
void walk_advance(Walk* w) {
    if (w->done) return;
    if (w->t_out >= w->t_stop) {
        w->done = 1;
        return;
    }
    const float t = w->t_out;
    const int4 moves = w->t_next == (float4)(t);
    w->cell += moves & w->step;
    const float4 after = plane_ts(w, w->cell + w->ahead);
    w->t_next = select(w->t_next, w->t_after, moves);
    w->t_after = select(w->t_after, after, moves);
    w->t_in = t;
    w->t_out = fmin(fmin(w->t_next.x, w->t_next.y), fmin(w->t_next.z, w->t_stop));
}
