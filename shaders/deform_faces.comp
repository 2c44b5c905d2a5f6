#version 450
// deform, step 2a (procedural deformers): one thread per triangle. Its area-weighted normal
// (faceNormal), computed once here so that step 2b reads it for each of its three vertices.
#extension GL_GOOGLE_include_directive : require
#include "stepmap_shared.h"
#include "deform_shared.h"

layout(local_size_x = STEPMAP_WG_LINEAR) in;

layout(std430, binding = 0) readonly buffer Welded { vec4 weldedPositions[]; };
layout(std430, binding = 1) readonly buffer Indices { uint weldedIndices[]; };
layout(std430, binding = 2) writeonly buffer FaceNormals { vec4 faceNormals[]; };
layout(push_constant) uniform Push { uvec4 triangles; }; // x = triangle count

void main() {
    uint t = gl_GlobalInvocationID.x;
    if (t >= triangles.x) return;
    vec3 a = weldedPositions[weldedIndices[3u * t]].xyz;
    vec3 b = weldedPositions[weldedIndices[3u * t + 1u]].xyz;
    vec3 c = weldedPositions[weldedIndices[3u * t + 2u]].xyz;
    faceNormals[t] = vec4(faceNormal(a, b, c), 0.0);
}
