// The volume tracer, the photon map and the single-ray log on the device, OpenCL C 1.2, float.
// This part: the positions' precision, the constants, glm's vector arithmetic and the hit record.
// Reference counterparts: reference/render/tracer.h (precision and origins), common/ray_log.h
// (HitKind).
//
// The program is the files of gpu/cl/kernels/trace/, joined by the build in the order
// gpu/CMakeLists.txt lists (each after the parts it uses, with #line directives): base, volume
// (volume.h, min_max_grid.h), dda (dda.h), cubic_root (iso_intersect.h), ray_log (ray_log.h,
// trace_events.h), mesh_intersect and surface_methods (surface_methods.h, normals.h,
// volume_cast.h, liquid_intersector.h), floor_boxes (embree_scene.h), scene and tracer
// (tracer.h), optics (optics.h), shading (tracer.h's surface), camera (camera.h), photons
// (photon_map.h).
//
// A second implementation of the reference renderer's specification (reference/render:
// tracer.h, dda.h, iso_intersect.h, optics.h, photon_map.h), written for one work-item per pixel
// or per photon: the scene (floor plane, boxes, the liquid's box) is analytic here, with no BVH;
// the recursion of the Whitted tracer is an explicit stack of rays, each carrying the weight
// (throughput) its radiance has in the pixel; the caustic map is splatted with fixed-point
// integer atomics, so its sums do not depend on the order in which photons arrive.
//
// The host prepends the scene as #defines (cl_renderer.cpp, scene_defines):
//   NX NY NZ                      cells of the volume (0 0 0: no liquid)
//   BLOCK BX BY BZ                min/max blocks of BLOCK^3 dual cells per axis
//   ISO VOLUME_ORIGIN_X/Y/Z CELL_SIZE
//   NORMALS_SMOOTH METHOD_CAST CAST_STEP CAST_BISECTION METHOD_MESH MESH_AT MESH_TRIANGLES
//   MAX_DEPTH IOR ABSORPTION_R/G/B WITH_ABSORPTION OFFSET
//   FLOOR_Y FLOOR_X0 FLOOR_X1 FLOOR_Z0 FLOOR_Z1 BOARD_SQUARE BOARD_COLOR0/1_R/G/B
//   OUTSIDE_R/G/B UNLIT BOX_COUNT
//   LIGHT_TYPE (0 none, 1 point, 2 directional) LIGHT_X/Y/Z (position or direction)
//   LIGHT_R/G/B (colour times intensity)
//   SKY_R/G/B WITH_ENV_MAP ENV_W ENV_H
//   WITH_CAUSTICS MAP_X0 MAP_Z0 MAP_TEXEL MAP_NX MAP_NZ
//   CAM_* (position, forward, right, up, tan_half_w, tan_half_h) WIDTH HEIGHT SPP SEED
//   the emitter's constants EMIT_* for the photon kernel
// and the event kinds EV_* of common/ray_log.h (generated, never typed here).

#pragma OPENCL FP_CONTRACT OFF

// Positions between bounces (ray origins, hit points, the floor and box planes) are kept in
// double where the device has doubles, as the reference keeps its scene in double: a ray that
// refracts five times would otherwise carry five float roundings of a point 50 cells from the
// origin. The walk, the roots, normals and optics are float either way.
// LBMTRACE_FLOAT_ONLY (the host's LBMTRACE_CL_FLOAT_ONLY=1) takes the float path on a device
// that has doubles, so that path is tested where there is no device without them.
#if defined(cl_khr_fp64) && !defined(LBMTRACE_FLOAT_ONLY)
#define USE_DOUBLE 1
#else
#define USE_DOUBLE 0
#endif
#if USE_DOUBLE
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
typedef double real;
typedef double3 real3;
#define convert_real3 convert_double3
#else
typedef float real;
typedef float3 real3;
#define convert_real3 convert_float3
#endif

#define PI_F 3.14159265358979f
#define INF_F INFINITY
// tracer.cpp: below this cosine a new origin moves along the normal.
#define MIN_OFFSET_COSINE 0.01f
// iso_intersect.cpp
#define MAX_REFINEMENT_STEPS 100
#define ROOT_TOLERANCE 1e-6f

// ---- vector helpers -------------------------------------------------------------------------
// As glm computes them (the reference's library), not as the built-ins may (fused, or with a
// reciprocal square root of a few ulp): (x + y) + z, sqrt of that, and v * (1 / sqrt).

float dot3(float3 a, float3 b) {
    const float x = a.x * b.x, y = a.y * b.y, z = a.z * b.z;
    return x + y + z;
}
float length3(float3 v) {
    return sqrt(dot3(v, v));
}
float3 normalize3(float3 v) {
    return v * (1.0f / sqrt(dot3(v, v)));
}

// ---- the hit record ------------------------------------------------------------------------

#define HIT_NONE 0
#define HIT_FLOOR 1
#define HIT_BOX 2
#define HIT_LIQUID 3

typedef struct {
    int kind;
    float t;
    real3 position;
    float3 normal;
    int box;
    int inside;  // liquid: the ray started in the liquid
} Hit;
