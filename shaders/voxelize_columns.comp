#version 450
// voxelize, step 1: ray parity, in two dispatches per ray axis. For every ray whose centre a
// triangle's projection covers (top-left rule), flip the bits of every voxel beyond the crossing.
// Afterwards a voxel's bit is 1 when an odd number of surfaces lie before its centre on its ray.
// Rays run along z for every mesh; an open mesh also gets rays along x and y (push constant), in
// coordinates with the ray axis last (VoxelizePush), for the vote in voxelize_vote.comp.
//
// LISTED false: one thread per STEPMAP_VOXELIZE_TRIANGLES_PER_THREAD triangles keeps only the triangles whose bounds may hold a ray
// centre (for a fine mesh, most triangles hold none) on a list, and counts the list's workgroups for the
// indirect dispatch of LISTED true, one thread per listed triangle, which flips the bits. lavapipe
// runs a loop's body for all 8 SIMD lanes while any lane needs it, so one thread per triangle
// paid the crossing code for nearly every group of 8; the list packs the triangles that need it.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "geometry.h"

layout(local_size_x = STEPMAP_WG_LINEAR) in;

// A storage buffer, not a uniform buffer: see createVoxelizePass (passes/voxelize.cpp).
layout(std430, binding = 0) readonly buffer GridBlock { GridParams grid; };
// The welded mesh as texel buffers: lavapipe gathers a texel load for all lanes at once.
layout(binding = 1, rgba32f) uniform readonly imageBuffer positions;
layout(binding = 2, r32ui) uniform readonly uimageBuffer indices;
layout(std430, binding = 3) buffer RayBits { uint rayBits[]; };
// This ray axis's part of the list buffer: its header (stepmap_shared.h), then the listed triangles.
layout(std430, binding = 4) buffer RayTriangles { RayTriangleHeader header; uint listed[]; };
layout(push_constant) uniform Push { VoxelizePush push; };
layout(constant_id = 0) const bool LISTED = false;

vec3 alongAxis(vec3 p) { return push.axis.x == 0u ? p.yzx : push.axis.x == 1u ? p.zxy : p; }
ivec3 alongAxis(ivec3 p) { return push.axis.x == 0u ? p.yzx : push.axis.x == 1u ? p.zxy : p; }

// Centre of voxel i on an axis with grid origin o: the same float operations as voxelCentre.
float centreAt(float o, int i) {
    precise float c = o + (float(i) + 0.5) * grid.origin.w;
    return c;
}

// The first ray index whose centre is >= lo and the last whose centre is <= hi, on one axis.
// The estimate from a division is within one of the answer; the exact comparisons settle it, so
// the rays searched are exactly those whose centre lies in the triangle's bounding box.
ivec2 rayRange(float lo, float hi, float o, int count) {
    int first = clamp(int(ceil((lo - o) * grid.steps.w - 0.5)), 0, count);
    if (first < count && centreAt(o, first) < lo) ++first;
    if (first > 0 && centreAt(o, first - 1) >= lo) --first;
    int last = clamp(int(floor((hi - o) * grid.steps.w - 0.5)), -1, count - 1);
    if (last >= 0 && centreAt(o, last) > hi) --last;
    if (last < count - 1 && centreAt(o, last + 1) <= hi) ++last;
    return ivec2(first, last);
}

// Puts triangle t on the list when its bounds lo..hi (across the rays) may hold a ray centre: a
// superset of what rayRange finds (the margin of 0.01 ray spacings is far above the rounding of
// these few operations), so every triangle that crosses a ray is listed.
void listIfNearRay(uint t, vec2 lo, vec2 hi, vec2 origin, ivec2 count) {
    vec2 first = max(ceil((lo - origin) * grid.steps.w - 0.5 - 0.01), vec2(0.0));
    vec2 last = min(floor((hi - origin) * grid.steps.w - 0.5 + 0.01), vec2(count - 1));
    if (any(greaterThan(first, last))) return;
    uint slot = atomicAdd(header.value.w, 1u);
    listed[slot] = t;
    // The list's workgroup count, without a pass of its own: each slot that starts a workgroup adds one.
    if (slot % uint(STEPMAP_WG_LINEAR) == 0u) atomicAdd(header.value.x, 1u);
}

// Triangle t's corners, with the ray axis last.
void loadTriangle(uint t, out vec3 a, out vec3 b, out vec3 c) {
    int first = int(3u * t);
    a = alongAxis(imageLoad(positions, int(imageLoad(indices, first).x)).xyz);
    b = alongAxis(imageLoad(positions, int(imageLoad(indices, first + 1).x)).xyz);
    c = alongAxis(imageLoad(positions, int(imageLoad(indices, first + 2).x)).xyz);
}

// LISTED false: lists triangle t if its bounds may hold a ray centre.
void listTriangle(uint t) {
    vec3 a, b, c;
    loadTriangle(t, a, b, c);
    ivec3 dims = alongAxis(grid.dims.xyz);
    vec3 origin = alongAxis(grid.origin.xyz);
    vec2 lo = min(a.xy, min(b.xy, c.xy));
    vec2 hi = max(a.xy, max(b.xy, c.xy));
    listIfNearRay(t, lo, hi, origin.xy, dims.xy);
}

void main() {
    uint t = gl_GlobalInvocationID.x;
    if (!LISTED) {
        // STEPMAP_VOXELIZE_TRIANGLES_PER_THREAD consecutive triangles a thread: lavapipe also
        // pays for each invocation, and this step is only loads and a few comparisons.
        uint count = uint(grid.counts.x);
        for (uint k = 0u; k < uint(STEPMAP_VOXELIZE_TRIANGLES_PER_THREAD); ++k) {
            uint s = t * uint(STEPMAP_VOXELIZE_TRIANGLES_PER_THREAD) + k;
            if (s < count) listTriangle(s);
        }
        return;
    }
    if (t >= header.value.w) return;
    vec3 a, b, c;
    loadTriangle(listed[t], a, b, c);
    ivec3 dims = alongAxis(grid.dims.xyz);
    vec3 origin = alongAxis(grid.origin.xyz);
    vec2 lo = min(a.xy, min(b.xy, c.xy));
    vec2 hi = max(a.xy, max(b.xy, c.xy));
    ivec2 ru = rayRange(lo.x, hi.x, origin.x, dims.x);
    ivec2 rv = rayRange(lo.y, hi.y, origin.y, dims.y);
    uint words = push.axis.y;
    for (int j = rv.x; j <= rv.y; ++j) {
        for (int i = ru.x; i <= ru.y; ++i) {
            vec2 centre = vec2(centreAt(origin.x, i), centreAt(origin.y, j));
            float num, den;
            if (!columnCrossing(a, b, c, centre, num, den)) continue;
            // First voxel whose centre lies strictly beyond the crossing.
            float crossing = num / den;
            int k0 = clamp(int(ceil((crossing - origin.z) * grid.steps.w - 0.5)), 0, dims.z);
            while (k0 > 0 && crossingBelow(num, den, centreAt(origin.z, k0 - 1))) --k0;
            while (k0 < dims.z && !crossingBelow(num, den, centreAt(origin.z, k0))) ++k0;
            if (k0 >= dims.z) continue;
            uint base = uint(i + dims.x * j) * words;
            uint w0 = uint(k0) >> 5u;
            atomicXor(rayBits[base + w0], ~0u << (uint(k0) & 31u));
            for (uint w = w0 + 1u; w < words; ++w) atomicXor(rayBits[base + w], ~0u);
        }
    }
}
