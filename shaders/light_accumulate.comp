#version 450
// light, step 1 (eq. 2 sums): one or two triangles a thread (PAIRED). Every surface voxel whose
// box grown to twice its edge touches a triangle receives s(t) * max(0, -L.N(t)) (summed over the
// lights, light_shared.h) and s(t), as 64-bit fixed point, so the sums do not depend on thread
// order. The candidate voxels come from the surface bit masks (one word per (x, y) column), so
// only surface voxels are tested: for triangles whose reach fits 4x4x4 voxels (nearly all of a
// fine mesh) as one 64-bit candidate mask, else column by column. In such a box, bit masks built
// from the triangle's bounds accept the voxels whose box covers the triangle's extent on two axes
// (boxMasks), and the other slab tests run only for the rest. Two neighbouring triangles
// whose reach fits one such box together are tested against it in one pass and add their sums
// to each voxel with one pair of atomics.
#extension GL_GOOGLE_include_directive : require
#extension GL_ARB_gpu_shader_int64 : require
#extension GL_EXT_shader_atomic_int64 : require
#include "common.glsl"
#include "geometry.h"
#include "light_shared.h"

layout(local_size_x = STEPMAP_WG_LINEAR) in;

// The lights this shader is compiled for (passes/light.h LightTypes): their number and their
// types, 2 bits each; count -1 is the general loop over lightList. lavapipe runs every branch of
// a shader for every SIMD lane, masked, so the general loop paid for the point and spot lights'
// code (a square root, divisions, the cone) even for one directional light: about a fifth of the
// pass for the deforming bunny at N = 32.
layout(constant_id = STEPMAP_LIGHT_SPEC_COUNT) const int kLightCount = -1;
layout(constant_id = STEPMAP_LIGHT_SPEC_TYPES) const int kLightTypes = 0;
// Two triangles a thread, their sums added together where both touch a voxel, so one pair of
// atomics serves both (passes/light.h LightTypes::pairs). The dispatch has half the threads.
layout(constant_id = STEPMAP_LIGHT_SPEC_PAIRS) const bool PAIRED = false;

layout(std140, binding = 0) uniform GridBlock { GridParams grid; };
// The welded mesh and the surface bits as texel buffers: lavapipe gathers a texel load for all
// lanes at once.
layout(binding = 1, rgba32f) uniform readonly imageBuffer positions;
layout(binding = 2, r32ui) uniform readonly uimageBuffer indices;
layout(binding = 3, r32ui) uniform readonly uimageBuffer surfaceBitTexels;
uint surfaceBits(uint i) { return imageLoad(surfaceBitTexels, int(i)).x; }
layout(std430, binding = 4) buffer Accum { uint64_t accum[]; }; // per voxel: lambert, area
layout(std140, binding = 5) uniform LightBlock { LightList lightList; };

// Fixed point: value / h^2 * STEPMAP_LIGHT_FIXED_SCALE, rounded to the nearest unit.
uint64_t toFixed(float value, float scale) { return uint64_t(floor(value * scale + 0.5)); }

// Bits first..last (clamped to word w's 32 voxels) of word w.
uint rangeMask(uint w, int first, int last) {
    int lo = max(first - int(w) * 32, 0);
    int hi = min(last - int(w) * 32, 31);
    return (~0u << uint(lo)) & (hi >= 31 ? ~0u : (1u << uint(hi + 1)) - 1u);
}

#if STEPMAP_MAX_LIGHTS != 8
#error "main() below unrolls the specialised lights for exactly STEPMAP_MAX_LIGHTS lights"
#endif
// Light l's term of the specialised shader: nothing past kLightCount; the type from kLightTypes.
#define SPECIALISED_LIGHT(l)                                                                        \
    if (kLightCount > l)                                                                            \
    weightedFacing += litFacingOfType(lightList.lights[l], (kLightTypes >> (2 * l)) & 3, a, b, c, n)

