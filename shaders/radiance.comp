#version 450
// radiance (eq. 5): I(v) = exp(-w(v)) where w is below the cutoff depth, else 0. One thread per
// voxel and channel. Several step maps (multi_shared.h): the sum over the MAPS maps of
// weight_k exp(-w_k), weight_k = 1 (per light) or, WEIGHTED (source clusters), cluster k's share of
// the entering light from the share sums. Voxels that are not surface voxels get the sign bit
// (STEPMAP_RADIANCE_NOT_SURFACE), so that shade tells them apart with the same load.
#extension GL_GOOGLE_include_directive : require
#extension GL_ARB_gpu_shader_int64 : require
#include "common.glsl"
#include "multi_shared.h"

layout(local_size_x = STEPMAP_WG_LINEAR) in;
layout(constant_id = 0) const int MAPS = 1;
layout(constant_id = 1) const bool WEIGHTED = false;

layout(std140, binding = 0) uniform GridBlock { GridParams grid; };
layout(std430, binding = 1) readonly buffer StepMap { float w[]; };
layout(std430, binding = 2) writeonly buffer Radiance { float radiance[]; };
layout(std430, binding = 3) readonly buffer Shares { uint64_t shareSums[]; };
layout(std430, binding = 4) readonly buffer Flags { uint flags[]; };

// I(v) as stored: the sign bit set unless voxel v is a surface voxel (I is never negative).
float stored(float radiance, uint v) {
    uint notSurface = (flags[v] & STEPMAP_FLAG_SURFACE) != 0u ? 0u : STEPMAP_RADIANCE_NOT_SURFACE;
    return uintBitsToFloat(floatBitsToUint(radiance) | notSurface);
}

float toFloat(uint64_t s) { return float(uint(s >> 32)) * 4294967296.0 + float(uint(s)); }

void main() {
    uint i = gl_GlobalInvocationID.x;
    uint voxels = uint(grid.dims.x * grid.dims.y * grid.dims.z);
    uint count = voxels * uint(grid.counts.z);
    if (i >= count) return;
    uint v = i % voxels;
    if (MAPS == 1 && !WEIGHTED) {
        float depth = w[i];
        radiance[i] = stored(depth < grid.medium.x ? exp(-depth) : 0.0, v);
        return;
    }
    float total = 0.0;
    if (WEIGHTED) {
        uint64_t all = 0ul;
        for (int k = 0; k < MAPS; ++k) all += shareSums[k];
        total = toFloat(all);
    }
    precise float sum = 0.0;
    for (int k = 0; k < MAPS; ++k) {
        float depth = w[uint(k) * count + i];
        precise float term = depth < grid.medium.x ? exp(-depth) : 0.0;
        precise float weight = WEIGHTED && total > 0.0 ? toFloat(shareSums[k]) / total : 1.0;
        precise float weighted = weight * term;
        sum = sum + weighted;
    }
    radiance[i] = stored(sum, v);
}
