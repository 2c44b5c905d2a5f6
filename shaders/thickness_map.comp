#version 450
// thickness, step 1: the light depth maps. One thread per (triangle, light): the triangle's corners
// projected into the light's map (thicknessMapPoint), and every texel whose centre it covers keeps
// the nearest depth (atomicMin of the non-negative depth's bits). As reference::thicknessMaps.
#extension GL_GOOGLE_include_directive : require
#include "stepmap_shared.h"
#include "thickness_shared.h"

layout(local_size_x = STEPMAP_WG_LINEAR) in;

layout(std140, binding = 0) uniform ThicknessBlock { ThicknessParams params; };
layout(std430, binding = 1) readonly buffer Positions { vec4 positions[]; };
layout(std430, binding = 2) readonly buffer Indices { uint indices[]; };
layout(std430, binding = 3) buffer Maps { uint maps[]; };

void main() {
    uint t = gl_GlobalInvocationID.x;
    int l = int(gl_GlobalInvocationID.y);
    if (t >= uint(params.counts.z) || l >= params.counts.y) return;
    int size = params.counts.x;
    vec4 corner[3];
    for (int k = 0; k < 3; ++k) {
        corner[k] = thicknessMapPoint(params.mapOrigin[l], params.mapU[l], params.mapV[l], params.mapW[l], float(size),
                                      positions[indices[3 * t + uint(k)]].xyz);
        if (corner[k].w == 0.0) return; // behind a point light
    }
    // The texels whose centres the corners' box can hold (clamped first: a corner far outside the map).
    vec2 lo = clamp(min(min(corner[0].xy, corner[1].xy), corner[2].xy), vec2(-1.0), vec2(float(size) + 1.0));
    vec2 hi = clamp(max(max(corner[0].xy, corner[1].xy), corner[2].xy), vec2(-1.0), vec2(float(size) + 1.0));
    ivec2 first = max(ivec2(floor(lo - 0.5)), ivec2(0));
    ivec2 last = min(ivec2(floor(hi - 0.5)) + 1, ivec2(size - 1));
    uint base = uint(l) * uint(size) * uint(size);
    for (int iy = first.y; iy <= last.y; ++iy)
        for (int ix = first.x; ix <= last.x; ++ix) {
            float depth = thicknessTexelDepth(corner[0].xyz, corner[1].xyz, corner[2].xyz, float(ix), float(iy));
            if (depth >= 0.0) atomicMin(maps[base + uint(iy) * uint(size) + uint(ix)], floatBitsToUint(depth));
        }
}
