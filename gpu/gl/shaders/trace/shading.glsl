// GLSL translation of gpu/cl/kernels/trace/shading.cl: the board's squares, the sky (or
// environment map), the caustic map's irradiance and the direct light with its shadow ray.
// Reference counterparts: reference/render/tracer.h (Tracer::surface, the sky),
// common/caustic_map.h (the map's lookup).
//
// Differs from shading.cl: the environment and caustic maps are the global SSBOs below; the
// board's square indices are int, not long (exact while the board spans fewer than 2^31
// squares); the environment's column wraps by an explicit floored modulo (GLSL's % is undefined
// for a negative operand) and its angle is base.glsl's cl_atan2.

// The environment map: ENV_W x ENV_H texels of (r, g, b), rows from the top.
layout(std430, binding = 3) readonly buffer EnvBuffer {
    float env[];
};
// The caustic map's irradiance (the CL `map` of render_frame): MAP_NX x MAP_NZ texels of (r, g,
// b), x fastest.
layout(std430, binding = 4) readonly buffer CausticBuffer {
    float caustic[];
};

vec3 board_color(real x, real z) {
    precise real u = x - FLOOR_X0, w = z - FLOOR_Z0;
    if (!(u >= 0.0f && w >= 0.0f && x < FLOOR_X1 && z < FLOOR_Z1))
        return vec3(OUTSIDE_R, OUTSIDE_G, OUTSIDE_B);
    precise real su = u / BOARD_SQUARE, sw = w / BOARD_SQUARE;
    int i = int(floor(su)), j = int(floor(sw));
    if (((i + j) & 1) == 0) return vec3(BOARD_COLOR0_R, BOARD_COLOR0_G, BOARD_COLOR0_B);
    return vec3(BOARD_COLOR1_R, BOARD_COLOR1_G, BOARD_COLOR1_B);
}

// C's ((a % m) + m) % m for m > 0: a modulo m in [0, m).
int floored_mod(int a, int m) {
    return a >= 0 ? a % m : (m - 1) - (-(a + 1)) % m;
}

vec3 sky(vec3 direction) {
#if WITH_ENV_MAP
    vec3 d = normalize3(direction);
    precise float u = 0.5f + cl_atan2(d.x, -d.z) / (2.0f * PI_F);
    precise float vv = acos(clamp(d.y, -1.0f, 1.0f)) / PI_F;
    precise float x = u * ENV_W - 0.5f, y = vv * ENV_H - 0.5f;
    precise float fx = floor(x), fy = floor(y);
    precise float ax = x - fx, ay = y - fy;
    int x0 = int(fx), y0 = int(fy);
    precise float rgb[3];
    for (int c = 0; c < 3; ++c) {
        LOOP_TICK;
        float s[4];
        for (int n = 0; n < 4; ++n) {
            LOOP_TICK;
            int px = x0 + (n & 1), py = y0 + (n >> 1);
            px = floored_mod(px, ENV_W);
            py = clamp(py, 0, ENV_H - 1);
            s[n] = env[3 * (px + ENV_W * py) + c];
        }
        precise float top = (1.0f - ax) * s[0] + ax * s[1], bottom = (1.0f - ax) * s[2] + ax * s[3];
        rgb[c] = (1.0f - ay) * top + ay * bottom;
    }
    return vec3(rgb[0], rgb[1], rgb[2]);
#else
    return vec3(SKY_R, SKY_G, SKY_B);
#endif
}

#if WITH_CAUSTICS
vec3 caustic_texel(int index) {
    return vec3(caustic[3 * index], caustic[3 * index + 1], caustic[3 * index + 2]);
}

vec3 caustic_at(float x, float z) {
    precise float u = (x - MAP_X0) / MAP_TEXEL, w = (z - MAP_Z0) / MAP_TEXEL;
    if (!(u >= 0.0f && w >= 0.0f && u < MAP_NX && w < MAP_NZ)) return vec3(0.0f);
    precise float fu = u - 0.5f, fw = w - 0.5f;
    precise float iu = floor(fu), iw = floor(fw);
    precise float au = fu - iu, aw = fw - iw;
    int i0 = clamp(int(iu), 0, MAP_NX - 1), i1 = clamp(int(iu) + 1, 0, MAP_NX - 1);
    int j0 = clamp(int(iw), 0, MAP_NZ - 1), j1 = clamp(int(iw) + 1, 0, MAP_NZ - 1);
    vec3 a = caustic_texel(j0 * MAP_NX + i0), b = caustic_texel(j0 * MAP_NX + i1);
    vec3 c = caustic_texel(j1 * MAP_NX + i0), e = caustic_texel(j1 * MAP_NX + i1);
    precise vec3 bottom = (1.0f - au) * a + au * b, top = (1.0f - au) * c + au * e;
    precise vec3 value = (1.0f - aw) * bottom + aw * top;
    return value;
}
#endif

// Radiance of a lit floor or box point (Tracer::surface); tells the sink its shadow ray.
vec3 shade(Hit hit, vec3 color, inout int shadows, inout Events sink, int level) {
#if UNLIT
    return color;
#elif LIGHT_TYPE == 0
    return vec3(0.0f);
#else
    vec3 n = hit.normal;
    precise real3 origin = hit.position + real(OFFSET) * real3(n);
    precise vec3 irradiance = vec3(0.0f);
    bool visible = false;
#if LIGHT_TYPE == 1
    precise real3 towards = real3(LIGHT_X, LIGHT_Y, LIGHT_Z) - origin;
    vec3 to_light = vec3(towards);
    float distance2 = dot3(to_light, to_light);
    precise float cosine = dot3(n, to_light) / sqrt(distance2);
    if (cosine > 0.0f) {
        ++shadows;
        visible = !occluded(origin, towards, 1.0f);
        if (visible) irradiance = vec3(LIGHT_R, LIGHT_G, LIGHT_B) * (cosine / distance2);
    }
    on_shadow(sink, level, normalize3(to_light), visible);
#else
    vec3 to_light = -vec3(LIGHT_X, LIGHT_Y, LIGHT_Z);
    float cosine = dot3(n, to_light);
    if (cosine > 0.0f) {
        ++shadows;
        visible = !occluded(origin, real3(to_light), INF_F);
        if (visible) irradiance = vec3(LIGHT_R, LIGHT_G, LIGHT_B) * cosine;
    }
    on_shadow(sink, level, to_light, visible);
#endif
#if WITH_CAUSTICS
    if (hit.kind == HIT_FLOOR && hit.normal.y > 0.0f)
        irradiance += caustic_at(float(hit.position.x), float(hit.position.z));
#endif
    precise vec3 radiance = color / PI_F * irradiance;
    return radiance;
#endif
}