// One triangle's inputs to the sums: its corners, its two fixed-point terms, its bounds.
struct Triangle {
    vec3 a, b, c;
    uint64_t lambertFixed, areaFixed;
    bool valid; // a triangle of the mesh with an area
};

Triangle loadTriangle(uint t) {
    Triangle tr;
    tr.valid = t < uint(grid.counts.x);
    int first = int(3u * min(t, uint(grid.counts.x) - 1u));
    tr.a = imageLoad(positions, int(imageLoad(indices, first).x)).xyz;
    tr.b = imageLoad(positions, int(imageLoad(indices, first + 1).x)).xyz;
    tr.c = imageLoad(positions, int(imageLoad(indices, first + 2).x)).xyz;
    vec3 a = tr.a, b = tr.b, c = tr.c;
    vec3 n = crossPrecise(b - a, c - a);
    // s(t) * max(0, -L.N(t)), summed over the lights with their shares and falloffs (eq. 2 per light)
    float weightedFacing = 0.0;
    if (kLightCount < 0) {
        for (int l = 0; l < lightList.count.x; ++l) weightedFacing += litFacing(lightList.lights[l], a, b, c, n);
    } else {
        // Unrolled by hand for the specialised lights, in the loop's order (the same sums).
        SPECIALISED_LIGHT(0);
        SPECIALISED_LIGHT(1);
        SPECIALISED_LIGHT(2);
        SPECIALISED_LIGHT(3);
        SPECIALISED_LIGHT(4);
        SPECIALISED_LIGHT(5);
        SPECIALISED_LIGHT(6);
        SPECIALISED_LIGHT(7);
    }
    float lambertTerm = weightedFacing * 0.5;
    float area = length(n) * 0.5; // s(t)
    tr.valid = tr.valid && area > 0.0;
    float invH = grid.steps.w;
    float scale = STEPMAP_LIGHT_FIXED_SCALE * invH * invH;
    tr.lambertFixed = toFixed(lambertTerm, scale);
    tr.areaFixed = toFixed(area, scale);
    return tr;
}

// Voxels whose grown box (centre +- h) can touch the bounds lo..hi: centre index i with
// origin + (i + 0.5) h in [lo - h, hi + h]. The small margin only keeps the range a superset of
// what the exact slab test accepts.
ivec3 firstCandidate(vec3 lo) { return max(ivec3(ceil((lo - grid.origin.xyz) * grid.steps.w - 1.5 - 1e-3)), ivec3(0)); }
ivec3 lastCandidate(vec3 hi) {
    return min(ivec3(floor((hi - grid.origin.xyz) * grid.steps.w + 0.5 + 1e-3)), grid.dims.xyz - 1);
}

// The surface voxels of the 4x4x4 box at v0 (span clamped to it), as two 32-bit masks: bit
// dz + 4 dx + 16 dy, dy 0-1 in lo, 2-3 in hi.
void candidateMasks(ivec3 v0, ivec3 span, out uint lo, out uint hi) {
    ivec3 dims = grid.dims.xyz;
    uint words = uint(grid.dims.w);
    lo = 0u;
    hi = 0u;
    uint zWord = uint(v0.z) >> 5u, zShift = uint(v0.z) & 31u;
    uint zMask = (1u << uint(span.z)) - 1u;
    bool twoWords = zShift + uint(span.z) > 32u;
    for (int dy = 0; dy < 4; ++dy)
        for (int dx = 0; dx < 4; ++dx) {
            if (dx >= span.x || dy >= span.y) continue;
            uint at = uint(v0.x + dx + dims.x * (v0.y + dy)) * words + zWord;
            uint bits = surfaceBits(at) >> zShift;
            if (twoWords) bits |= surfaceBits(at + 1u) << (32u - zShift);
            bits &= zMask;
            uint shift = uint(4 * dx + 16 * (dy & 1));
            if (dy < 2) lo |= bits << shift;
            else hi |= bits << shift;
        }
}

