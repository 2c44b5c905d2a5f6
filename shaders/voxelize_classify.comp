#version 450
// voxelize, step 2: one thread per (x, y) column, 32 voxels of it at a time as bit masks. Solid
// from the parity bits; surface = solid with fewer than 6 solid face neighbours (outside the grid
// is not solid). Writes the per-voxel flags and the surface bits as column masks like the parity
// bits; heterogeneous media also get their step cost here.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(local_size_x = STEPMAP_WG_LINEAR) in;
layout(constant_id = 0) const bool HETEROGENEOUS = false;

// A storage buffer, not a uniform buffer: see createVoxelizePass (passes/voxelize.cpp).
layout(std430, binding = 0) readonly buffer GridBlock { GridParams grid; };
layout(std430, binding = 1) readonly buffer ColumnBits { uint columnBits[]; };
layout(std430, binding = 2) writeonly buffer Flags { uint flags[]; };
layout(std430, binding = 3) buffer Counters { GridCounters counters; };
layout(std430, binding = 4) readonly buffer Density { float density[]; };
layout(std430, binding = 5) writeonly buffer Cost { float cost[]; };
layout(std430, binding = 6) writeonly buffer SurfaceBits { uint surfaceBits[]; }; // same layout as columnBits

// Bit k of word w of column (x, y): voxel z = 32 w + k is solid. Bits at or above dims.z (the
// parity pass sets them in the last word) and columns outside the grid read as 0.
uint solidWord(int x, int y, uint w, uint validMask) {
    if (x < 0 || y < 0 || x >= grid.dims.x || y >= grid.dims.y) return 0u;
    return columnBits[uint(x + grid.dims.x * y) * uint(grid.dims.w) + w] & validMask;
}

uint validBits(uint w) {
    int left = grid.dims.z - int(w) * 32;
    return left >= 32 ? ~0u : (1u << uint(left)) - 1u;
}

float densityAt(vec3 p) {
    // Trilinear, clamped to the box edges: same operations as reference::sampleDensity.
    ivec3 n = grid.densityDims.xyz;
    vec3 size = grid.densityMax.xyz - grid.densityMin.xyz;
    vec3 f = clamp((p - grid.densityMin.xyz) / size, 0.0, 1.0) * vec3(n - 1);
    ivec3 i0 = min(ivec3(floor(f)), n - 2);
    i0 = max(i0, ivec3(0));
    vec3 t = f - vec3(i0);
    ivec3 i1 = min(i0 + 1, n - 1);
    float c000 = density[i0.x + n.x * (i0.y + n.y * i0.z)], c100 = density[i1.x + n.x * (i0.y + n.y * i0.z)];
    float c010 = density[i0.x + n.x * (i1.y + n.y * i0.z)], c110 = density[i1.x + n.x * (i1.y + n.y * i0.z)];
    float c001 = density[i0.x + n.x * (i0.y + n.y * i1.z)], c101 = density[i1.x + n.x * (i0.y + n.y * i1.z)];
    float c011 = density[i0.x + n.x * (i1.y + n.y * i1.z)], c111 = density[i1.x + n.x * (i1.y + n.y * i1.z)];
    float c00 = mix(c000, c100, t.x), c10 = mix(c010, c110, t.x), c01 = mix(c001, c101, t.x), c11 = mix(c011, c111, t.x);
    return mix(mix(c00, c10, t.y), mix(c01, c11, t.y), t.z);
}

void main() {
    ivec3 dims = grid.dims.xyz;
    uint column = gl_GlobalInvocationID.x;
    uint solidCount = 0u, surfaceCount = 0u;
    if (column >= uint(dims.x * dims.y)) return;
    {
        int x = int(column) % dims.x, y = int(column) / dims.x;
        uint words = uint(grid.dims.w);
        uint count = uint(dims.x * dims.y * dims.z);
        uint sliceSize = uint(dims.x * dims.y);
        uint below = 0u; // the previous word's solid bits
        uint solid = solidWord(x, y, 0u, validBits(0u));
        for (uint w = 0u; w < words; ++w) {
            uint above = w + 1u < words ? solidWord(x, y, w + 1u, validBits(w + 1u)) : 0u;
            uint solidBelow = (solid << 1u) | (below >> 31u); // bit k: voxel k - 1 is solid
            uint solidAbove = (solid >> 1u) | (above << 31u); // bit k: voxel k + 1 is solid
            uint valid = validBits(w);
            uint enclosed = solidBelow & solidAbove & solidWord(x - 1, y, w, valid) & solidWord(x + 1, y, w, valid) &
                            solidWord(x, y - 1, w, valid) & solidWord(x, y + 1, w, valid);
            uint surface = solid & ~enclosed;
            surfaceBits[column * words + w] = surface;
            solidCount += uint(bitCount(solid));
            surfaceCount += uint(bitCount(surface));
            // Only the solid voxels: recordVoxelize filled flags (and cost) with 0, which is what
            // every other voxel keeps. A store per voxel, lane by lane, cost far more than the fill.
            uint left = solid;
            while (left != 0u) {
                int k = findLSB(left);
                left &= left - 1u;
                uint v = column + (uint(w) * 32u + uint(k)) * sliceSize;
                flags[v] = STEPMAP_FLAG_SOLID | ((surface >> uint(k)) & 1u) * STEPMAP_FLAG_SURFACE;
                if (HETEROGENEOUS) {
                    float d = densityAt(densityRestPosition(voxelCentre(ivec3(x, y, int(w) * 32 + k), grid), grid.densityWarp));
                    for (int c = 0; c < grid.counts.z; ++c) cost[uint(c) * count + v] = grid.medium[1 + c] * d;
                }
            }
            below = solid;
            solid = above;
        }
    }
    // One atomic per column rather than one per voxel.
    if (solidCount != 0u) atomicAdd(counters.voxels.x, solidCount);
    if (surfaceCount != 0u) atomicAdd(counters.voxels.y, surfaceCount);
}
