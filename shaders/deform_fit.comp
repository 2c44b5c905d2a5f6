#version 450
// deform, step 4: one thread. The grid follows the object: centre the capacity-sized grid on the
// frame's deformed bounds, snapped to the rest grid's lattice (fitWindowOrigin), and write its
// origin into the GridParams every later pass reads, so no host round trip is needed. Flags a
// frame whose bounds do not fit (the renderer then re-creates a larger grid).
#extension GL_GOOGLE_include_directive : require
#include "stepmap_shared.h"
#include "deform_shared.h"

layout(local_size_x = 1) in;

layout(std140, binding = 0) uniform ParamsBlock { DeformParams params; };
layout(std430, binding = 1) buffer BoundsBlock { DeformBounds bounds; };
layout(std430, binding = 2) buffer GridBlock { GridParams grid; };

void main() {
    vec3 lo = vec3(orderedFloat(bounds.minBits.x), orderedFloat(bounds.minBits.y), orderedFloat(bounds.minBits.z));
    vec3 hi = vec3(orderedFloat(bounds.maxBits.x), orderedFloat(bounds.maxBits.y), orderedFloat(bounds.maxBits.z));
    vec3 origin = fitWindowOrigin(lo, hi, params);
    bool fits = windowHolds(lo, hi, origin, params) && all(equal(lo, lo)) && all(equal(hi, hi));
    grid.origin.xyz = origin;
    bounds.origin = vec4(origin, params.window.w);
    bounds.status = uvec4(fits ? 0u : 1u, 0u, 0u, 0u);
}