// Masks over a 4x4x4 box from one bit per position d = 0..3 along one axis (the layout of
// candidateMasks: bit dz + 4 dx + 16 dy, dy 0-1 in the low word, 2-3 in the high).
uint spreadZ(uint m) { return m * 0x11111111u; }
uint spreadX(uint m) {
    uint s = (m & 1u) * 0xFu | (m & 2u) * 0x78u | (m & 4u) * 0x3C0u | (m & 8u) * 0x1E00u;
    return s | (s << 16u);
}
uint spreadYLo(uint m) { return (m & 1u) * 0xFFFFu | (m & 2u) * 0x7FFF8000u; }
uint spreadYHi(uint m) { return spreadYLo(m >> 2u); }

// Which voxels of the 4x4x4 box at v0 slabsContain (geometry.h) decides from the triangle's
// bounds alone: `accept` where the voxel's box reaches the bounds on every axis and covers the
// triangle's extent on two, `test` where it reaches them but the eleven other tests decide.
// The comparisons are slabsContain's, per axis, for the box's four positions along it.
struct BoxMasks {
    uint acceptLo, acceptHi, testLo, testHi;
};

BoxMasks boxMasks(TriangleSlabs s, ivec3 v0) {
    uvec3 bounds = uvec3(0u), covers = uvec3(0u);
    for (int d = 0; d < 4; ++d) {
        vec3 p = voxelCentre(v0 + ivec3(d), grid);
        bounds |= uvec3(slabReaches(s, p)) << uint(d);
        covers |= uvec3(slabCovers(s, p)) << uint(d);
    }
    uint bx = spreadX(bounds.x), bz = spreadZ(bounds.z);
    uint cx = spreadX(covers.x), cz = spreadZ(covers.z);
    uint cyLo = spreadYLo(covers.y), cyHi = spreadYHi(covers.y);
    uint reachLo = bx & bz & spreadYLo(bounds.y), reachHi = bx & bz & spreadYHi(bounds.y);
    uint twoLo = (cx & cz) | (cx & cyLo) | (cz & cyLo);
    uint twoHi = (cx & cz) | (cx & cyHi) | (cz & cyHi);
    BoxMasks m;
    m.acceptLo = reachLo & twoLo;
    m.acceptHi = reachHi & twoHi;
    m.testLo = reachLo & ~twoLo;
    m.testHi = reachHi & ~twoHi;
    return m;
}

void addToVoxel(uint v, uint64_t lambertFixed, uint64_t areaFixed) {
    if (lambertFixed != 0ul) atomicAdd(accum[2u * v], lambertFixed);
    atomicAdd(accum[2u * v + 1u], areaFixed);
}

// Takes the lowest set bit of the candidate masks (lo first, then hi) and returns the voxel it
// stands for in the box at v0; inLo and bit say which bit it was.
ivec3 takeCandidate(ivec3 v0, inout uint lo, inout uint hi, out bool inLo, out int bit) {
    inLo = lo != 0u;
    bit = findLSB(inLo ? lo : hi);
    if (inLo) lo &= lo - 1u;
    else hi &= hi - 1u;
    return v0 + ivec3((bit >> 2) & 3, (bit >> 4) + (inLo ? 0 : 2), bit & 3);
}

// A triangle whose candidates do not fit a 4x4x4 box: every column of its reach, every word of
// the column's surface bits.
void accumulateColumns(Triangle tr, TriangleSlabs slabs, ivec3 v0, ivec3 v1) {
    ivec3 dims = grid.dims.xyz;
    uint words = uint(grid.dims.w);
    for (int y = v0.y; y <= v1.y; ++y)
        for (int x = v0.x; x <= v1.x; ++x) {
            uint column = uint(x + dims.x * y);
            for (uint w = uint(v0.z) >> 5u; w <= uint(v1.z) >> 5u; ++w) {
                uint bits = surfaceBits(column * words + w) & rangeMask(w, v0.z, v1.z);
                while (bits != 0u) {
                    int z = int(w) * 32 + findLSB(bits);
                    bits &= bits - 1u;
                    if (!slabsContain(slabs, voxelCentre(ivec3(x, y, z), grid))) continue;
                    addToVoxel(voxelIndex(ivec3(x, y, z), dims), tr.lambertFixed, tr.areaFixed);
                }
            }
        }
}

