#version 450
// deform, step 2b (procedural deformers): one thread per welded vertex. The area-weighted normal:
// the sum of its triangles' face normals from step 2a (a gather through the adjacency lists built
// at load, in triangle order, so no atomics and the same sum as the CPU reference).
#extension GL_GOOGLE_include_directive : require
#include "stepmap_shared.h"
#include "deform_shared.h"

layout(local_size_x = STEPMAP_WG_LINEAR) in;
// The mesh's render vertices are its welded vertices (passes::weldIsIdentity): also write the
// draw's normals, so deform_draw.comp need not run.
layout(constant_id = 0) const bool WRITE_DRAW = false;

layout(std140, binding = 0) uniform ParamsBlock { DeformParams params; };
// The face normals and the adjacency lists as texel buffers (DeformResources faceNormalTexels,
// adjacencyStartTexels, adjacencyTexels): lavapipe gathers a texel load for all lanes at once.
layout(binding = 1, rgba32f) uniform readonly imageBuffer faceNormals;
layout(binding = 2, r32ui) uniform readonly uimageBuffer adjacencyStart;
layout(binding = 3, r32ui) uniform readonly uimageBuffer adjacencyTriangles;
layout(std430, binding = 4) writeonly buffer WeldedNormals { vec4 weldedNormals[]; };
layout(std430, binding = 5) writeonly buffer DrawNormals { float drawNormals[]; };

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= uint(params.counts.x)) return;
    precise vec3 sum = vec3(0.0);
    // The list's end is read once: as the loop's condition, re-read every round, it cost a fifth
    // of the pass (deform 2.87 -> 2.26 ms, deforming bunny at N = 32).
    uint end = imageLoad(adjacencyStart, int(i) + 1).x;
    for (uint e = imageLoad(adjacencyStart, int(i)).x; e < end; ++e)
        sum = sum + imageLoad(faceNormals, int(imageLoad(adjacencyTriangles, int(e)).x)).xyz;
    float len = length(sum);
    vec3 n = len > 0.0 ? sum / len : vec3(0.0, 0.0, 1.0);
    // Only deform_draw.comp reads the welded normals, and it does not run when this writes the draw's.
    if (!WRITE_DRAW) weldedNormals[i] = vec4(n, 0.0);
    if (WRITE_DRAW) {
        drawNormals[3u * i] = n.x;
        drawNormals[3u * i + 1u] = n.y;
        drawNormals[3u * i + 2u] = n.z;
    }
}
