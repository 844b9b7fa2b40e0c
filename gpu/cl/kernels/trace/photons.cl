// The photon map: photons from the light through the liquid onto the floor, splatted into the
// caustic map with fixed-point atomics. Reference counterpart: reference/render/photon_map.h.

#if WITH_CAUSTICS

// splitmix64 over a counter seeded with the photon's index; 24-bit uniforms, as the reference's
// 53-bit ones truncated.
typedef struct {
    ulong state;
} Rng;

float rng_uniform(Rng* r) {
    ulong z = (r->state += 0x9E3779B97F4A7C15ul);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ul;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBul;
    z = z ^ (z >> 31);
    return (float)(z >> 40) * (1.0f / 16777216.0f);
}

// 64-bit fixed-point add from two 32-bit atomics: the sum is exact modulo 2^64 in any order.
void add_fixed(volatile __global uint* word, ulong value) {
    const uint lo = (uint)value;
    uint hi = (uint)(value >> 32);
    const uint old = atomic_add(&word[0], lo);
    if (old + lo < old) hi += 1u;  // carry out of the low word
    if (hi) atomic_add(&word[1], hi);
}

void splat(volatile __global uint* map, float x, float z, float3 power) {
    const float u = (x - MAP_X0) / MAP_TEXEL, w = (z - MAP_Z0) / MAP_TEXEL;
    const float r = KERNEL_RADIUS / MAP_TEXEL;
    const int i_lo = (int)ceil(u - 0.5f - r), i_hi = (int)floor(u - 0.5f + r);
    const int j_lo = (int)ceil(w - 0.5f - r), j_hi = (int)floor(w - 0.5f + r);
    const float inv_r2 = 1.0f / (r * r);
    float sum = 0.0f;
    for (int j = j_lo; j <= j_hi; ++j)
        for (int i = i_lo; i <= i_hi; ++i) {
            const float du = i + 0.5f - u, dw = j + 0.5f - w;
            sum += fmax(0.0f, 1.0f - (du * du + dw * dw) * inv_r2);
        }
    const float area = MAP_TEXEL * MAP_TEXEL;
    const float p[3] = {power.x, power.y, power.z};
    if (!(sum > 0.0f)) {
        const int i = (int)floor(u), j = (int)floor(w);
        if (i >= 0 && j >= 0 && i < MAP_NX && j < MAP_NZ)
            for (int c = 0; c < 3; ++c)
                add_fixed(map + 2 * (3 * (j * MAP_NX + i) + c),
                          (ulong)(p[c] / area * FIXED_SCALE + 0.5f));
        return;
    }
    for (int j = max(j_lo, 0); j <= min(j_hi, MAP_NZ - 1); ++j)
        for (int i = max(i_lo, 0); i <= min(i_hi, MAP_NX - 1); ++i) {
            const float du = i + 0.5f - u, dw = j + 0.5f - w;
            const float k = fmax(0.0f, 1.0f - (du * du + dw * dw) * inv_r2);
            if (!(k > 0.0f)) continue;
            for (int c = 0; c < 3; ++c)
                add_fixed(map + 2 * (3 * (j * MAP_NX + i) + c),
                          (ulong)(k * (p[c] / (sum * area)) * FIXED_SCALE + 0.5f));
        }
}

// What one photon did (PhotonRecord in common/caustic_map.h): the photon tracer's event sink.
// trace_photons keeps only the deposit; record_photons writes the whole record.
typedef struct {
    int outcome;  // 0 missed the box, 1 lost, 2 deposited
    int liquid_hits;
    real3 first_liquid_hit;
    real3 deposit;
    float3 power;
} PhotonPath;