bool fitsBox(ivec3 span) { return all(lessThanEqual(span, ivec3(4))) && all(greaterThanEqual(span, ivec3(1))); }

// One triangle a thread (PAIRED false).
void accumulateOneTriangle() {
    uint t = gl_GlobalInvocationID.x;
    if (t >= uint(grid.counts.x)) return;
    Triangle A = loadTriangle(t);
    if (!A.valid) return;
    ivec3 dims = grid.dims.xyz;
    ivec3 v0 = firstCandidate(min(A.a, min(A.b, A.c)));
    ivec3 v1 = lastCandidate(max(A.a, max(A.b, A.c)));
    ivec3 span = v1 - v0 + 1;
    if (any(lessThan(span, ivec3(1)))) return;
    TriangleSlabs slabs = setupTriangleSlabs(A.a, A.b, A.c, vec3(grid.origin.w));
    if (fitsBox(span)) {
        // Flat loops over set bits (slab tests of the candidates the masks leave undecided,
        // then the atomics of the hits) keep the SIMD lanes of a CPU driver together better than
        // nested loops over columns and words.
        uint lo, hi;
        candidateMasks(v0, span, lo, hi);
        BoxMasks m = boxMasks(slabs, v0);
        uint hitLo = lo & m.acceptLo, hitHi = hi & m.acceptHi;
        lo &= m.testLo;
        hi &= m.testHi;
        while ((lo | hi) != 0u) {
            bool inLo;
            int bit;
            ivec3 p = takeCandidate(v0, lo, hi, inLo, bit);
            if (!slabAxesContain(slabs, voxelCentre(p, grid))) continue;
            if (inLo) hitLo |= 1u << uint(bit);
            else hitHi |= 1u << uint(bit);
        }
        while ((hitLo | hitHi) != 0u) {
            bool inLo;
            int bit;
            ivec3 p = takeCandidate(v0, hitLo, hitHi, inLo, bit);
            addToVoxel(voxelIndex(p, dims), A.lambertFixed, A.areaFixed);
        }
        return;
    }
    accumulateColumns(A, slabs, v0, v1);
}

