#version 450
// light, step 2 (eq. 1-2): one thread per voxel. e = lambert sum / area sum; a = -ln(e T), +inf
// where e T = 0 (not a source). Starts the step map: w = a in every channel. Each source adds
// one to the global counter: sources are surface voxels, a few percent of the grid, and
// lavapipe runs a workgroup barrier (a shared-memory count would need two) as a switch through
// every invocation of the group, which cost more than these atomics over the whole grid.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(local_size_x = STEPMAP_WG_LINEAR) in;

layout(std140, binding = 0) uniform GridBlock { GridParams grid; };
layout(std430, binding = 1) readonly buffer Flags { uint flags[]; };
layout(std430, binding = 2) readonly buffer Accum { uvec4 accum[]; };
layout(std430, binding = 3) writeonly buffer SourceDepth { float a[]; };
layout(std430, binding = 4) writeonly buffer StepMap { float w[]; };
layout(std430, binding = 5) buffer Counters { GridCounters counters; };

float fixedToFloat(uint lo, uint hi) { return float(hi) * 4294967296.0 + float(lo); }

void main() {
    uint v = gl_GlobalInvocationID.x;
    ivec3 dims = grid.dims.xyz;
    uint count = uint(dims.x * dims.y * dims.z);
    if (v < count) {
        float depth = uintBitsToFloat(0x7f800000u); // +inf
        if ((flags[v] & STEPMAP_FLAG_SURFACE) != 0u) {
            uvec4 s = accum[v];
            float area = fixedToFloat(s.z, s.w);
            float lambert = fixedToFloat(s.x, s.y);
            float eT = area > 0.0 ? (lambert / area) * grid.light.w : 0.0;
            if (eT > 0.0) {
                depth = -log(eT);
                atomicAdd(counters.voxels.z, 1u);
            }
        }
        a[v] = depth;
        for (int c = 0; c < grid.counts.z; ++c) w[uint(c) * count + v] = depth;
    }
}
