#version 450
// deform, step 2a (procedural deformers): one thread per triangle. Its area-weighted normal
// (faceNormal), computed once here so that step 2b reads it for each of its three vertices.
#extension GL_GOOGLE_include_directive : require
#include "stepmap_shared.h"
#include "deform_shared.h"

layout(local_size_x = STEPMAP_WG_LINEAR) in;

// The welded mesh as texel buffers (FrameResources positionTexels, indexTexels): lavapipe gathers
// a texel load for all lanes at once, where a storage-buffer read is one load per lane.
layout(binding = 0, rgba32f) uniform readonly imageBuffer weldedPositions;
layout(binding = 1, r32ui) uniform readonly uimageBuffer weldedIndices;
layout(std430, binding = 2) writeonly buffer FaceNormals { vec4 faceNormals[]; };
layout(push_constant) uniform Push { uvec4 triangles; }; // x = triangle count

void main() {
    uint t = gl_GlobalInvocationID.x;
    if (t >= triangles.x) return;
    int first = int(3u * t);
    vec3 a = imageLoad(weldedPositions, int(imageLoad(weldedIndices, first).x)).xyz;
    vec3 b = imageLoad(weldedPositions, int(imageLoad(weldedIndices, first + 1).x)).xyz;
    vec3 c = imageLoad(weldedPositions, int(imageLoad(weldedIndices, first + 2).x)).xyz;
    faceNormals[t] = vec4(faceNormal(a, b, c), 0.0);
}
