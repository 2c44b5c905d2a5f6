#version 450
// deform, step 2 (procedural deformers): one thread per welded vertex. The area-weighted normal:
// the sum of faceNormal over the vertex's triangles (a gather through the adjacency lists built
// at load, in triangle order, so no atomics and the same sum as the CPU reference).
#extension GL_GOOGLE_include_directive : require
#include "stepmap_shared.h"
#include "deform_shared.h"

layout(local_size_x = STEPMAP_WG_LINEAR) in;

layout(std140, binding = 0) uniform ParamsBlock { DeformParams params; };
layout(std430, binding = 1) readonly buffer Welded { vec4 weldedPositions[]; };
layout(std430, binding = 2) readonly buffer Indices { uint weldedIndices[]; };
layout(std430, binding = 3) readonly buffer AdjacencyStart { uint adjacencyStart[]; };
layout(std430, binding = 4) readonly buffer AdjacencyTriangles { uint adjacencyTriangles[]; };
layout(std430, binding = 5) writeonly buffer WeldedNormals { vec4 weldedNormals[]; };

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= uint(params.counts.x)) return;
    precise vec3 sum = vec3(0.0);
    for (uint e = adjacencyStart[i]; e < adjacencyStart[i + 1u]; ++e) {
        uint t = adjacencyTriangles[e];
        vec3 a = weldedPositions[weldedIndices[3u * t]].xyz;
        vec3 b = weldedPositions[weldedIndices[3u * t + 1u]].xyz;
        vec3 c = weldedPositions[weldedIndices[3u * t + 2u]].xyz;
        sum = sum + faceNormal(a, b, c);
    }
    float len = length(sum);
    weldedNormals[i] = vec4(len > 0.0 ? sum / len : vec3(0.0, 0.0, 1.0), 0.0);
}
