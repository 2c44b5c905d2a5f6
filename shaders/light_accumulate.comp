#version 450
// light, step 1 (eq. 2 sums): one thread per triangle. Every surface voxel whose box grown to
// twice its edge touches the triangle receives s(t) * max(0, -L.N(t)) and s(t), as 64-bit fixed
// point (two uints with carry) so the sums do not depend on thread order.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "geometry.h"

layout(local_size_x = STEPMAP_WG_LINEAR) in;

layout(std140, binding = 0) uniform GridBlock { GridParams grid; };
layout(std430, binding = 1) readonly buffer Positions { vec4 positions[]; };
layout(std430, binding = 2) readonly buffer Indices { uint indices[]; };
layout(std430, binding = 3) readonly buffer Flags { uint flags[]; };
layout(std430, binding = 4) buffer Accum { uvec4 accum[]; }; // lambert lo, hi, area lo, hi

// Fixed point: value / h^2 * STEPMAP_LIGHT_FIXED_SCALE, rounded to the nearest unit.
void addFixed(uint slot, uint lane, float value, float scale) {
    float f = floor(value * scale + 0.5);
    float hiF = floor(f / 4294967296.0);
    uint hi = uint(hiF);
    uint lo = uint(f - hiF * 4294967296.0);
    uint old = lane == 0u ? atomicAdd(accum[slot].x, lo) : atomicAdd(accum[slot].z, lo);
    uint carry = (old + lo < old) ? 1u : 0u;
    if (hi + carry != 0u) {
        if (lane == 0u) atomicAdd(accum[slot].y, hi + carry);
        else atomicAdd(accum[slot].w, hi + carry);
    }
}

void main() {
    uint t = gl_GlobalInvocationID.x;
    if (t >= uint(grid.counts.x)) return;
    vec3 a = positions[indices[3 * t + 0]].xyz;
    vec3 b = positions[indices[3 * t + 1]].xyz;
    vec3 c = positions[indices[3 * t + 2]].xyz;
    vec3 n = crossPrecise(b - a, c - a);
    float lambertTerm = max(0.0, facingPrecise(grid.light.xyz, n)) * 0.5; // s(t) * max(0, -L.N(t))
    float area = length(n) * 0.5;                                 // s(t)
    if (!(area > 0.0)) return;
    ivec3 dims = grid.dims.xyz;
    float h = grid.origin.w;
    float invH = grid.steps.w;
    float scale = STEPMAP_LIGHT_FIXED_SCALE * invH * invH;
    vec3 lo = min(a, min(b, c));
    vec3 hi = max(a, max(b, c));
    // Voxels whose grown box (centre +- h) can touch the triangle's bounds: centre index i with
    // origin + (i + 0.5) h in [lo - h, hi + h]. The small margin only keeps the range a superset
    // of what the exact test below accepts.
    ivec3 v0 = max(ivec3(ceil((lo - grid.origin.xyz) * invH - 1.5 - 1e-3)), ivec3(0));
    ivec3 v1 = min(ivec3(floor((hi - grid.origin.xyz) * invH + 0.5 + 1e-3)), dims - 1);
    for (int z = v0.z; z <= v1.z; ++z)
        for (int y = v0.y; y <= v1.y; ++y)
            for (int x = v0.x; x <= v1.x; ++x) {
                uint v = voxelIndex(ivec3(x, y, z), dims);
                if ((flags[v] & STEPMAP_FLAG_SURFACE) == 0u) continue;
                if (!triangleOverlapsBox(a, b, c, voxelCentre(ivec3(x, y, z), grid), vec3(h))) continue;
                if (lambertTerm > 0.0) addFixed(v, 0u, lambertTerm, scale);
                addFixed(v, 1u, area, scale);
            }
}
