#version 450
// radiance (eq. 5): I(v) = exp(-w(v)) where w is below the cutoff depth, else 0. One thread per
// voxel and channel.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(local_size_x = STEPMAP_WG_LINEAR) in;

layout(std140, binding = 0) uniform GridBlock { GridParams grid; };
layout(std430, binding = 1) readonly buffer StepMap { float w[]; };
layout(std430, binding = 2) writeonly buffer Radiance { float radiance[]; };

void main() {
    uint i = gl_GlobalInvocationID.x;
    uint count = uint(grid.dims.x * grid.dims.y * grid.dims.z) * uint(grid.counts.z);
    if (i >= count) return;
    float depth = w[i];
    radiance[i] = depth < grid.medium.x ? exp(-depth) : 0.0;
}
