// Exact geometric predicates shared by the voxelize/light shaders and the CPU reference, so that
// both classify every voxel identically (same float operations, no FMA contraction).
#ifndef STEPMAP_GEOMETRY_H
#define STEPMAP_GEOMETRY_H

#include "glsl_cpp.h"

#ifdef __cplusplus
namespace stepmap::shader {
using glm::all;
using glm::any;
using glm::bvec2;
using glm::bvec3;
using glm::bvec4;
using glm::equal;
using glm::greaterThan;
using glm::greaterThanEqual;
using glm::lessThan;
using glm::lessThanEqual;
using glm::notEqual;
} // namespace stepmap::shader
#endif

SHADER_NS_BEGIN

// Twice the signed area of (a, b, p); > 0 when p is left of a->b.
SHADER_INLINE float orient2d(vec2 a, vec2 b, vec2 p) {
    PRECISE float r = (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x);
    return r;
}

// orient2d evaluated with the endpoints in a canonical order, so that the edge a->b of one
// triangle and the edge b->a of its neighbour give exactly opposite values.
SHADER_INLINE float edgeFunction(vec2 a, vec2 b, vec2 p) {
    bool ordered = a.x < b.x || (a.x == b.x && a.y < b.y);
    PRECISE float r = ordered ? orient2d(a, b, p) : -orient2d(b, a, p);
    return r;
}

// Top-left fill rule for a counter-clockwise triangle (y up): a point exactly on an edge belongs
// to the triangle only if the edge is a left edge (going down) or a top edge (horizontal, going
// left). A point on an edge shared by two triangles is then counted exactly once.
SHADER_INLINE bool edgeOwnsBoundary(vec2 a, vec2 b) { return b.y < a.y || (b.y == a.y && b.x < a.x); }

SHADER_INLINE bool edgeCovers(float e, vec2 a, vec2 b) { return e > 0.0 || (e == 0.0 && edgeOwnsBoundary(a, b)); }

// Ray parity test for solid voxelization. Does the column through p (in xy), running along z,
// cross triangle (a, b, c)? If so, returns true with the crossing height as a fraction:
// zNumerator / zDenominator (zDenominator > 0). Degenerate projections never cross. Only columns
// through the triangle's closed xy bounding box can cross (checked first, by comparisons alone),
// so a caller may search exactly the columns whose centres lie in that box.
SHADER_INLINE bool columnCrossing(vec3 a, vec3 b, vec3 c, vec2 p, OUT(float) zNumerator, OUT(float) zDenominator) {
    zNumerator = 0.0;
    zDenominator = 0.0;
    if (p.x < min(a.x, min(b.x, c.x)) || p.x > max(a.x, max(b.x, c.x)) || p.y < min(a.y, min(b.y, c.y)) ||
        p.y > max(a.y, max(b.y, c.y)))
        return false;
    float area = orient2d(vec2(a.x, a.y), vec2(b.x, b.y), vec2(c.x, c.y));
    if (area == 0.0) return false;
    if (area < 0.0) {
        vec3 t = b;
        b = c;
        c = t;
    }
    vec2 a2 = vec2(a.x, a.y), b2 = vec2(b.x, b.y), c2 = vec2(c.x, c.y);
    float wa = edgeFunction(b2, c2, p);
    float wb = edgeFunction(c2, a2, p);
    float wc = edgeFunction(a2, b2, p);
    if (!edgeCovers(wa, b2, c2) || !edgeCovers(wb, c2, a2) || !edgeCovers(wc, a2, b2)) return false;
    PRECISE float den = (wa + wb) + wc;
    if (!(den > 0.0)) return false;
    PRECISE float num = (wa * a.z + wb * b.z) + wc * c.z;
    zNumerator = num;
    zDenominator = den;
    return true;
}

// Is the crossing (num / den, den > 0) strictly below height z? Multiplying instead of dividing
// keeps the comparison exact and identical on both sides.
SHADER_INLINE bool crossingBelow(float zNumerator, float zDenominator, float z) {
    PRECISE float rhs = z * zDenominator;
    return zNumerator < rhs;
}

// Solid voxels of an open mesh from parity tests along z, x and y (bit per voxel; also 32 voxels
// at once as masks). `reliable*` has a voxel's bit set where that voxel's ray along the axis met an
// even number of crossings over its whole length: a ray through a hole misses one and is odd, and
// then its parity is inverted from the hole on. The vote is the majority of the three, except
// where exactly one ray is reliable: then that ray alone decides (two odd rays may both be wrong).
SHADER_INLINE uint voteSolid(uint alongZ, uint alongX, uint alongY, uint reliableZ, uint reliableX, uint reliableY) {
    uint majority = (alongZ & alongX) | (alongZ & alongY) | (alongX & alongY);
    uint onlyZ = reliableZ & ~reliableX & ~reliableY;
    uint onlyX = reliableX & ~reliableZ & ~reliableY;
    uint onlyY = reliableY & ~reliableZ & ~reliableX;
    return (onlyZ & alongZ) | (onlyX & alongX) | (onlyY & alongY) | (~(onlyZ | onlyX | onlyY) & majority);
}

