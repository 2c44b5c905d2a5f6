#version 450
// light, step 1 (eq. 2 sums): one thread per triangle. Every surface voxel whose box grown to
// twice its edge touches the triangle receives s(t) * max(0, -L.N(t)) (summed over the lights,
// light_shared.h) and s(t), as 64-bit fixed point, so the sums do not depend on thread order. The
// candidate voxels come from the surface bit masks (one word per (x, y) column), so only surface
// voxels are tested: for a triangle whose reach fits 4x4x4 voxels (nearly all of a fine mesh) as
// one 64-bit candidate mask, else column by column.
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

void main() {
    uint t = gl_GlobalInvocationID.x;
    if (t >= uint(grid.counts.x)) return;
    int first = int(3u * t);
    vec3 a = imageLoad(positions, int(imageLoad(indices, first).x)).xyz;
    vec3 b = imageLoad(positions, int(imageLoad(indices, first + 1).x)).xyz;
    vec3 c = imageLoad(positions, int(imageLoad(indices, first + 2).x)).xyz;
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
    float area = length(n) * 0.5;                                 // s(t)
    if (!(area > 0.0)) return;
    ivec3 dims = grid.dims.xyz;
    float h = grid.origin.w;
    float invH = grid.steps.w;
    float scale = STEPMAP_LIGHT_FIXED_SCALE * invH * invH;
    uint64_t lambertFixed = toFixed(lambertTerm, scale);
    uint64_t areaFixed = toFixed(area, scale);
    vec3 lo = min(a, min(b, c));
    vec3 hi = max(a, max(b, c));
    // Voxels whose grown box (centre +- h) can touch the triangle's bounds: centre index i with
    // origin + (i + 0.5) h in [lo - h, hi + h]. The small margin only keeps the range a superset
    // of what the exact test below accepts.
    ivec3 v0 = max(ivec3(ceil((lo - grid.origin.xyz) * invH - 1.5 - 1e-3)), ivec3(0));
    ivec3 v1 = min(ivec3(floor((hi - grid.origin.xyz) * invH + 0.5 + 1e-3)), dims - 1);
    uint words = uint(grid.dims.w);
    TriangleSlabs slabs = setupTriangleSlabs(a, b, c, vec3(h));
    ivec3 span = v1 - v0 + 1;
    if (any(lessThan(span, ivec3(1)))) return;
    if (all(lessThanEqual(span, ivec3(4)))) {
        // The usual case (a triangle smaller than about two voxels): the candidates fit a 4x4x4
        // box, kept as two 32-bit masks (bit dz + 4 dx + 16 dy, dy 0-1 in lo, 2-3 in hi) of its
        // surface voxels. Flat loops over set bits (slab tests, then the atomics of the hits) keep
        // the SIMD lanes of a CPU driver together better than nested loops over columns and words.
        uint lo = 0u, hi = 0u;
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
        uint hitLo = 0u, hitHi = 0u;
        while ((lo | hi) != 0u) {
            bool inLo = lo != 0u;
            uint word = inLo ? lo : hi;
            int bit = findLSB(word);
            if (inLo) lo &= lo - 1u;
            else hi &= hi - 1u;
            ivec3 p = v0 + ivec3((bit >> 2) & 3, (bit >> 4) + (inLo ? 0 : 2), bit & 3);
            if (!slabsContain(slabs, voxelCentre(p, grid))) continue;
            if (inLo) hitLo |= 1u << uint(bit);
            else hitHi |= 1u << uint(bit);
        }
        while ((hitLo | hitHi) != 0u) {
            bool inLo = hitLo != 0u;
            uint word = inLo ? hitLo : hitHi;
            int bit = findLSB(word);
            if (inLo) hitLo &= hitLo - 1u;
            else hitHi &= hitHi - 1u;
            ivec3 p = v0 + ivec3((bit >> 2) & 3, (bit >> 4) + (inLo ? 0 : 2), bit & 3);
            uint v = uint(p.x + dims.x * (p.y + dims.y * p.z));
            if (lambertFixed != 0ul) atomicAdd(accum[2u * v], lambertFixed);
            atomicAdd(accum[2u * v + 1u], areaFixed);
        }
        return;
    }
    // A larger triangle: every column of its reach, every word of the column's surface bits.
    for (int y = v0.y; y <= v1.y; ++y)
        for (int x = v0.x; x <= v1.x; ++x) {
            uint column = uint(x + dims.x * y);
            for (uint w = uint(v0.z) >> 5u; w <= uint(v1.z) >> 5u; ++w) {
                uint bits = surfaceBits(column * words + w) & rangeMask(w, v0.z, v1.z);
                while (bits != 0u) {
                    int z = int(w) * 32 + findLSB(bits);
                    bits &= bits - 1u;
                    if (!slabsContain(slabs, voxelCentre(ivec3(x, y, z), grid))) continue;
                    uint v = column + uint(dims.x * dims.y) * uint(z);
                    if (lambertFixed != 0ul) atomicAdd(accum[2u * v], lambertFixed);
                    atomicAdd(accum[2u * v + 1u], areaFixed);
                }
            }
        }
}