// Two triangles a thread (PAIRED true): the triangles 2i and 2i + 1 of the GPU's triangle order,
// which is spatial (passes::spatialTriangleOrder), so the two usually lie side by side.
void accumulateTrianglePair() {
    uint pair = gl_GlobalInvocationID.x;
    if (2u * pair >= uint(grid.counts.x)) return;
    Triangle A = loadTriangle(2u * pair);
    Triangle B = loadTriangle(2u * pair + 1u);
    ivec3 dims = grid.dims.xyz;
    float h = grid.origin.w;
    vec3 loA = min(A.a, min(A.b, A.c)), hiA = max(A.a, max(A.b, A.c));
    vec3 loB = min(B.a, min(B.b, B.c)), hiB = max(B.a, max(B.b, B.c));
    ivec3 v0A = firstCandidate(loA), v1A = lastCandidate(hiA);
    ivec3 v0B = firstCandidate(loB), v1B = lastCandidate(hiB);
    ivec3 v0U = min(v0A, v0B), v1U = max(v1A, v1B);
    bool smallA = A.valid && fitsBox(v1A - v0A + 1);
    bool smallB = B.valid && fitsBox(v1B - v0B + 1);
    // Both in one 4x4x4 box (the usual case for a fine mesh): one pass over its candidates,
    // one pair of atomics per voxel for both. Else one box each, in two rounds.
    bool together = smallA && smallB && fitsBox(v1U - v0U + 1);
    TriangleSlabs slabsA = setupTriangleSlabs(A.a, A.b, A.c, vec3(h));
    TriangleSlabs slabsB = setupTriangleSlabs(B.a, B.b, B.c, vec3(h));
    int rounds = together ? 1 : 2;
    for (int r = 0; r < rounds; ++r) {
        bool useA = together ? true : (r == 0 && smallA);
        bool useB = together ? true : (r == 1 && smallB);
        ivec3 v0 = together ? v0U : (r == 0 ? v0A : v0B);
        ivec3 v1 = together ? v1U : (r == 0 ? v1A : v1B);
        uint candLo = 0u, candHi = 0u;
        if (useA || useB) candidateMasks(v0, v1 - v0 + 1, candLo, candHi);
        // Accepted from the bounds alone, or to be tested (boxMasks), per triangle.
        BoxMasks mA = boxMasks(slabsA, v0), mB = boxMasks(slabsB, v0);
        uint hitALo = useA ? candLo & mA.acceptLo : 0u, hitAHi = useA ? candHi & mA.acceptHi : 0u;
        uint hitBLo = useB ? candLo & mB.acceptLo : 0u, hitBHi = useB ? candHi & mB.acceptHi : 0u;
        uint testALo = useA ? candLo & mA.testLo : 0u, testAHi = useA ? candHi & mA.testHi : 0u;
        uint testBLo = useB ? candLo & mB.testLo : 0u, testBHi = useB ? candHi & mB.testHi : 0u;
        uint testLo = testALo | testBLo, testHi = testAHi | testBHi;
        while ((testLo | testHi) != 0u) {
            bool inLo;
            int bit;
            ivec3 p = takeCandidate(v0, testLo, testHi, inLo, bit);
            vec3 centre = voxelCentre(p, grid);
            uint one = 1u << uint(bit);
            if (((inLo ? testALo : testAHi) & one) != 0u && slabAxesContain(slabsA, centre)) {
                if (inLo) hitALo |= one;
                else hitAHi |= one;
            }
            if (((inLo ? testBLo : testBHi) & one) != 0u && slabAxesContain(slabsB, centre)) {
                if (inLo) hitBLo |= one;
                else hitBHi |= one;
            }
        }
        // The voxels either triangle touches, each with one pair of atomics for both.
        uint hitLo = hitALo | hitBLo, hitHi = hitAHi | hitBHi;
        while ((hitLo | hitHi) != 0u) {
            bool inLo;
            int bit;
            ivec3 p = takeCandidate(v0, hitLo, hitHi, inLo, bit);
            uint one = 1u << uint(bit);
            bool inA = ((inLo ? hitALo : hitAHi) & one) != 0u;
            bool inB = ((inLo ? hitBLo : hitBHi) & one) != 0u;
            addToVoxel(voxelIndex(p, dims), (inA ? A.lambertFixed : 0ul) + (inB ? B.lambertFixed : 0ul),
                       (inA ? A.areaFixed : 0ul) + (inB ? B.areaFixed : 0ul));
        }
    }
    // Triangles too large for one box (rare in a fine mesh): a loop that no lane enters unless
    // one needs it, since lavapipe runs a skipped branch's code for every lane, masked.
    bool largeA = A.valid && !smallA && all(greaterThanEqual(v1A - v0A + 1, ivec3(1)));
    bool largeB = B.valid && !smallB && all(greaterThanEqual(v1B - v0B + 1, ivec3(1)));
    for (int k = 0; k < ((largeA || largeB) ? 2 : 0); ++k) {
        bool first = k == 0;
        if (first ? largeA : largeB)
            accumulateColumns(first ? A : B, first ? slabsA : slabsB, first ? v0A : v0B, first ? v1A : v1B);
    }
}

void main() {
    if (PAIRED) accumulateTrianglePair();
    else accumulateOneTriangle();
}
