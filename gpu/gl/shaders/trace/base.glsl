// GLSL translation of gpu/cl/kernels/trace/base.cl: the positions' precision, the constants,
// glm's vector arithmetic, the OpenCL built-ins GLSL lacks, and the hit record.
//
// The program is the parts of gpu/gl/shaders/trace/, in the order of the OpenCL parts, then one
// entry shader (gpu/gl/shaders/*.comp); the host prepends `#version 450`, the extension lines
// and the same scene #defines as for OpenCL (base.cl's header lists them), written in GLSL
// syntax. The parts hold no main and no #extension (Mesa refuses one after the first token).
// What differs from the OpenCL program, and why, is listed in gpu/gl/shaders/README.md.
//
// Differs from base.cl: no FP_CONTRACT pragma exists in GLSL, so every float value the CL
// computes unfused is held in a `precise` variable (no fma, no reassociation); `real` and `real3`
// are macros (GLSL has no typedef); doubles are core in GLSL 4.50, so USE_DOUBLE is 1 unless
// LBMTRACE_FLOAT_ONLY is defined; fmin, fmax, copysign, isfinite and atan2 are spelled out with
// the OpenCL semantics the GLSL built-ins leave undefined (NaN operands, atan of (0, 0)).

#ifndef LBMTRACE_FLOAT_ONLY
#define USE_DOUBLE 1
#else
#define USE_DOUBLE 0
#endif
#if USE_DOUBLE
#define real double
#define real3 dvec3
#else
#define real float
#define real3 vec3
#endif

#define PI_F 3.14159265358979f
#define INF_F uintBitsToFloat(0x7f800000u)

// ---- the loop guard -------------------------------------------------------------------------
// Mesa's llvmpipe ends every loop once a SIMD vector of invocations has run 65535 loop
// iterations, all its loops together (gallivm's LP_MAX_TGSI_LOOP_ITERATIONS, one counter shared
// by every loop of the shader, counting the vector's iterations: GlAdapter's tests show two
// lanes of one vector cut short together, neither at 65535): the rest of a long path is then
// silently not traced. Where the host defines LOOP_GUARD (on llvmpipe) every loop iteration is
// counted per invocation (LOOP_TICK opens every loop body of these files; the driver does not
// count loops it unrolls), and each invocation adds its count to its vector's (LOOP_LANES
// consecutive invocations share a vector; the host: the renderer's vector bits / 32);
// loop_guard[1] keeps the largest sum, a figure. That sum is not a bound of the driver's count:
// a pass in which no lane runs the body still counts for the driver (a loop that ends at its
// first test, a loop in a branch that no lane takes, a nested loop in its outer loop's last
// pass; GlAdapter's tests: an outer loop of 40000 around an inner loop of zero trips is cut at
// 32768, its lane's sum 32768), and where all 8 lanes work it is far above it. So
// report_loop_ticks() ends with a sentinel, a loop of loop_guard[2] iterations (2, a count the
// compiler cannot see): once the driver's count has run out every later loop of the vector
// stops after its first pass, the sentinel too, and its invocations are counted in
// loop_guard[0], so the host refuses the result instead of returning it. The count never grows
// back, so every cut is seen; it errs only on the safe side (a vector within 3 of the limit when
// the sentinel starts). The sum, refused on at 65534 before, refused frames the driver had run
// whole (the cast at 128^3 and 512 x 512: with the sentinel alone it matches the OpenCL frame
// to 3.6e-7); it is refused on only where LOOP_LIMIT > 0, a lowered limit for a test. Every
// entry that reports calls loop_guard_start() first, where all its invocations are. No
// barrier() orders a vector's zeroing before its invocations' sums: llvmpipe runs the
// invocations of a vector in lockstep (and the vectors of a group one after another, as long
// as the shader has no barrier), so the zeroing comes first; with a barrier llvmpipe builds the
// shader as a coroutine, and the frame took 236 against 196 ms.
#if defined(LOOP_GUARD) && LOOP_GUARD
int g_loop_ticks = 0;
#define LOOP_TICK (++g_loop_ticks)
// n iterations of a loop the shader does without looping (the count the loop would add).
#define LOOP_TICKS(n) (g_loop_ticks += (n))
layout(std430, binding = 16) buffer LoopGuardBuffer {
    uint loop_guard[];
};
shared uint g_vector_ticks[64];  // per vector of the work group (at most 64 invocations)
void loop_guard_start() {
    g_vector_ticks[gl_LocalInvocationIndex / uint(LOOP_LANES)] = 0u;
}
void report_loop_ticks() {
    uint ticks = uint(g_loop_ticks);
    uint vector_ticks =
        atomicAdd(g_vector_ticks[gl_LocalInvocationIndex / uint(LOOP_LANES)], ticks) + ticks;
    atomicMax(loop_guard[1], vector_ticks);
    uint sentinel = 0u;
    for (uint i = 0u; i < loop_guard[2]; ++i) ++sentinel;
    bool cut = sentinel != loop_guard[2];
#if LOOP_LIMIT > 0
    cut = cut || vector_ticks >= uint(LOOP_LIMIT);  // a lowered limit, for a test
#endif
    if (cut) atomicAdd(loop_guard[0], 1u);
}
#else
#define LOOP_TICK
#define LOOP_TICKS(n)
void loop_guard_start() {}
void report_loop_ticks() {}
#endif
#define FLT_EPSILON 1.1920928955078125e-7f
// tracer.cpp: below this cosine a new origin moves along the normal.
#define MIN_OFFSET_COSINE 0.01f
// iso_intersect.cpp
#define MAX_REFINEMENT_STEPS 100
#define ROOT_TOLERANCE 1e-6f

