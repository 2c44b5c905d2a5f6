#version 450
// radiance (eq. 5): I(v) = exp(-w(v)) where w is below the cutoff depth, else 0. Several step maps
// (multi_shared.h): the sum over the MAPS maps of weight_k exp(-w_k), weight_k = 1 (per light) or,
// WEIGHTED (source clusters), cluster k's share of the entering light from the share sums.
//
// Two ways to run it (passes/radiance.h):
// - SURFACE_ONLY (every frame): one thread per (x, y) column and channel, over the column's surface
//   voxels only (their bit masks, as light_sources.comp walks them), which are all that shade
//   reads. recordRadiance first fills the whole buffer with STEPMAP_RADIANCE_NOT_SURFACE (-0.0),
//   so every other voxel, including one that was on the surface last frame, reads as "not a
//   surface voxel". A thread per voxel of the grid cost 0.5 ms at N = 32 and 2.8 ms at N = 64,
//   nearly all of it for voxels that shade never reads.
// - the whole grid (Renderer::readGrid, for the grid dump and the tests): one thread per voxel and
//   channel; voxels that are not surface voxels get I with the sign bit set.
// Either way a surface voxel's value is the same float.
#extension GL_GOOGLE_include_directive : require
#extension GL_ARB_gpu_shader_int64 : require
#include "common.glsl"
#include "multi_shared.h"

layout(local_size_x = STEPMAP_WG_LINEAR) in;
layout(constant_id = 0) const int MAPS = 1;
layout(constant_id = 1) const bool WEIGHTED = false;
layout(constant_id = 2) const bool SURFACE_ONLY = true;

layout(std140, binding = 0) uniform GridBlock { GridParams grid; };
layout(std430, binding = 1) readonly buffer StepMap { float w[]; };
layout(std430, binding = 2) writeonly buffer Radiance { float radiance[]; };
layout(std430, binding = 3) readonly buffer Shares { uint64_t shareSums[]; };
layout(std430, binding = 4) readonly buffer Flags { uint flags[]; };
layout(binding = 5, r32ui) uniform readonly uimageBuffer surfaceBitTexels; // as the voxelize pass wrote them

float toFloat(uint64_t s) { return float(uint(s >> 32)) * 4294967296.0 + float(uint(s)); }

// I at entry i = channel * voxels + v, `count` = voxels * channels.
float radianceAt(uint i, uint count) {
    if (MAPS == 1 && !WEIGHTED) {
        float depth = w[i];
        return depth < grid.medium.x ? exp(-depth) : 0.0;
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
    return sum;
}

void main() {
    uint voxels = uint(grid.dims.x * grid.dims.y * grid.dims.z);
    uint count = voxels * uint(grid.counts.z);
    if (SURFACE_ONLY) {
        uint slice = uint(grid.dims.x * grid.dims.y);
        uint item = gl_GlobalInvocationID.x;
        if (item >= slice * uint(grid.counts.z)) return;
        uint column = item % slice, channel = item / slice;
        uint words = uint(grid.dims.w);
        for (uint word = 0u; word < words; ++word) {
            uint bits = imageLoad(surfaceBitTexels, int(column * words + word)).x;
            while (bits != 0u) {
                uint z = word * 32u + uint(findLSB(bits));
                bits &= bits - 1u;
                uint i = channel * voxels + column + slice * z;
                radiance[i] = radianceAt(i, count);
            }
        }
        return;
    }
    uint i = gl_GlobalInvocationID.x;
    if (i >= count) return;
    uint notSurface = (flags[i % voxels] & STEPMAP_FLAG_SURFACE) != 0u ? 0u : STEPMAP_RADIANCE_NOT_SURFACE;
    radiance[i] = uintBitsToFloat(floatBitsToUint(radianceAt(i, count)) | notSurface);
}
