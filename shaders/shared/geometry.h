// Exact geometric predicates shared by the voxelize/light shaders and the CPU reference, so that
// both classify every voxel identically (same float operations, no FMA contraction).
#ifndef STEPMAP_GEOMETRY_H
#define STEPMAP_GEOMETRY_H

#include "glsl_cpp.h"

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

// --- Triangle / axis-aligned box overlap (Akenine-Moeller 2001, separating axis theorem). ---

SHADER_INLINE bool axisSeparates(vec3 axis, vec3 v0, vec3 v1, vec3 v2, vec3 halfSize) {
    PRECISE float p0 = (axis.x * v0.x + axis.y * v0.y) + axis.z * v0.z;
    PRECISE float p1 = (axis.x * v1.x + axis.y * v1.y) + axis.z * v1.z;
    PRECISE float p2 = (axis.x * v2.x + axis.y * v2.y) + axis.z * v2.z;
    PRECISE float r = (halfSize.x * abs(axis.x) + halfSize.y * abs(axis.y)) + halfSize.z * abs(axis.z);
    float lo = min(p0, min(p1, p2));
    float hi = max(p0, max(p1, p2));
    return lo > r || hi < -r;
}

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

// Does triangle (a, b, c) touch the closed box centre +- halfSize?
SHADER_INLINE bool triangleOverlapsBox(vec3 a, vec3 b, vec3 c, vec3 centre, vec3 halfSize) {
    PRECISE vec3 v0 = a - centre;
    PRECISE vec3 v1 = b - centre;
    PRECISE vec3 v2 = c - centre;
    // The box's own axes.
    vec3 lo = min(v0, min(v1, v2));
    vec3 hi = max(v0, max(v1, v2));
    if (lo.x > halfSize.x || hi.x < -halfSize.x) return false;
    if (lo.y > halfSize.y || hi.y < -halfSize.y) return false;
    if (lo.z > halfSize.z || hi.z < -halfSize.z) return false;
    // A triangle with every vertex strictly inside the box touches it; no other axis can separate
    // them. This is the common case for a small triangle and a voxel grown to twice its edge.
    if (lo.x > -halfSize.x && hi.x < halfSize.x && lo.y > -halfSize.y && hi.y < halfSize.y && lo.z > -halfSize.z &&
        hi.z < halfSize.z)
        return true;
    PRECISE vec3 e0 = v1 - v0;
    PRECISE vec3 e1 = v2 - v1;
    PRECISE vec3 e2 = v0 - v2;
    // The triangle's plane.
    vec3 n = crossPrecise(e0, e1);
    if (axisSeparates(n, v0, v1, v2, halfSize)) return false;
    // The nine edge cross products.
    vec3 ex = vec3(1.0, 0.0, 0.0), ey = vec3(0.0, 1.0, 0.0), ez = vec3(0.0, 0.0, 1.0);
    if (axisSeparates(crossPrecise(ex, e0), v0, v1, v2, halfSize)) return false;
    if (axisSeparates(crossPrecise(ex, e1), v0, v1, v2, halfSize)) return false;
    if (axisSeparates(crossPrecise(ex, e2), v0, v1, v2, halfSize)) return false;
    if (axisSeparates(crossPrecise(ey, e0), v0, v1, v2, halfSize)) return false;
    if (axisSeparates(crossPrecise(ey, e1), v0, v1, v2, halfSize)) return false;
    if (axisSeparates(crossPrecise(ey, e2), v0, v1, v2, halfSize)) return false;
    if (axisSeparates(crossPrecise(ez, e0), v0, v1, v2, halfSize)) return false;
    if (axisSeparates(crossPrecise(ez, e1), v0, v1, v2, halfSize)) return false;
    if (axisSeparates(crossPrecise(ez, e2), v0, v1, v2, halfSize)) return false;
    return true;
}

SHADER_NS_END

#endif
