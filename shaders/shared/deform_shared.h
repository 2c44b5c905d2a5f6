// The deform pass's layouts and its per-vertex arithmetic, shared by shaders/deform*.comp and the
// CPU reference (engine/reference/deform.cpp). Every operation is an IEEE add, multiply or floor
// (no division, no library transcendental), marked PRECISE, so the GPU and the CPU compute
// bit-identical positions; the voxel grid then agrees exactly too.
#ifndef STEPMAP_DEFORM_SHARED_H
#define STEPMAP_DEFORM_SHARED_H

#include "glsl_cpp.h"

#ifdef __cplusplus
namespace stepmap::shader {
using glm::all;
using glm::cross;
using glm::dot;
using glm::floatBitsToUint;
using glm::greaterThan;
using glm::lessThan;
using glm::uintBitsToFloat;
using std::floor;
using glm::floor;
} // namespace stepmap::shader
#endif

SHADER_NS_BEGIN

#define STEPMAP_DEFORM_NONE 0
#define STEPMAP_DEFORM_TWIST 1
#define STEPMAP_DEFORM_BEND 2
#define STEPMAP_DEFORM_BREATHE 3
#define STEPMAP_DEFORM_ANIMATION 4

// Welded vertices per thread of deform.comp (its dispatch has count / this many threads). Each
// workgroup ends with a shared-memory bounds reduction (seven barriers, which lavapipe runs as a
// switch through every invocation), so fewer, fuller workgroups are cheaper: 16 against 4 took
// the deform pass of the twisting bunny from 3.03 to 2.80 ms and the dragon's from 3.72 to 3.30.
#define STEPMAP_DEFORM_VERTICES_PER_THREAD 16

// Ordered-uint encoding of floats for atomicMin/atomicMax bounds (monotonic in the float value).
#define STEPMAP_BOUNDS_MIN_INIT 0xffffffffu
#define STEPMAP_BOUNDS_MAX_INIT 0u

// Per-frame parameters of the deform pass (uniform buffer "deformParams").
struct DeformParams {
    ivec4 counts;        // x = welded vertices, y = render vertices, z = morph targets, w = kind (STEPMAP_DEFORM_*)
    ivec4 axes;          // x = main axis a, y = bend direction axis, z, w = the two axes across a
    vec4 restMin;        // xyz = rest bounds min; w = strength = amplitude * sin(2 pi speed t)
    vec4 restCentre;     // xyz = rest bounds centre; w = bend radius extent[a] / strength (0 if strength is 0)
    vec4 restInvExtent;  // xyz = 1 / rest extent; w = bend curvature strength / extent[a]
    vec4 window;         // xyz = half the grid's size (dims * h / 2); w = voxel size h
    vec4 anchor;         // xyz = the lattice anchor (origin of the grid at rest); w = 1 / h
    ivec4 windowDims;    // xyz = grid dims (the capacity); w unused
};

// One welded vertex's skin (storage buffer "skins"): four joints and their weights.
struct Skin {
    uvec4 joints;
    vec4 weights;
};

// What the bounds reduction leaves for the fit shader, and the fit's verdict for the host.
struct DeformBounds {
    uvec4 minBits;  // xyz = ordered-uint encoded min over the deformed welded vertices
    uvec4 maxBits;  // xyz = encoded max
    vec4 origin;    // xyz = the grid origin the fit chose (w = h); read by the host after the frame
    uvec4 status;   // x = 1 if the deformed bounds did not fit the grid's capacity
};

// sin and cos of x (|x| up to about 1e4): Cody-Waite reduction by pi/2 into [-pi/4, pi/4], then
// Taylor polynomials to x^11 / x^12 (error below 2e-9 there, under float rounding).
SHADER_INLINE vec2 deformSinCos(float x) {
    PRECISE float k = floor(x * 0.636619772f + 0.5f);
    PRECISE float r = (x - k * 1.5703125f) - k * 4.83826794e-4f;
    PRECISE float r2 = r * r;
    PRECISE float s = r + r * r2 * (-0.166666667f + r2 * (0.00833333333f + r2 * (-1.98412698e-4f + r2 * (2.75573192e-6f + r2 * -2.50521084e-8f))));
    PRECISE float c = 1.0f + r2 * (-0.5f + r2 * (0.0416666667f + r2 * (-0.00138888889f + r2 * (2.48015873e-5f + r2 * (-2.75573192e-7f + r2 * 2.08767570e-9f)))));
    int q = int(k - 4.0f * floor(k * 0.25f)); // k mod 4, for negative k too
    if (q == 1) return vec2(c, -s);
    if (q == 2) return vec2(-s, -c);
    if (q == 3) return vec2(-c, s);
    return vec2(s, c);
}

