// voxelize: solid voxelization of the mesh on the GPU, every frame it changes (the paper's
// Section 4, step 1). Ray parity along z (voxelize_columns.comp: the triangles that may cross a ray go
// on a list, then one thread per listed triangle flips the ray bits); for an open mesh
// (FrameInfo::robustVoxelization) also along x and y and a 2-of-3 vote
// (voxelize_vote.comp); then solid/surface classification and, for heterogeneous media, the
// per-voxel step cost (voxelize_classify.comp).
// Reads: gridParams, weldedPositions, weldedIndices (through their texel views), density. Writes:
// rayTriangles, columnBits, raysX, raysY, voxelFlags, surfaceBits, stepCost, voxelCounters.
#pragma once

#include "core/error.h"
#include "gpu/pipeline.h"
#include "passes/frame_resources.h"
#include "passes/pass_graph.h"

namespace stepmap::passes {

struct VoxelizePass {
    gpu::ComputePipeline columns;       // lists the triangles that may cross a ray
    gpu::ComputePipeline columnsListed; // flips the ray bits for the listed triangles
    gpu::ComputePipeline classify;
    gpu::ComputePipeline vote;
    struct {
        graph::StepId clear, list, flip, vote, classify;
    } steps; // addVoxelizePass
};

// Bytes of rayTriangles per ray axis (one axis for a closed mesh, three for an
// open one): a header (the indirect dispatch's counts and the list's length) and a list with room
// for every triangle, rounded up to the device's storage-buffer offset alignment.
VkDeviceSize rayTriangleAxisBytes(const gpu::Context& ctx, uint32_t triangleCount);
// The ray axes: z alone for a closed mesh; x, y and z for an open one (robustVoxelization).
uint32_t rayAxisCount(const FrameResources& r);

Expected<VoxelizePass> createVoxelizePass(const gpu::Context& ctx, bool heterogeneous);
void destroyVoxelizePass(const gpu::Context& ctx, VoxelizePass& pass);
// Declares the pass (its reads, writes and steps: clear, list, flip, vote, classify) and records it
// with `pass`'s pipelines.
graph::PassId addVoxelizePass(PassGraph& graph, VoxelizePass& pass);

} // namespace stepmap::passes
