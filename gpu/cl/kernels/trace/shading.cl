// Shading: the board's squares, the sky (or environment map), the caustic map's irradiance and
// the direct light with its shadow ray. Reference counterparts: reference/render/tracer.h
// (Tracer::surface, the sky), common/caustic_map.h (the map's lookup).

float3 board_color(real x, real z) {
    const real u = x - FLOOR_X0, w = z - FLOOR_Z0;
    if (!(u >= 0.0f && w >= 0.0f && x < FLOOR_X1 && z < FLOOR_Z1))
        return (float3)(OUTSIDE_R, OUTSIDE_G, OUTSIDE_B);
    const long i = (long)floor(u / BOARD_SQUARE), j = (long)floor(w / BOARD_SQUARE);
    if (((i + j) & 1) == 0) return (float3)(BOARD_COLOR0_R, BOARD_COLOR0_G, BOARD_COLOR0_B);
    return (float3)(BOARD_COLOR1_R, BOARD_COLOR1_G, BOARD_COLOR1_B);
}

float3 sky(__global const float* env, float3 direction) {
#if WITH_ENV_MAP
    const float3 d = normalize3(direction);
    const float u = 0.5f + atan2(d.x, -d.z) / (2.0f * PI_F);
    const float vv = acos(clamp(d.y, -1.0f, 1.0f)) / PI_F;
    const float x = u * ENV_W - 0.5f, y = vv * ENV_H - 0.5f;
    const float fx = floor(x), fy = floor(y);
    const float ax = x - fx, ay = y - fy;
    const int x0 = (int)fx, y0 = (int)fy;
    float3 out;
    float rgb[3];
    for (int c = 0; c < 3; ++c) {
        float s[4];
        for (int n = 0; n < 4; ++n) {
            int px = x0 + (n & 1), py = y0 + (n >> 1);
            px = ((px % ENV_W) + ENV_W) % ENV_W;
            py = clamp(py, 0, ENV_H - 1);
            s[n] = env[3 * (px + ENV_W * py) + c];
        }
        const float top = (1 - ax) * s[0] + ax * s[1], bottom = (1 - ax) * s[2] + ax * s[3];
        rgb[c] = (1 - ay) * top + ay * bottom;
    }
    out = (float3)(rgb[0], rgb[1], rgb[2]);
    return out;
#else
    return (float3)(SKY_R, SKY_G, SKY_B);
#endif
}

#if WITH_CAUSTICS
float3 caustic_at(__global const float* map, float x, float z) {
    const float u = (x - MAP_X0) / MAP_TEXEL, w = (z - MAP_Z0) / MAP_TEXEL;
    if (!(u >= 0.0f && w >= 0.0f && u < MAP_NX && w < MAP_NZ)) return (float3)(0.0f);
    const float fu = u - 0.5f, fw = w - 0.5f;
    const float iu = floor(fu), iw = floor(fw);
    const float au = fu - iu, aw = fw - iw;
    const int i0 = clamp((int)iu, 0, MAP_NX - 1), i1 = clamp((int)iu + 1, 0, MAP_NX - 1);
    const int j0 = clamp((int)iw, 0, MAP_NZ - 1), j1 = clamp((int)iw + 1, 0, MAP_NZ - 1);
    const float3 a = vload3(j0 * MAP_NX + i0, map), b = vload3(j0 * MAP_NX + i1, map);
    const float3 c = vload3(j1 * MAP_NX + i0, map), e = vload3(j1 * MAP_NX + i1, map);
    const float3 bottom = (1 - au) * a + au * b, top = (1 - au) * c + au * e;
    return (1 - aw) * bottom + aw * top;
}
#endif

// Radiance of a lit floor or box point (Tracer::surface); tells the sink its shadow ray.
float3 shade(__global const float* v, __global const float2* ranges, __global const float* boxes,
             __global const float* map, const Hit* hit, float3 color, int* shadows, Events* sink,
             int level) {
#if UNLIT
    return color;
#elif LIGHT_TYPE == 0
    return (float3)(0.0f);
#else
    const float3 n = hit->normal;
    const real3 origin = hit->position + (real)OFFSET * convert_real3(n);
    float3 irradiance = (float3)(0.0f);
    bool visible = false;
#if LIGHT_TYPE == 1
    const real3 towards = (real3)(LIGHT_X, LIGHT_Y, LIGHT_Z) - origin;
    const float3 to_light = convert_float3(towards);
    const float distance2 = dot3(to_light, to_light);
    const float cosine = dot3(n, to_light) / sqrt(distance2);
    if (cosine > 0.0f) {
        ++*shadows;
        visible = !occluded(v, ranges, boxes, origin, towards, 1.0f);
        if (visible) irradiance = (float3)(LIGHT_R, LIGHT_G, LIGHT_B) * (cosine / distance2);
    }
    on_shadow(sink, level, normalize3(to_light), visible);
#else
    const float3 to_light = -(float3)(LIGHT_X, LIGHT_Y, LIGHT_Z);
    const float cosine = dot3(n, to_light);
    if (cosine > 0.0f) {
        ++*shadows;
        visible = !occluded(v, ranges, boxes, origin, convert_real3(to_light), INF_F);
        if (visible) irradiance = (float3)(LIGHT_R, LIGHT_G, LIGHT_B) * cosine;
    }
    on_shadow(sink, level, to_light, visible);
#endif
#if WITH_CAUSTICS
    if (hit->kind == HIT_FLOOR && hit->normal.y > 0.0f)
        irradiance += caustic_at(map, (float)hit->position.x, (float)hit->position.z);
#endif
    return color / PI_F * irradiance;
#endif
}