// ---- OpenCL built-ins -----------------------------------------------------------------------
// GLSL's min and max are undefined for a NaN operand; OpenCL's fmin and fmax return the other
// operand. These keep OpenCL's rule (a NaN reaches them only from a degenerate ray).

float cl_fmin(float a, float b) {
    return (b < a || isnan(a)) ? b : a;
}
float cl_fmax(float a, float b) {
    return (b > a || isnan(a)) ? b : a;
}
#if USE_DOUBLE
double cl_fmin(double a, double b) {
    return (b < a || isnan(a)) ? b : a;
}
double cl_fmax(double a, double b) {
    return (b > a || isnan(a)) ? b : a;
}
#endif

float cl_copysign(float magnitude, float sign) {
    return uintBitsToFloat((floatBitsToUint(magnitude) & 0x7fffffffu) |
                           (floatBitsToUint(sign) & 0x80000000u));
}

bool cl_isfinite(float x) {
    return !isnan(x) && !isinf(x);
}

// atan2 as C99 defines it at the origin, where GLSL's atan(y, x) is undefined: +-0 for x = +0,
// +-pi for x = -0, the sign of y.
float cl_atan2(float y, float x) {
    if (y == 0.0f && x == 0.0f)
        return (floatBitsToUint(x) & 0x80000000u) != 0u ? cl_copysign(PI_F, y) : y;
    return atan(y, x);
}

// ---- vector helpers -------------------------------------------------------------------------
// As glm computes them (the reference's library), not as the built-ins may (fused, or with a
// reciprocal square root of a few ulp): (x + y) + z, sqrt of that, and v * (1 / sqrt).

float dot3(vec3 a, vec3 b) {
    precise float x = a.x * b.x, y = a.y * b.y, z = a.z * b.z;
    precise float sum = x + y + z;
    return sum;
}
float length3(vec3 v) {
    precise float norm = sqrt(dot3(v, v));
    return norm;
}
vec3 normalize3(vec3 v) {
    precise float inverse = 1.0f / sqrt(dot3(v, v));
    precise vec3 unit = v * inverse;
    return unit;
}

// ---- the hit record ------------------------------------------------------------------------

#define HIT_NONE 0
#define HIT_FLOOR 1
#define HIT_BOX 2
#define HIT_LIQUID 3

struct Hit {
    int kind;
    float t;
    real3 position;
    vec3 normal;
    int box;
    int inside;  // liquid: the ray started in the liquid
};