// Component i (0, 1 or 2) of v, and v with component i replaced, by selection: a vector indexed
// with a run-time index is much slower than named components on a CPU Vulkan driver (lavapipe).
SHADER_INLINE float componentOf(vec3 v, int i) { return i == 0 ? v.x : (i == 1 ? v.y : v.z); }
SHADER_INLINE float componentOf(vec4 v, int i) { return i == 0 ? v.x : (i == 1 ? v.y : v.z); }
SHADER_INLINE vec3 withComponent(vec3 v, int i, float x) {
    return vec3(i == 0 ? x : v.x, i == 1 ? x : v.y, i == 2 ? x : v.z);
}

// Position along the main axis, -0.5 at the rest bounds' low end, +0.5 at the high end.
SHADER_INLINE float deformAxisPosition(vec3 p, DeformParams d) {
    int a = d.axes.x;
    PRECISE float h = (componentOf(p, a) - componentOf(d.restMin, a)) * componentOf(d.restInvExtent, a) - 0.5f;
    return h;
}

// Twist: rotation about the main axis (through the rest centre) by strength * h.
SHADER_INLINE vec3 deformTwist(vec3 p, DeformParams d) {
    int b = d.axes.z, c = d.axes.w;
    PRECISE float theta = d.restMin.w * deformAxisPosition(p, d);
    vec2 sc = deformSinCos(theta);
    PRECISE float u = componentOf(p, b) - componentOf(d.restCentre, b);
    PRECISE float v = componentOf(p, c) - componentOf(d.restCentre, c);
    vec3 q = p;
    PRECISE float qb = componentOf(d.restCentre, b) + (u * sc.y - v * sc.x);
    PRECISE float qc = componentOf(d.restCentre, c) + (u * sc.x + v * sc.y);
    q = withComponent(q, b, qb);
    q = withComponent(q, c, qc);
    return q;
}

// Bend: the main axis becomes a circular arc of total angle `strength` (the rest length kept),
// curving towards +axes.y. theta = k v with v the distance along the axis from the centre; small
// angles use the series of sin(theta)/k and (1 - cos(theta))/k, so the bend is smooth through 0.
SHADER_INLINE vec3 deformBend(vec3 p, DeformParams d) {
    int a = d.axes.x, b = d.axes.y;
    PRECISE float v = componentOf(p, a) - componentOf(d.restCentre, a);
    PRECISE float u = componentOf(p, b) - componentOf(d.restCentre, b);
    PRECISE float k = d.restInvExtent.w;
    PRECISE float theta = k * v;
    vec2 sc = deformSinCos(theta);
    PRECISE float t2 = theta * theta;
    PRECISE float arcSin;    // R sin(theta)
    PRECISE float arcCos;    // R (1 - cos(theta))
    if (abs(theta) < 0.25f) {
        arcSin = v * (1.0f + t2 * (-0.166666667f + t2 * (0.00833333333f + t2 * -1.98412698e-4f)));
        arcCos = v * theta * (0.5f + t2 * (-0.0416666667f + t2 * (0.00138888889f + t2 * -2.48015873e-5f)));
    } else {
        arcSin = d.restCentre.w * sc.x;
        arcCos = d.restCentre.w * (1.0f - sc.y);
    }
    vec3 q = p;
    PRECISE float qb = componentOf(d.restCentre, b) + (u * sc.y + arcCos);
    PRECISE float qa = componentOf(d.restCentre, a) + (arcSin - u * sc.x);
    q = withComponent(q, b, qb);
    q = withComponent(q, a, qa);
    return q;
}

