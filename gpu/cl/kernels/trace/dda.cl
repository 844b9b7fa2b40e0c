// The lattice walk: the cells (or blocks of cells) a ray crosses, in order, with the t range in
// each. Reference counterpart: reference/render/dda.h.

typedef struct {
    int offset[3];
    int size;
    int lower[3];
    int upper[3];
} Lattice;

typedef struct {
    Lattice lat;
    float o[3], d[3];
    int cell[3], step[3], exit[3];
    float t_next[3];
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

void walk_init(Walk* w, const Lattice* lat, const float* o, const float* d, float t_start,
               float t_stop) {
    w->lat = *lat;
    w->done = 1;
    for (int a = 0; a < 3; ++a) {
        w->o[a] = o[a];
        w->d[a] = d[a];
        w->t_next[a] = INF_F;
        w->step[a] = 0;
        w->exit[a] = 0;
        w->cell[a] = 0;
    }
    float t0 = t_start, t1 = t_stop;
    if (!clip_lattice(lat, o, d, &t0, &t1)) return;
    w->t_in = t0;
    w->t_stop = t1;
    for (int a = 0; a < 3; ++a) {
        const int lower = lat->lower[a], upper = lat->upper[a];
        if (d[a] == 0.0f) {
            const float i = floor((o[a] - 0.5f - (float)lat->offset[a]) / (float)lat->size);
            w->cell[a] = (int)clamp(i, (float)lower, (float)(upper - 1));
            continue;
        }
        const float x = o[a] + t0 * d[a];
        const float i = floor((x - 0.5f - (float)lat->offset[a]) / (float)lat->size);
        int c = (int)clamp(i, (float)lower, (float)(upper - 1));
        if (d[a] > 0.0f) {
            w->step[a] = 1;
            w->exit[a] = upper;
            while (c + 1 < upper && plane_t(lat, a, c + 1, o, d) <= t0) ++c;
            while (c > lower && plane_t(lat, a, c, o, d) > t0) --c;
            w->t_next[a] = plane_t(lat, a, c + 1, o, d);
        } else {
            w->step[a] = -1;
            w->exit[a] = lower - 1;
            while (c > lower && plane_t(lat, a, c, o, d) <= t0) --c;
            while (c + 1 < upper && plane_t(lat, a, c + 1, o, d) > t0) ++c;
            w->t_next[a] = plane_t(lat, a, c, o, d);
        }
        w->cell[a] = c;
    }
    w->t_out = fmin(fmin(w->t_next[0], w->t_next[1]), fmin(w->t_next[2], w->t_stop));
    w->done = 0;
}

void walk_advance(Walk* w) {
    if (w->done) return;
    if (w->t_out >= w->t_stop) {
        w->done = 1;
        return;
    }
    const float t = w->t_out;
    for (int a = 0; a < 3; ++a) {
        if (w->t_next[a] != t) continue;
        w->cell[a] += w->step[a];
        if (w->cell[a] == w->exit[a]) {
            w->done = 1;
            return;
        }
        w->t_next[a] =
            plane_t(&w->lat, a, w->step[a] > 0 ? w->cell[a] + 1 : w->cell[a], w->o, w->d);
    }
    w->t_in = t;
    w->t_out = fmin(fmin(w->t_next[0], w->t_next[1]), fmin(w->t_next[2], w->t_stop));
}
