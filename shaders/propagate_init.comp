#version 450
// propagate, before the first propagation round: one thread per 4x4x4 brick. Records which of the brick's
// voxels are solid, and puts every brick with a surface voxel (where the sources are) on work list
// 0 for each channel. Bricks without solid voxels are never visited.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(local_size_x = STEPMAP_WG_LINEAR) in;

layout(std140, binding = 0) uniform GridBlock { GridParams grid; };
layout(binding = 1, r32ui) uniform readonly uimageBuffer flagTexels; // flags, read as texels (vector gathers on lavapipe)
layout(std430, binding = 2) coherent buffer Work { uint work[]; };
layout(std430, binding = 3) coherent buffer Control { PropagateControl control; };
layout(push_constant) uniform Push { PropagatePush push; };

#include "propagate_bricks.glsl"

void initBrick(uint brick) {
    ivec3 dims = grid.dims.xyz;
    ivec3 bricks = brickDims(dims);
    ivec3 b = ivec3(int(brick) % bricks.x, (int(brick) / bricks.x) % bricks.y, int(brick) / (bricks.x * bricks.y));
    ivec3 origin = b * STEPMAP_BRICK;
    uvec2 solid = uvec2(0u);
    bool surface = false;
    for (int z = 0; z < STEPMAP_BRICK; ++z)
        for (int y = 0; y < STEPMAP_BRICK; ++y)
            for (int x = 0; x < STEPMAP_BRICK; ++x) {
                ivec3 p = origin + ivec3(x, y, z);
                if (any(greaterThanEqual(p, dims))) continue;
                uint f = imageLoad(flagTexels, int(voxelIndex(p, dims))).x;
                if ((f & STEPMAP_FLAG_SOLID) == 0u) continue;
                int bit = x + STEPMAP_BRICK * (y + STEPMAP_BRICK * z);
                if (bit < 32)
                    solid.x |= 1u << bit;
                else
                    solid.y |= 1u << (bit - 32);
                surface = surface || (f & STEPMAP_FLAG_SURFACE) != 0u;
            }
    work[maskOffset() + 2u * brick] = solid.x;
    work[maskOffset() + 2u * brick + 1u] = solid.y;
    bool hasSolid = solid != uvec2(0u);
    for (uint c = 0u; c < channelCount(); ++c) {
        uint item = c * brickCount() + brick;
        work[item] = (hasSolid ? STEPMAP_BRICK_SOLID : 0u) | (surface ? STEPMAP_BRICK_QUEUED : 0u);
        if (surface) appendToList(0u, item);
    }
}

void main() {
    if (gl_GlobalInvocationID.x < brickCount()) initBrick(gl_GlobalInvocationID.x);
    // The last workgroup sizes the first propagation round's dispatch.
    memoryBarrierBuffer();
    barrier();
    if (gl_LocalInvocationIndex == 0u && atomicAdd(control.state.y, 1u) + 1u == gl_NumWorkGroups.x) {
        memoryBarrierBuffer();
        control.state.y = 0u;
        control.list0.x = listWorkgroups(control.list0.w);
    }
}