// Breathe: the cross-section swells by 1 + strength * (1 - 4 h^2): most in the middle, not at
// the two ends of the main axis.
SHADER_INLINE vec3 deformBreathe(vec3 p, DeformParams d) {
    int b = d.axes.z, c = d.axes.w;
    PRECISE float h = deformAxisPosition(p, d);
    PRECISE float s = 1.0f + d.restMin.w * (1.0f - 4.0f * h * h);
    vec3 q = p;
    PRECISE float qb = componentOf(d.restCentre, b) + (componentOf(p, b) - componentOf(d.restCentre, b)) * s;
    PRECISE float qc = componentOf(d.restCentre, c) + (componentOf(p, c) - componentOf(d.restCentre, c)) * s;
    q = withComponent(q, b, qb);
    q = withComponent(q, c, qc);
    return q;
}

SHADER_INLINE vec3 deformProcedural(vec3 p, DeformParams d) {
    int kind = d.counts.w;
    if (kind == STEPMAP_DEFORM_TWIST) return deformTwist(p, d);
    if (kind == STEPMAP_DEFORM_BEND) return deformBend(p, d);
    if (kind == STEPMAP_DEFORM_BREATHE) return deformBreathe(p, d);
    return p;
}

// The vector with components x, y, z placed on axes a, b and the third axis c (a permutation of
// 0, 1, 2), by selection (see componentOf).
SHADER_INLINE vec3 onAxes(int a, int b, float x, float y, float z) {
    return vec3(a == 0 ? x : (b == 0 ? y : z), a == 1 ? x : (b == 1 ? y : z), a == 2 ? x : (b == 2 ? y : z));
}

// The normal at rest point p with rest normal n after the procedural deformer, not normalised:
// n through the cofactor matrix of the deformer's Jacobian J (det(J) J^-T, as transformNormal does
// for a skinning matrix), so a surface's normals turn with it without being recomputed from its
// triangles. The columns of J are the derivatives of the deformed point along x, y and z:
//   twist   rotation by theta = strength * h about the main axis a; along a the rotated offset
//           also turns, by dtheta/da = strength / extent[a];
//   bend    along a: (cos theta, sin theta) (1 - k u) in the (a, b) plane (u the offset along b,
//           k the curvature), along b: (-sin theta, cos theta); the third axis is unchanged;
//   breathe the cross-section scaled by s(h), and along a its offsets grow by ds/da.
// Where J turns the surface inside out (det < 0, a bend past its centre of curvature) the normal
// is flipped to keep facing outwards.
SHADER_INLINE vec3 deformProceduralNormal(vec3 p, vec3 n, DeformParams d) {
    int kind = d.counts.w;
    if (kind != STEPMAP_DEFORM_TWIST && kind != STEPMAP_DEFORM_BEND && kind != STEPMAP_DEFORM_BREATHE) return n;
    int a = d.axes.x;
    float invA = componentOf(d.restInvExtent, a);
    vec3 ja, jb, jc; // the derivatives along a, b and the third axis c
    int b;
    if (kind == STEPMAP_DEFORM_TWIST) {
        b = d.axes.z;
        int c = d.axes.w;
        vec2 sc = deformSinCos(d.restMin.w * deformAxisPosition(p, d));
        float u = componentOf(p, b) - componentOf(d.restCentre, b);
        float v = componentOf(p, c) - componentOf(d.restCentre, c);
        float turn = d.restMin.w * invA;
        ja = onAxes(a, b, 1.0f, -turn * (u * sc.x + v * sc.y), turn * (u * sc.y - v * sc.x));
        jb = onAxes(a, b, 0.0f, sc.y, sc.x);
        jc = onAxes(a, b, 0.0f, -sc.x, sc.y);
    } else if (kind == STEPMAP_DEFORM_BEND) {
        b = d.axes.y;
        float k = d.restInvExtent.w;
        vec2 sc = deformSinCos(k * (componentOf(p, a) - componentOf(d.restCentre, a)));
        float stretch = 1.0f - k * (componentOf(p, b) - componentOf(d.restCentre, b));
        ja = onAxes(a, b, sc.y * stretch, sc.x * stretch, 0.0f);
        jb = onAxes(a, b, -sc.x, sc.y, 0.0f);
        jc = onAxes(a, b, 0.0f, 0.0f, 1.0f);
    } else {
        b = d.axes.z;
        int c = d.axes.w;
        float h = deformAxisPosition(p, d);
        float s = 1.0f + d.restMin.w * (1.0f - 4.0f * h * h);
        float grow = -8.0f * d.restMin.w * h * invA;
        float u = componentOf(p, b) - componentOf(d.restCentre, b);
        float v = componentOf(p, c) - componentOf(d.restCentre, c);
        ja = onAxes(a, b, 1.0f, u * grow, v * grow);
        jb = onAxes(a, b, 0.0f, s, 0.0f);
        jc = onAxes(a, b, 0.0f, 0.0f, s);
    }
    // The columns in x, y, z order, then the cofactor formula of transformNormal.
    vec3 jx = a == 0 ? ja : (b == 0 ? jb : jc);
    vec3 jy = a == 1 ? ja : (b == 1 ? jb : jc);
    vec3 jz = a == 2 ? ja : (b == 2 ? jb : jc);
    vec3 yz = cross(jy, jz);
    vec3 r = yz * n.x + cross(jz, jx) * n.y + cross(jx, jy) * n.z;
    return dot(jx, yz) < 0.0f ? -r : r;
}

