#version 450
// shade (eq. 6, normalised): one thread per welded vertex. The radiance of the surface voxels
// around the vertex, weighted by the metaball kernel k = exp(-2 r / (sqrt3 h)). A vertex with no
// surface voxel in its 3x3x3 block looks in the 5x5x5 block; with none there it gets 0 and is
// counted as unshaded. Sums run dz, dy, dx (z outermost), as in reference::shade.
// The gather is shade_gather.glsl; the colour channels are a specialization constant.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "common.glsl"

layout(local_size_x = STEPMAP_WG_LINEAR) in;
layout(constant_id = 0) const bool RGB = false;

layout(std140, binding = 0) uniform GridBlock { GridParams grid; };
layout(std430, binding = 1) readonly buffer Positions { vec4 positions[]; };
// Radiance as a texel buffer (FrameResources radianceTexels): lavapipe gathers a texel load for
// all lanes at once. Its sign bit marks the voxels that are not surface voxels (radiance.comp), so
// one load per voxel tells both.
layout(binding = 2, r32f) uniform readonly imageBuffer radiance;
layout(std430, binding = 3) writeonly buffer VertexRadiance { vec4 vertexRadiance[]; };
layout(std430, binding = 4) buffer Counters { GridCounters counters; };

#define SHADE_RADIANCE radiance
#define SHADE_RGB RGB
#include "shade_gather.glsl"

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= uint(grid.counts.y)) return;
    vec3 shaded;
    if (shadeGather(positions[i].xyz, shaded)) {
        vertexRadiance[i] = vec4(shaded, 1.0);
    } else {
        vertexRadiance[i] = vec4(0.0);
        atomicAdd(counters.voxels.w, 1u);
    }
}
