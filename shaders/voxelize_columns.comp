#version 450
// voxelize, step 1: ray parity along +z. One thread per triangle: for every column whose centre
// the triangle's xy projection covers (top-left rule), flip the solid bits of every voxel above
// the crossing. Afterwards a voxel's bit is 1 when an odd number of surfaces lie below its centre.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "geometry.h"

layout(local_size_x = STEPMAP_WG_LINEAR) in;

layout(std140, binding = 0) uniform GridBlock { GridParams grid; };
layout(std430, binding = 1) readonly buffer Positions { vec4 positions[]; };
layout(std430, binding = 2) readonly buffer Indices { uint indices[]; };
layout(std430, binding = 3) buffer ColumnBits { uint columnBits[]; };

void main() {
    uint t = gl_GlobalInvocationID.x;
    if (t >= uint(grid.counts.x)) return;
    vec3 a = positions[indices[3 * t + 0]].xyz;
    vec3 b = positions[indices[3 * t + 1]].xyz;
    vec3 c = positions[indices[3 * t + 2]].xyz;
    ivec3 dims = grid.dims.xyz;
    float h = grid.origin.w;
    float invH = grid.steps.w;
    vec2 lo = min(a.xy, min(b.xy, c.xy));
    vec2 hi = max(a.xy, max(b.xy, c.xy));
    // Conservative column range (one extra on each side); the exact test decides.
    ivec2 i0 = max(ivec2(floor((lo - grid.origin.xy) * invH - 0.5)) - 1, ivec2(0));
    ivec2 i1 = min(ivec2(ceil((hi - grid.origin.xy) * invH - 0.5)) + 1, dims.xy - 1);
    uint words = uint(grid.dims.w);
    for (int j = i0.y; j <= i1.y; ++j) {
        for (int i = i0.x; i <= i1.x; ++i) {
            vec3 centre = voxelCentre(ivec3(i, j, 0), grid);
            float num, den;
            if (!columnCrossing(a, b, c, centre.xy, num, den)) continue;
            // First voxel whose centre lies strictly above the crossing.
            float zCross = num / den;
            int k0 = clamp(int(ceil((zCross - grid.origin.z) * invH - 0.5)), 0, dims.z);
            while (k0 > 0 && crossingBelow(num, den, voxelCentre(ivec3(i, j, k0 - 1), grid).z)) --k0;
            while (k0 < dims.z && !crossingBelow(num, den, voxelCentre(ivec3(i, j, k0), grid).z)) ++k0;
            if (k0 >= dims.z) continue;
            uint base = uint(i + dims.x * j) * words;
            uint w0 = uint(k0) >> 5u;
            atomicXor(columnBits[base + w0], ~0u << (uint(k0) & 31u));
            for (uint w = w0 + 1u; w < words; ++w) atomicXor(columnBits[base + w], ~0u);
        }
    }
}
