#version 450
// deform, step 1: STEPMAP_DEFORM_VERTICES_PER_THREAD welded vertices per thread. Writes the
// deformed positions (procedural deformer, or morph targets then linear blend skinning) and folds
// them into the frame's bounds: a min/max reduction in shared memory, then one atomic per
// workgroup and axis. With WRITE_DRAW it also writes the draw's positions and normals (each rest
// normal through the deformer's Jacobian, deformProceduralNormal).
#extension GL_GOOGLE_include_directive : require
#include "stepmap_shared.h"
#include "deform_shared.h"

layout(local_size_x = STEPMAP_WG_LINEAR) in;
layout(constant_id = 0) const bool ANIMATED = false;
// The mesh's render vertices are its welded vertices (passes::weldIsIdentity), procedural
// deformers: also write the draw's positions and normals, so deform_draw.comp need not run.
layout(constant_id = 1) const bool WRITE_DRAW = false;

layout(std140, binding = 0) uniform ParamsBlock { DeformParams params; };
// Rest (or bind) positions as a texel buffer (DeformResources restPositionTexels): lavapipe gathers
// a texel load for all lanes at once.
layout(binding = 1, rgba32f) uniform readonly imageBuffer restPositions;
layout(std430, binding = 2) readonly buffer Skins { Skin skins[]; };
layout(std430, binding = 3) readonly buffer Joints { mat4 jointMatrices[]; };
layout(std430, binding = 4) readonly buffer MorphWeights { float morphWeights[]; };
layout(std430, binding = 5) readonly buffer PositionDeltas { vec4 positionDeltas[]; };
layout(std430, binding = 6) writeonly buffer Welded { vec4 weldedPositions[]; };
layout(std430, binding = 7) buffer BoundsBlock { DeformBounds bounds; };
layout(std430, binding = 8) writeonly buffer DrawPositions { float drawPositions[]; };
// Rest normals per render vertex (DeformResources restNormalTexels) and the draw's normals: WRITE_DRAW only.
layout(binding = 9, rgba32f) uniform readonly imageBuffer restNormals;
layout(std430, binding = 10) writeonly buffer DrawNormals { float drawNormals[]; };

shared vec3 lowest[STEPMAP_WG_LINEAR];
shared vec3 highest[STEPMAP_WG_LINEAR];

// Welded vertex i, at rest (or bind) point p, deformed.
vec3 deformVertex(uint i, uint count, vec3 p) {
    if (ANIMATED) {
        uint targets = uint(params.counts.z);
        for (uint k = 0u; k < targets; ++k) {
            precise vec3 moved = p + positionDeltas[k * count + i].xyz * morphWeights[k];
            p = moved;
        }
        Skin s = skins[i];
        mat4 m = blendJoints(jointMatrices[s.joints.x], jointMatrices[s.joints.y], jointMatrices[s.joints.z],
                             jointMatrices[s.joints.w], s.weights);
        return transformPoint(m, p);
    }
    return deformProcedural(p, params);
}

void main() {
    uint lane = gl_LocalInvocationID.x;
    uint count = uint(params.counts.x);
    // STEPMAP_DEFORM_VERTICES_PER_THREAD vertices per thread, a workgroup's width apart, so that a
    // workgroup's one reduction (and its barriers) covers that many more vertices.
    uint first = gl_WorkGroupID.x * uint(STEPMAP_WG_LINEAR * STEPMAP_DEFORM_VERTICES_PER_THREAD) + lane;
    const float big = 3.0e38;
    vec3 lo = vec3(big), hi = vec3(-big);
    for (uint k = 0u; k < uint(STEPMAP_DEFORM_VERTICES_PER_THREAD); ++k) {
        uint i = first + k * uint(STEPMAP_WG_LINEAR);
        if (i >= count) break;
        vec3 rest = imageLoad(restPositions, int(i)).xyz;
        vec3 p = deformVertex(i, count, rest);
        weldedPositions[i] = vec4(p, 1.0);
        if (WRITE_DRAW) {
            drawPositions[3u * i] = p.x;
            drawPositions[3u * i + 1u] = p.y;
            drawPositions[3u * i + 2u] = p.z;
            vec3 n = deformProceduralNormal(rest, imageLoad(restNormals, int(i)).xyz, params);
            float len = length(n);
            n = len > 0.0 ? n / len : vec3(0.0, 0.0, 1.0);
            drawNormals[3u * i] = n.x;
            drawNormals[3u * i + 1u] = n.y;
            drawNormals[3u * i + 2u] = n.z;
        }
        lo = min(lo, p);
        hi = max(hi, p);
    }
    lowest[lane] = lo;
    highest[lane] = hi;
    barrier();
    for (uint stride = STEPMAP_WG_LINEAR / 2u; stride > 0u; stride >>= 1u) {
        if (lane < stride) {
            lowest[lane] = min(lowest[lane], lowest[lane + stride]);
            highest[lane] = max(highest[lane], highest[lane + stride]);
        }
        barrier();
    }
    if (lane == 0u && first < count) {
        vec3 l = lowest[0], h = highest[0];
        atomicMin(bounds.minBits.x, orderedBits(l.x));
        atomicMin(bounds.minBits.y, orderedBits(l.y));
        atomicMin(bounds.minBits.z, orderedBits(l.z));
        atomicMax(bounds.maxBits.x, orderedBits(h.x));
        atomicMax(bounds.maxBits.y, orderedBits(h.y));
        atomicMax(bounds.maxBits.z, orderedBits(h.z));
    }
}
