// GLSL translation of gpu/cl/kernels/trace/photons.cl: the photon map, photons from the light
// through the liquid onto the floor, splatted into the caustic map with fixed-point atomics.
// Reference counterpart: reference/render/photon_map.h.
//
// Differs from photons.cl: 64-bit integers are GL_ARB_gpu_shader_int64's uint64_t, so this part
// is compiled only where the host enabled that extension (it does so for every entry; the
// photon entries require it), and only with the liquid (the host never sets WITH_CAUSTICS
// without it; the CL would not compile then); the fixed-point add is two functions, one per buffer
// (photon_map, photon_stats), since GLSL cannot pass a pointer into an SSBO; the kernels are
// the entries trace_photons.comp and record_photons.comp.

#if WITH_CAUSTICS && WITH_LIQUID && defined(GL_ARB_gpu_shader_int64)
#define WITH_PHOTONS 1

// The caustic map as trace_photons builds it: per texel (x fastest) and channel one 64-bit
// fixed-point word, as two uints (low, high).
layout(std430, binding = 7) buffer PhotonMapBuffer {
    uint photon_map[];
};
// [0] photons through the box, [1] on the floor, then the floor power as three 64-bit
// fixed-point words (low, high; scale FIXED_POWER_SCALE).
layout(std430, binding = 8) buffer PhotonStatsBuffer {
    uint photon_stats[];
};

// splitmix64 over a counter seeded with the photon's index; 24-bit uniforms, as the reference's
// 53-bit ones truncated.
struct Rng {
    uint64_t state;
};

float rng_uniform(inout Rng r) {
    uint64_t z = (r.state += 0x9E3779B97F4A7C15ul);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ul;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBul;
    z = z ^ (z >> 31);
    precise float uniform_value = float(z >> 40) * (1.0f / 16777216.0f);
    return uniform_value;
}

// 64-bit fixed-point add from two 32-bit atomics: the sum is exact modulo 2^64 in any order.
// word: the low word's index (the high word follows).
void add_fixed_map(int word, uint64_t value) {
    uint lo = uint(value);
    uint hi = uint(value >> 32);
    uint old = atomicAdd(photon_map[word], lo);
    if (old + lo < old) hi += 1u;  // carry out of the low word
    if (hi != 0u) atomicAdd(photon_map[word + 1], hi);
}

void add_fixed_stats(int word, uint64_t value) {
    uint lo = uint(value);
    uint hi = uint(value >> 32);
    uint old = atomicAdd(photon_stats[word], lo);
    if (old + lo < old) hi += 1u;  // carry out of the low word
    if (hi != 0u) atomicAdd(photon_stats[word + 1], hi);
}

void splat(float x, float z, vec3 power) {
    precise float u = (x - MAP_X0) / MAP_TEXEL, w = (z - MAP_Z0) / MAP_TEXEL;
    precise float r = KERNEL_RADIUS / MAP_TEXEL;
    precise float u_lo = u - 0.5f - r, u_hi = u - 0.5f + r;
    precise float w_lo = w - 0.5f - r, w_hi = w - 0.5f + r;
    int i_lo = int(ceil(u_lo)), i_hi = int(floor(u_hi));
    int j_lo = int(ceil(w_lo)), j_hi = int(floor(w_hi));
    precise float inv_r2 = 1.0f / (r * r);
    precise float sum = 0.0f;
    for (int j = j_lo; j <= j_hi; ++j) {
        LOOP_TICK;
        for (int i = i_lo; i <= i_hi; ++i) {
            LOOP_TICK;
            precise float du = float(i) + 0.5f - u, dw = float(j) + 0.5f - w;
            precise float falloff = 1.0f - (du * du + dw * dw) * inv_r2;
            sum += cl_fmax(0.0f, falloff);
        }
    }
    precise float area = MAP_TEXEL * MAP_TEXEL;
    float p[3] = float[3](power.x, power.y, power.z);
    if (!(sum > 0.0f)) {
        int i = int(floor(u)), j = int(floor(w));
        if (i >= 0 && j >= 0 && i < MAP_NX && j < MAP_NZ)
            for (int c = 0; c < 3; ++c) {
                LOOP_TICK;
                precise float fixed_value = p[c] / area * FIXED_SCALE + 0.5f;
                add_fixed_map(2 * (3 * (j * MAP_NX + i) + c), uint64_t(fixed_value));
            }
        return;
    }
    for (int j = max(j_lo, 0); j <= min(j_hi, MAP_NZ - 1); ++j) {
        LOOP_TICK;
        for (int i = max(i_lo, 0); i <= min(i_hi, MAP_NX - 1); ++i) {
            LOOP_TICK;
            precise float du = float(i) + 0.5f - u, dw = float(j) + 0.5f - w;
            precise float falloff = 1.0f - (du * du + dw * dw) * inv_r2;
            float k = cl_fmax(0.0f, falloff);
            if (!(k > 0.0f)) continue;
            for (int c = 0; c < 3; ++c) {
                LOOP_TICK;
                precise float fixed_value = k * (p[c] / (sum * area)) * FIXED_SCALE + 0.5f;
                add_fixed_map(2 * (3 * (j * MAP_NX + i) + c), uint64_t(fixed_value));
            }
        }
    }
}