// Linear blend skinning: the weighted sum of four joint matrices.
SHADER_INLINE mat4 blendJoints(mat4 j0, mat4 j1, mat4 j2, mat4 j3, vec4 w) {
    PRECISE mat4 m = ((j0 * w.x + j1 * w.y) + j2 * w.z) + j3 * w.w;
    return m;
}

SHADER_INLINE vec3 transformPoint(mat4 m, vec3 p) {
    PRECISE vec3 r = ((vec3(m[0]) * p.x + vec3(m[1]) * p.y) + vec3(m[2]) * p.z) + vec3(m[3]);
    return r;
}

// Normal through the linear part of m: the cofactor matrix (det(m) * inverse transpose), so
// non-uniform scale is handled; the sign keeps mirrored joints facing out. Not normalised.
SHADER_INLINE vec3 transformNormal(mat4 m, vec3 n) {
    vec3 a = vec3(m[0]), b = vec3(m[1]), c = vec3(m[2]);
    vec3 bc = cross(b, c);
    vec3 r = bc * n.x + cross(c, a) * n.y + cross(a, b) * n.z;
    return dot(a, bc) < 0.0f ? -r : r;
}

// Ordered-uint encoding and decoding of a float (for atomic min/max).
SHADER_INLINE uint orderedBits(float f) {
    uint u = floatBitsToUint(f);
    return (u & 0x80000000u) != 0u ? ~u : (u | 0x80000000u);
}
SHADER_INLINE float orderedFloat(uint u) {
    return uintBitsToFloat((u & 0x80000000u) != 0u ? (u & 0x7fffffffu) : ~u);
}

// The grid follows the object: the capacity-sized grid is centred on the deformed bounds, its
// origin snapped to the lattice of the rest grid (so voxels do not slide over the object as it
// moves, they only change index). Whether it fits: every voxel centre in the outermost layer lies
// outside the bounds, as fitGrid's padding guarantees for a static mesh.
SHADER_INLINE vec3 fitWindowOrigin(vec3 bmin, vec3 bmax, DeformParams d) {
    PRECISE vec3 centre = (bmin + bmax) * 0.5f;
    PRECISE vec3 k = floor((centre - vec3(d.window) - vec3(d.anchor)) * d.anchor.w + 0.5f);
    PRECISE vec3 origin = vec3(d.anchor) + k * d.window.w;
    return origin;
}

SHADER_INLINE bool windowHolds(vec3 bmin, vec3 bmax, vec3 origin, DeformParams d) {
    PRECISE vec3 lo = origin + 0.5f * d.window.w;
    PRECISE vec3 hi = origin + (vec3(d.windowDims) - 0.5f) * d.window.w;
    return all(greaterThan(bmin, lo)) && all(lessThan(bmax, hi));
}

SHADER_NS_END

#ifdef __cplusplus
static_assert(sizeof(stepmap::shader::DeformParams) == 8 * 16);
static_assert(sizeof(stepmap::shader::DeformBounds) == 4 * 16);
static_assert(sizeof(stepmap::shader::Skin) == 2 * 16);
#endif

#endif