// --- Triangle / axis-aligned box overlap (Akenine-Moeller 2001, separating axis theorem). ---

SHADER_INLINE vec3 crossPrecise(vec3 u, vec3 v) {
    PRECISE vec3 r = vec3(u.y * v.z - u.z * v.y, u.z * v.x - u.x * v.z, u.x * v.y - u.y * v.x);
    return r;
}

// -dot(L, n) in a fixed order: twice s(t) * L.N(t) of eq. (2) with its sign flipped, for
// n = crossPrecise(b - a, c - a). Shared so that the light pass and the reference agree bit for bit
// even where L is nearly perpendicular to n and the sum cancels.
SHADER_INLINE float facingPrecise(vec3 lightDir, vec3 n) {
    PRECISE float r = -((lightDir.x * n.x + lightDir.y * n.y) + lightDir.z * n.z);
    return r;
}

// The triangle grown by a box of half-size `halfSize`, as the 13 slabs of the separating axis
// theorem: a box of that size centred at c touches the (closed) triangle exactly when
// dot(axis, c) lies in every slab [lo, hi]. Set up once per triangle, so that each box costs only
// 13 short dot products: the light pass tests every triangle against several voxels.
// Axes: the box's own three (as bounds), the triangle's normal, and the nine cross products of the
// box axes with the triangle's edges, ex x e = (0, -e.z, e.y), ey x e = (e.z, 0, -e.x),
// ez x e = (-e.y, e.x, 0), written out so no multiplication by zero is done.
struct TriangleSlabs {
    vec3 lo, hi;                  // the triangle's bounds grown by halfSize
    vec3 coverLo, coverHi;        // its upper bounds - halfSize, its lower bounds + halfSize
    vec3 normal;
    vec2 normalSlab;
    vec3 e0, e1, e2;              // edges b - a, c - b, a - c
    vec2 x0, x1, x2, y0, y1, y2, z0, z1, z2; // slabs of ex x e_k, ey x e_k, ez x e_k
};

// Slab [min p - r, max p + r] of three projections p and a radius r.
SHADER_INLINE vec2 slabOf(float p0, float p1, float p2, float r) {
    PRECISE float lo = min(p0, min(p1, p2)) - r;
    PRECISE float hi = max(p0, max(p1, p2)) + r;
    return vec2(lo, hi);
}

SHADER_INLINE bool inSlab(float d, vec2 slab) { return all(bvec2(d >= slab.x, d <= slab.y)); }

// Projections onto the three edge-cross axes of one box axis, for an edge e and a point v.
SHADER_INLINE float onX(vec3 e, vec3 v) { PRECISE float r = e.y * v.z - e.z * v.y; return r; }
SHADER_INLINE float onY(vec3 e, vec3 v) { PRECISE float r = e.z * v.x - e.x * v.z; return r; }
SHADER_INLINE float onZ(vec3 e, vec3 v) { PRECISE float r = e.x * v.y - e.y * v.x; return r; }