// What one photon did (PhotonRecord in common/caustic_map.h): the photon tracer's event sink.
// trace_photons keeps only the deposit; record_photons writes the whole record.
struct PhotonPath {
    int outcome;  // 0 missed the box, 1 lost, 2 deposited
    int liquid_hits;
    real3 first_liquid_hit;
    real3 deposit;
    vec3 power;
};

void follow_photon(uint64_t photon, out PhotonPath path) {
    path.outcome = 0;
    path.liquid_hits = 0;
    Rng rng = Rng(photon * 0xD1B54A32D192ED03ul);
    float r1 = rng_uniform(rng), r2 = rng_uniform(rng);
    vec3 axis = vec3(EMIT_AX, EMIT_AY, EMIT_AZ);
    vec3 eu = vec3(EMIT_UX, EMIT_UY, EMIT_UZ), ev = vec3(EMIT_VX, EMIT_VY, EMIT_VZ);
    real3 origin;
    vec3 direction;
#if LIGHT_TYPE == 1
    precise float cosine = 1.0f - r1 * (1.0f - EMIT_COS_MAX);
    precise float sine = sqrt(cl_fmax(0.0f, 1.0f - cosine * cosine));
    precise float phi = 2.0f * PI_F * r2;
    precise vec3 spread = cosine * axis + sine * (cos(phi) * eu + sin(phi) * ev);
    direction = normalize3(spread);
    origin = real3(LIGHT_X, LIGHT_Y, LIGHT_Z);
#else
    precise float a = EMIT_A_MIN + r1 * EMIT_A_SIZE, b = EMIT_B_MIN + r2 * EMIT_B_SIZE;
    precise vec3 start = a * eu + b * ev + EMIT_S_START * axis;
    origin = real3(start);
    direction = axis;
#endif
    vec3 lo = vec3(VOLUME_ORIGIN_X, VOLUME_ORIGIN_Y, VOLUME_ORIGIN_Z);
    precise vec3 hi = lo + CELL_SIZE * vec3(NX, NY, NZ);
    if (!ray_meets_box(vec3(origin), direction, lo, hi, 0.0f, INF_F)) return;
    path.outcome = 1;
    precise vec3 power = vec3(EMIT_POWER_R, EMIT_POWER_G, EMIT_POWER_B);
    bool specular = false;
    int medium = -1;  // from the path once it has met the liquid (tracer.h)
    Events none = NO_EVENTS;
    int contacts = 0;
    for (int level = 1; level <= MAX_DEPTH; ++level) {
        LOOP_TICK;
        Hit hit;
        intersect_scene(origin, real3(direction), hit, none, level, vec3(1.0f), contacts);
        if (hit.kind == HIT_NONE) return;
#if WITH_ABSORPTION
        {
            bool inside = hit.kind == HIT_LIQUID ? hit.inside != 0
                          : medium >= 0          ? medium != 0
                                                 : liquid_contains(origin);
            if (inside) {
                if (ABSORPTION_R > 0) power.x *= exp(-ABSORPTION_R * hit.t);
                if (ABSORPTION_G > 0) power.y *= exp(-ABSORPTION_G * hit.t);
                if (ABSORPTION_B > 0) power.z *= exp(-ABSORPTION_B * hit.t);
            }
        }
#endif
        if (hit.kind == HIT_FLOOR) {
            if (!specular || !on_board(hit.position)) return;  // no caustics beyond the board
            path.outcome = 2;
            path.deposit = hit.position;
            path.power = power;
            return;
        }
        if (hit.kind != HIT_LIQUID) return;  // a box absorbs it
        if (path.liquid_hits++ == 0) path.first_liquid_hit = hit.position;
        bool inside = hit.inside != 0;
        float n1 = inside ? IOR : 1.0f, n2 = inside ? 1.0f : IOR;
        vec3 facing = dot3(direction, hit.normal) < 0.0f ? hit.normal : -hit.normal;
        float R, T;
        fresnel(-dot3(direction, facing), n1, n2, R, T);
        specular = true;
        vec3 t_dir;
        if (rng_uniform(rng) >= R && refract_ray(direction, facing, n1, n2, t_dir)) {
            medium = int(!inside);
            direction = t_dir;
            origin = leave(hit.position, -facing, direction);
        } else {
            medium = int(inside);
            precise float twice = 2.0f * dot3(direction, facing);
            precise vec3 reflected = direction - twice * facing;
            direction = reflected;
            origin = leave(hit.position, facing, direction);
        }
    }
}
#endif
