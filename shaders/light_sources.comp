#version 450
// light, step 2 (eq. 1-2): one thread per (x, y) column, over the column's surface voxels only
// (its surface bit masks). e = lambert sum / area sum; a = -ln(e T) where e T > 0 (a source),
// written to a and to w in every channel, the start of the step map. Every other voxel keeps the
// +inf that recordLight filled a and w with: a fill is far faster on lavapipe than a thread per
// voxel storing +inf lane by lane, which took most of this pass at N = 64 and above. One atomic
// per column adds the column's sources to the global counter.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(local_size_x = STEPMAP_WG_LINEAR) in;

layout(std140, binding = 0) uniform GridBlock { GridParams grid; };
layout(binding = 1, r32ui) uniform readonly uimageBuffer surfaceBitTexels; // as the voxelize pass wrote them
layout(std430, binding = 2) readonly buffer Accum { uvec4 accum[]; };
layout(std430, binding = 3) writeonly buffer SourceDepth { float a[]; };
layout(std430, binding = 4) writeonly buffer StepMap { float w[]; };
layout(std430, binding = 5) buffer Counters { GridCounters counters; };

float fixedToFloat(uint lo, uint hi) { return float(hi) * 4294967296.0 + float(lo); }

void main() {
    uint column = gl_GlobalInvocationID.x;
    ivec3 dims = grid.dims.xyz;
    uint slice = uint(dims.x * dims.y);
    if (column >= slice) return;
    uint count = slice * uint(dims.z);
    uint words = uint(grid.dims.w);
    uint sources = 0u;
    for (uint word = 0u; word < words; ++word) {
        uint bits = imageLoad(surfaceBitTexels, int(column * words + word)).x;
        while (bits != 0u) {
            uint z = word * 32u + uint(findLSB(bits));
            bits &= bits - 1u;
            uint v = column + slice * z;
            uvec4 s = accum[v];
            float area = fixedToFloat(s.z, s.w);
            float lambert = fixedToFloat(s.x, s.y);
            float eT = area > 0.0 ? (lambert / area) * grid.light.w : 0.0;
            if (eT > 0.0) {
                float depth = -log(eT);
                a[v] = depth;
                for (int c = 0; c < grid.counts.z; ++c) w[uint(c) * count + v] = depth;
                ++sources;
            }
        }
    }
    if (sources != 0u) atomicAdd(counters.voxels.z, sources);
}