SHADER_INLINE TriangleSlabs setupTriangleSlabs(vec3 a, vec3 b, vec3 c, vec3 h) {
    TriangleSlabs s;
    PRECISE vec3 lo = min(a, min(b, c)) - h;
    PRECISE vec3 hi = max(a, max(b, c)) + h;
    s.lo = lo;
    s.hi = hi;
    PRECISE vec3 coverLo = max(a, max(b, c)) - h;
    PRECISE vec3 coverHi = min(a, min(b, c)) + h;
    s.coverLo = coverLo;
    s.coverHi = coverHi;
    PRECISE vec3 e0 = b - a;
    PRECISE vec3 e1 = c - b;
    PRECISE vec3 e2 = a - c;
    s.e0 = e0;
    s.e1 = e1;
    s.e2 = e2;
    vec3 n = crossPrecise(e0, e1);
    s.normal = n;
    PRECISE float pa = (n.x * a.x + n.y * a.y) + n.z * a.z;
    PRECISE float pb = (n.x * b.x + n.y * b.y) + n.z * b.z;
    PRECISE float pc = (n.x * c.x + n.y * c.y) + n.z * c.z;
    PRECISE float rn = (h.x * abs(n.x) + h.y * abs(n.y)) + h.z * abs(n.z);
    s.normalSlab = slabOf(pa, pb, pc, rn);
    PRECISE float r;
    r = h.y * abs(e0.z) + h.z * abs(e0.y);
    s.x0 = slabOf(onX(e0, a), onX(e0, b), onX(e0, c), r);
    r = h.y * abs(e1.z) + h.z * abs(e1.y);
    s.x1 = slabOf(onX(e1, a), onX(e1, b), onX(e1, c), r);
    r = h.y * abs(e2.z) + h.z * abs(e2.y);
    s.x2 = slabOf(onX(e2, a), onX(e2, b), onX(e2, c), r);
    r = h.x * abs(e0.z) + h.z * abs(e0.x);
    s.y0 = slabOf(onY(e0, a), onY(e0, b), onY(e0, c), r);
    r = h.x * abs(e1.z) + h.z * abs(e1.x);
    s.y1 = slabOf(onY(e1, a), onY(e1, b), onY(e1, c), r);
    r = h.x * abs(e2.z) + h.z * abs(e2.x);
    s.y2 = slabOf(onY(e2, a), onY(e2, b), onY(e2, c), r);
    r = h.x * abs(e0.y) + h.y * abs(e0.x);
    s.z0 = slabOf(onZ(e0, a), onZ(e0, b), onZ(e0, c), r);
    r = h.x * abs(e1.y) + h.y * abs(e1.x);
    s.z1 = slabOf(onZ(e1, a), onZ(e1, b), onZ(e1, c), r);
    r = h.x * abs(e2.y) + h.y * abs(e2.x);
    s.z2 = slabOf(onZ(e2, a), onZ(e2, b), onZ(e2, c), r);
    return s;
}

// On which axes does the box centred at p reach the triangle's bounds?
SHADER_INLINE bvec3 slabReaches(TriangleSlabs s, vec3 p) {
    uvec3 outside = uvec3(lessThan(p, s.lo)) | uvec3(greaterThan(p, s.hi));
    return equal(outside, uvec3(0u));
}

// Does it reach them on every axis (the first test of the separating axis theorem)?
SHADER_INLINE bool slabBoundsContain(TriangleSlabs s, vec3 p) { return all(slabReaches(s, p)); }

// On which axes does the box centred at p cover the triangle's whole extent (p - h <= min and
// max <= p + h)?
SHADER_INLINE bvec3 slabCovers(TriangleSlabs s, vec3 p) {
    uvec3 covers = uvec3(greaterThanEqual(p, s.coverLo)) & uvec3(lessThanEqual(p, s.coverHi));
    return notEqual(covers, uvec3(0u));
}

// The separating axis theorem's other eleven tests: the triangle's normal and the nine edge
// cross products. Every test is evaluated and combined without branches: one SIMD pass on a CPU
// driver instead of a chain of short-circuit jumps (the same predicate as a chain of &&).
SHADER_INLINE bool slabAxesContain(TriangleSlabs s, vec3 p) {
    PRECISE float dn = (s.normal.x * p.x + s.normal.y * p.y) + s.normal.z * p.z;
    bvec4 a = bvec4(inSlab(dn, s.normalSlab), inSlab(onX(s.e0, p), s.x0), inSlab(onX(s.e1, p), s.x1), inSlab(onX(s.e2, p), s.x2));
    bvec4 b = bvec4(inSlab(onY(s.e0, p), s.y0), inSlab(onY(s.e1, p), s.y1), inSlab(onY(s.e2, p), s.y2), inSlab(onZ(s.e0, p), s.z0));
    bvec2 c = bvec2(inSlab(onZ(s.e1, p), s.z1), inSlab(onZ(s.e2, p), s.z2));
    return all(bvec3(all(a), all(b), all(c)));
}

// Does the box of the set-up half-size centred at p touch the triangle? It must reach the
// triangle's bounds on every axis. If it also covers the triangle's whole extent on two axes, it
// touches: the triangle's points span an interval of the third axis that meets the box's, and
// all of them lie inside the box on the other two. Else the other eleven tests decide. The light
// pass takes the first two rules from bit masks, for a whole box of voxels at once
// (light_accumulate.comp), and runs the eleven tests only where they decide; this function
// states the whole predicate once, for it and for the CPU reference.
SHADER_INLINE bool slabsContain(TriangleSlabs s, vec3 p) {
    bvec3 covers = slabCovers(s, p);
    bool coversTwo = int(covers.x) + int(covers.y) + int(covers.z) >= 2;
    return all(bvec2(slabBoundsContain(s, p), any(bvec2(coversTwo, slabAxesContain(s, p)))));
}

// Does triangle (a, b, c) touch the closed box centre +- halfSize?
SHADER_INLINE bool triangleOverlapsBox(vec3 a, vec3 b, vec3 c, vec3 centre, vec3 halfSize) {
    return slabsContain(setupTriangleSlabs(a, b, c, halfSize), centre);
}

SHADER_NS_END

#endif
