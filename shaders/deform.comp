#version 450
// deform, step 1: one thread per welded vertex. Writes the deformed position (procedural
// deformer, or morph targets then linear blend skinning) and folds it into the frame's bounds:
// a min/max reduction in shared memory, then one atomic per workgroup and axis.
#extension GL_GOOGLE_include_directive : require
#include "stepmap_shared.h"
#include "deform_shared.h"

layout(local_size_x = STEPMAP_WG_LINEAR) in;
layout(constant_id = 0) const bool ANIMATED = false;

layout(std140, binding = 0) uniform ParamsBlock { DeformParams params; };
layout(std430, binding = 1) readonly buffer Rest { vec4 restPositions[]; };
layout(std430, binding = 2) readonly buffer Skins { Skin skins[]; };
layout(std430, binding = 3) readonly buffer Joints { mat4 jointMatrices[]; };
layout(std430, binding = 4) readonly buffer MorphWeights { float morphWeights[]; };
layout(std430, binding = 5) readonly buffer PositionDeltas { vec4 positionDeltas[]; };
layout(std430, binding = 6) writeonly buffer Welded { vec4 weldedPositions[]; };
layout(std430, binding = 7) buffer BoundsBlock { DeformBounds bounds; };

shared vec3 lowest[STEPMAP_WG_LINEAR];
shared vec3 highest[STEPMAP_WG_LINEAR];

void main() {
    uint i = gl_GlobalInvocationID.x;
    uint lane = gl_LocalInvocationID.x;
    uint count = uint(params.counts.x);
    vec3 p = vec3(0.0);
    bool inRange = i < count;
    if (inRange) {
        p = restPositions[i].xyz;
        if (ANIMATED) {
            uint targets = uint(params.counts.z);
            for (uint k = 0u; k < targets; ++k) {
                precise vec3 moved = p + positionDeltas[k * count + i].xyz * morphWeights[k];
                p = moved;
            }
            Skin s = skins[i];
            mat4 m = blendJoints(jointMatrices[s.joints.x], jointMatrices[s.joints.y], jointMatrices[s.joints.z],
                                 jointMatrices[s.joints.w], s.weights);
            p = transformPoint(m, p);
        } else {
            p = deformProcedural(p, params);
        }
        weldedPositions[i] = vec4(p, 1.0);
    }
    const float big = 3.0e38;
    lowest[lane] = inRange ? p : vec3(big);
    highest[lane] = inRange ? p : vec3(-big);
    barrier();
    for (uint stride = STEPMAP_WG_LINEAR / 2u; stride > 0u; stride >>= 1u) {
        if (lane < stride) {
            lowest[lane] = min(lowest[lane], lowest[lane + stride]);
            highest[lane] = max(highest[lane], highest[lane + stride]);
        }
        barrier();
    }
    if (lane == 0u && gl_WorkGroupID.x * STEPMAP_WG_LINEAR < count) {
        vec3 lo = lowest[0], hi = highest[0];
        atomicMin(bounds.minBits.x, orderedBits(lo.x));
        atomicMin(bounds.minBits.y, orderedBits(lo.y));
        atomicMin(bounds.minBits.z, orderedBits(lo.z));
        atomicMax(bounds.maxBits.x, orderedBits(hi.x));
        atomicMax(bounds.maxBits.y, orderedBits(hi.y));
        atomicMax(bounds.maxBits.z, orderedBits(hi.z));
    }
}
