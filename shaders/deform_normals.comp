#version 450
// deform, step 2b (procedural deformers): one thread per welded vertex. The area-weighted normal:
// the sum of its triangles' face normals from step 2a (a gather through the adjacency lists built
// at load, in triangle order, so no atomics and the same sum as the CPU reference).
#extension GL_GOOGLE_include_directive : require
#include "stepmap_shared.h"
#include "deform_shared.h"

layout(local_size_x = STEPMAP_WG_LINEAR) in;

layout(std140, binding = 0) uniform ParamsBlock { DeformParams params; };
layout(std430, binding = 1) readonly buffer FaceNormals { vec4 faceNormals[]; };
layout(std430, binding = 2) readonly buffer AdjacencyStart { uint adjacencyStart[]; };
layout(std430, binding = 3) readonly buffer AdjacencyTriangles { uint adjacencyTriangles[]; };
layout(std430, binding = 4) writeonly buffer WeldedNormals { vec4 weldedNormals[]; };

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= uint(params.counts.x)) return;
    precise vec3 sum = vec3(0.0);
    for (uint e = adjacencyStart[i]; e < adjacencyStart[i + 1u]; ++e) sum = sum + faceNormals[adjacencyTriangles[e]].xyz;
    float len = length(sum);
    weldedNormals[i] = vec4(len > 0.0 ? sum / len : vec3(0.0, 0.0, 1.0), 0.0);
}
