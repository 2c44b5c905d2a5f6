#version 450
// voxelize, open meshes only: one thread per z column. Votes over the parity tests along z, x and
// y (geometry.h: voteSolid; reference::voxelize with robust = true) and rewrites the z parity bits
// of its own column in place with the result.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "geometry.h"

layout(local_size_x = STEPMAP_WG_LINEAR) in;

// A storage buffer, not a uniform buffer: see createVoxelizePass (passes/voxelize.cpp).
layout(std430, binding = 0) readonly buffer GridBlock { GridParams grid; };
layout(std430, binding = 1) buffer ColumnBits { uint columnBits[]; };  // rays along z: (x, y) columns
layout(std430, binding = 2) readonly buffer RaysX { uint raysX[]; };    // rays along x: (y, z) rows
layout(std430, binding = 3) readonly buffer RaysY { uint raysY[]; };    // rays along y: (z, x) rows

void main() {
    ivec3 dims = grid.dims.xyz;
    uint column = gl_GlobalInvocationID.x;
    if (column >= uint(dims.x * dims.y)) return;
    int x = int(column) % dims.x, y = int(column) / dims.x;
    uint wordsZ = uint(grid.dims.w);
    uint wordsX = uint(dims.x + 31) / 32u, wordsY = uint(dims.y + 31) / 32u;
    // Each ray's total parity is the bit of its last voxel (padding, beyond every crossing).
    int lastZ = dims.z - 1;
    uint reliableZ = ((columnBits[column * wordsZ + uint(lastZ >> 5)] >> uint(lastZ & 31)) & 1u) != 0u ? 0u : ~0u;
    int lastX = dims.x - 1, lastY = dims.y - 1;
    for (uint w = 0u; w < wordsZ; ++w) {
        uint fromX = 0u, fromY = 0u, reliableX = 0u, reliableY = 0u;
        int k1 = min(32, dims.z - int(w) * 32);
        for (int k = 0; k < k1; ++k) {
            int z = int(w) * 32 + k;
            uint rayX = uint(y + dims.y * z) * wordsX, rayY = uint(z + dims.z * x) * wordsY;
            fromX |= ((raysX[rayX + uint(x >> 5)] >> uint(x & 31)) & 1u) << uint(k);
            fromY |= ((raysY[rayY + uint(y >> 5)] >> uint(y & 31)) & 1u) << uint(k);
            reliableX |= (~(raysX[rayX + uint(lastX >> 5)] >> uint(lastX & 31)) & 1u) << uint(k);
            reliableY |= (~(raysY[rayY + uint(lastY >> 5)] >> uint(lastY & 31)) & 1u) << uint(k);
        }
        uint fromZ = columnBits[column * wordsZ + w];
        columnBits[column * wordsZ + w] = voteSolid(fromZ, fromX, fromY, reliableZ, reliableX, reliableY);
    }
}
