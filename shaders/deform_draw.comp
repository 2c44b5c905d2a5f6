#version 450
// deform, step 2: one thread per render vertex. Its position is its welded vertex's (so split
// seams never open); its normal is its own rest normal through the deformer's Jacobian at the
// welded vertex's rest point (procedural, deformProceduralNormal) or its own bind normal plus
// morph deltas through the welded vertex's skinning matrix (animated).
#extension GL_GOOGLE_include_directive : require
#include "stepmap_shared.h"
#include "deform_shared.h"

layout(local_size_x = STEPMAP_WG_LINEAR) in;
layout(constant_id = 0) const bool ANIMATED = false;

layout(std140, binding = 0) uniform ParamsBlock { DeformParams params; };
layout(std430, binding = 1) readonly buffer Welded { vec4 weldedPositions[]; };
layout(std430, binding = 2) readonly buffer WeldIds { uint weldIds[]; };
layout(std430, binding = 3) readonly buffer RestPositions { vec4 restPositions[]; }; // welded rest points
layout(std430, binding = 4) readonly buffer RestNormals { vec4 restNormals[]; };
layout(std430, binding = 5) readonly buffer Skins { Skin skins[]; };
layout(std430, binding = 6) readonly buffer Joints { mat4 jointMatrices[]; };
layout(std430, binding = 7) readonly buffer MorphWeights { float morphWeights[]; };
layout(std430, binding = 8) readonly buffer NormalDeltas { vec4 normalDeltas[]; };
layout(std430, binding = 9) writeonly buffer DrawPositions { float drawPositions[]; };
layout(std430, binding = 10) writeonly buffer DrawNormals { float drawNormals[]; };

void main() {
    uint v = gl_GlobalInvocationID.x;
    uint count = uint(params.counts.y);
    if (v >= count) return;
    uint w = weldIds[v];
    vec3 p = weldedPositions[w].xyz;
    vec3 n = restNormals[v].xyz;
    if (ANIMATED) {
        uint targets = uint(params.counts.z);
        for (uint k = 0u; k < targets; ++k) n += normalDeltas[k * count + v].xyz * morphWeights[k];
        Skin s = skins[w];
        mat4 m = blendJoints(jointMatrices[s.joints.x], jointMatrices[s.joints.y], jointMatrices[s.joints.z],
                             jointMatrices[s.joints.w], s.weights);
        n = transformNormal(m, n);
    } else {
        n = deformProceduralNormal(restPositions[w].xyz, n, params);
    }
    float len = length(n);
    n = len > 0.0 ? n / len : vec3(0.0, 0.0, 1.0);
    drawPositions[3u * v] = p.x;
    drawPositions[3u * v + 1u] = p.y;
    drawPositions[3u * v + 2u] = p.z;
    drawNormals[3u * v] = n.x;
    drawNormals[3u * v + 1u] = n.y;
    drawNormals[3u * v + 2u] = n.z;
}