void follow_photon(__global const float* v, __global const float2* ranges,
                   __global const float* boxes, ulong photon, PhotonPath* path) {
    path->outcome = 0;
    path->liquid_hits = 0;
    Rng rng = {photon * 0xD1B54A32D192ED03ul};
    const float r1 = rng_uniform(&rng), r2 = rng_uniform(&rng);
    const float3 axis = (float3)(EMIT_AX, EMIT_AY, EMIT_AZ);
    const float3 eu = (float3)(EMIT_UX, EMIT_UY, EMIT_UZ), ev = (float3)(EMIT_VX, EMIT_VY, EMIT_VZ);
    real3 origin;
    float3 direction;
#if LIGHT_TYPE == 1
    const float cosine = 1.0f - r1 * (1.0f - EMIT_COS_MAX);
    const float sine = sqrt(fmax(0.0f, 1.0f - cosine * cosine));
    const float phi = 2.0f * PI_F * r2;
    direction = normalize3(cosine * axis + sine * (cos(phi) * eu + sin(phi) * ev));
    origin = (real3)(LIGHT_X, LIGHT_Y, LIGHT_Z);
#else
    const float a = EMIT_A_MIN + r1 * EMIT_A_SIZE, b = EMIT_B_MIN + r2 * EMIT_B_SIZE;
    origin = convert_real3(a * eu + b * ev + EMIT_S_START * axis);
    direction = axis;
#endif
    const float3 lo = (float3)(VOLUME_ORIGIN_X, VOLUME_ORIGIN_Y, VOLUME_ORIGIN_Z);
    const float3 hi = lo + CELL_SIZE * (float3)(NX, NY, NZ);
    if (!ray_meets_box(convert_float3(origin), direction, lo, hi, 0.0f, INF_F)) return;
    path->outcome = 1;
    float3 power = (float3)(EMIT_POWER_R, EMIT_POWER_G, EMIT_POWER_B);
    bool specular = false;
    int medium = -1;  // from the path once it has met the liquid (tracer.h)
    Events none = NO_EVENTS;
    int contacts = 0;
    for (int level = 1; level <= MAX_DEPTH; ++level) {
        Hit hit;
        intersect_scene(v, ranges, boxes, origin, convert_real3(direction), &hit, &none, level,
                        (float3)(1.0f), &contacts);
        if (hit.kind == HIT_NONE) return;
#if WITH_ABSORPTION
        {
            const bool inside = hit.kind == HIT_LIQUID ? hit.inside
                                : medium >= 0          ? medium
                                                       : liquid_contains(v, origin);
            if (inside) {
                if (ABSORPTION_R > 0) power.x *= exp(-ABSORPTION_R * hit.t);
                if (ABSORPTION_G > 0) power.y *= exp(-ABSORPTION_G * hit.t);
                if (ABSORPTION_B > 0) power.z *= exp(-ABSORPTION_B * hit.t);
            }
        }
#endif
        if (hit.kind == HIT_FLOOR) {
            if (!specular || !on_board(hit.position)) return;  // no caustics beyond the board
            path->outcome = 2;
            path->deposit = hit.position;
            path->power = power;
            return;
        }
        if (hit.kind != HIT_LIQUID) return;  // a box absorbs it
        if (path->liquid_hits++ == 0) path->first_liquid_hit = hit.position;
        const bool inside = hit.inside;
        const float n1 = inside ? IOR : 1.0f, n2 = inside ? 1.0f : IOR;
        const float3 facing = dot3(direction, hit.normal) < 0.0f ? hit.normal : -hit.normal;
        float R, T;
        fresnel(-dot3(direction, facing), n1, n2, &R, &T);
        specular = true;
        float3 t_dir;
        if (rng_uniform(&rng) >= R && refract(direction, facing, n1, n2, &t_dir)) {
            medium = !inside;
            direction = t_dir;
            origin = leave(hit.position, -facing, direction);
        } else {
            medium = inside;
            direction = direction - 2.0f * dot3(direction, facing) * facing;
            origin = leave(hit.position, facing, direction);
        }
    }
}

// Work-items first .. first + count - 1 of `total`: photon index = work-item, or, with
// `reversed`, total - 1 - work-item (the order-of-arrival test: the sums are fixed point, so the
// map is the same either way). stats: [0] through the box, [1] on the floor, then the floor
// power as three 64-bit fixed-point words (scale FIXED_POWER_SCALE).
__kernel void trace_photons(__global const float* v, __global const float2* ranges,
                            __global const float* boxes, volatile __global uint* map,
                            volatile __global uint* stats, long first, long count, long total,
                            int reversed) {
    const long id = get_global_id(0);
    if (id >= count) return;
    const ulong photon = (ulong)(reversed ? total - 1 - (first + id) : first + id);
    PhotonPath path;
    follow_photon(v, ranges, boxes, photon, &path);
    if (path.outcome == 0) return;
    atomic_inc(&stats[0]);
    if (path.outcome != 2) return;
    splat(map, (float)path.deposit.x, (float)path.deposit.z, path.power);
    atomic_inc(&stats[1]);
    const float pw[3] = {path.power.x, path.power.y, path.power.z};
    for (int c = 0; c < 3; ++c)
        add_fixed(stats + 2 + 2 * c, (ulong)(pw[c] * FIXED_POWER_SCALE + 0.5f));
}

// The paths of the listed photons, 10 floats each: outcome, liquid hits, the first liquid hit
// (x, y, z), the deposit (x, z) and its power (r, g, b).
__kernel void record_photons(__global const float* v, __global const float2* ranges,
                             __global const float* boxes, __global const long* photons,
                             __global float* out, long count) {
    const long id = get_global_id(0);
    if (id >= count) return;
    PhotonPath path;
    follow_photon(v, ranges, boxes, (ulong)photons[id], &path);
    __global float* o = out + 10 * id;
    o[0] = (float)path.outcome;
    o[1] = (float)path.liquid_hits;
    const bool hit = path.liquid_hits > 0, deposited = path.outcome == 2;
    o[2] = hit ? (float)path.first_liquid_hit.x : 0.0f;
    o[3] = hit ? (float)path.first_liquid_hit.y : 0.0f;
    o[4] = hit ? (float)path.first_liquid_hit.z : 0.0f;
    o[5] = deposited ? (float)path.deposit.x : 0.0f;
    o[6] = deposited ? (float)path.deposit.z : 0.0f;
    o[7] = deposited ? path.power.x : 0.0f;
    o[8] = deposited ? path.power.y : 0.0f;
    o[9] = deposited ? path.power.z : 0.0f;
}
#endif
