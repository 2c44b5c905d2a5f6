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

// Same float operations as voxelCentre, one axis.
float centreOnAxis(int i, int axis) {
    precise float c = grid.origin[axis] + (float(i) + 0.5) * grid.origin.w;
    return c;
}

// The first column index whose centre is >= lo and the last whose centre is <= hi, on one axis.
// The estimate from a division is within one of the answer; the exact comparisons settle it, so
// the columns searched are exactly those whose centre lies in the triangle's bounding box.
ivec2 columnRange(float lo, float hi, int axis, int count) {
    int first = clamp(int(ceil((lo - grid.origin[axis]) * grid.steps.w - 0.5)), 0, count);
    if (first < count && centreOnAxis(first, axis) < lo) ++first;
    if (first > 0 && centreOnAxis(first - 1, axis) >= lo) --first;
    int last = clamp(int(floor((hi - grid.origin[axis]) * grid.steps.w - 0.5)), -1, count - 1);
    if (last >= 0 && centreOnAxis(last, axis) > hi) --last;
    if (last < count - 1 && centreOnAxis(last + 1, axis) <= hi) ++last;
    return ivec2(first, last);
}

void main() {
    uint t = gl_GlobalInvocationID.x;
    if (t >= uint(grid.counts.x)) return;
    vec3 a = positions[indices[3 * t + 0]].xyz;
    vec3 b = positions[indices[3 * t + 1]].xyz;
    vec3 c = positions[indices[3 * t + 2]].xyz;
    ivec3 dims = grid.dims.xyz;
    vec2 lo = min(a.xy, min(b.xy, c.xy));
    vec2 hi = max(a.xy, max(b.xy, c.xy));
    // Most triangles of a fine mesh contain no column centre at all and stop here.
    ivec2 rx = columnRange(lo.x, hi.x, 0, dims.x);
    ivec2 ry = columnRange(lo.y, hi.y, 1, dims.y);
    uint words = uint(grid.dims.w);
    for (int j = ry.x; j <= ry.y; ++j) {
        for (int i = rx.x; i <= rx.y; ++i) {
            vec3 centre = voxelCentre(ivec3(i, j, 0), grid);
            float num, den;
            if (!columnCrossing(a, b, c, centre.xy, num, den)) continue;
            // First voxel whose centre lies strictly above the crossing.
            float zCross = num / den;
            int k0 = clamp(int(ceil((zCross - grid.origin.z) * grid.steps.w - 0.5)), 0, dims.z);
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
