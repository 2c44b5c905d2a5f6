#include "passes/voxelize.h"

#include <algorithm>
#include <string>

#include "gpu/vk_check.h"

namespace stepmap::passes {

Expected<VoxelizePass> createVoxelizePass(const gpu::Context& ctx, bool heterogeneous) {
    VoxelizePass p;
    const auto SB = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, UB = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
    const auto TB = VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER;
    const gpu::ComputePipelineDesc descs[4] = {
        {"voxelize_columns.comp", {UB, TB, TB, SB, SB}, sizeof(shader::VoxelizePush), {STEPMAP_WG_LINEAR, 1, 1}, {/* LISTED = */ 0}},
        {"voxelize_columns.comp", {UB, TB, TB, SB, SB}, sizeof(shader::VoxelizePush), {STEPMAP_WG_LINEAR, 1, 1}, {/* LISTED = */ 1}},
        {"voxelize_classify.comp", {UB, SB, SB, SB, SB, SB, SB}, 0, {STEPMAP_WG_LINEAR, 1, 1}, {/* HETEROGENEOUS = */ heterogeneous}},
        {"voxelize_vote.comp", {UB, SB, SB, SB}, 0, {STEPMAP_WG_LINEAR, 1, 1}, {}}};
    gpu::ComputePipeline* targets[4] = {&p.columns, &p.columnsListed, &p.classify, &p.vote};
    for (int i = 0; i < 4; ++i) {
        auto pipeline = gpu::createComputePipeline(ctx, descs[i]);
        if (!pipeline) {
            destroyVoxelizePass(ctx, p); // the pipelines made so far
            return pipeline.error();
        }
        *targets[i] = *pipeline;
    }
    return p;
}

uint32_t rayAxisCount(const FrameResources& r) { return r.info.robustVoxelization ? 3 : 1; }

void destroyVoxelizePass(const gpu::Context& ctx, VoxelizePass& p) {
    gpu::destroyComputePipeline(ctx, p.columns);
    gpu::destroyComputePipeline(ctx, p.columnsListed);
    gpu::destroyComputePipeline(ctx, p.classify);
    gpu::destroyComputePipeline(ctx, p.vote);
}

VkDeviceSize rayTriangleAxisBytes(const gpu::Context& ctx, uint32_t triangleCount) {
    const VkDeviceSize align = std::max<VkDeviceSize>(ctx.properties.limits.minStorageBufferOffsetAlignment, 16);
    const VkDeviceSize bytes = sizeof(shader::RayTriangleHeader) + VkDeviceSize(triangleCount) * 4;
    return (bytes + align - 1) / align * align;
}

void recordVoxelize(const gpu::Context& ctx, VkCommandBuffer cmd, const VoxelizePass& p, const FrameResources& r) {
    const glm::ivec3 dims = glm::ivec3(r.info.grid.dims);
    const int axes = int(rayAxisCount(r));
    // Each axis's list header: no workgroups yet (y = z = 1 for the indirect dispatch), no triangles.
    const VkDeviceSize axisBytes = rayTriangleAxisBytes(ctx, r.info.triangleCount);
    const shader::RayTriangleHeader header{{0, 1, 1, 0}};
    for (int i = 0; i < axes; ++i) vkCmdUpdateBuffer(cmd, r.buffer(Res::rayTriangles).buffer, VkDeviceSize(i) * axisBytes, sizeof header, &header);
    vkCmdFillBuffer(cmd, r.buffer(Res::columnBits).buffer, 0, VK_WHOLE_SIZE, 0);
    vkCmdFillBuffer(cmd, r.buffer(Res::voxelCounters).buffer, 0, VK_WHOLE_SIZE, 0);
    // voxelize_classify.comp writes the solid voxels only; every other voxel is 0 (not solid, no cost).
    const VkDeviceSize plane = VkDeviceSize(r.info.voxelCount()) * 4;
    vkCmdFillBuffer(cmd, r.buffer(Res::voxelFlags).buffer, 0, plane, 0);
    if (r.info.heterogeneous) vkCmdFillBuffer(cmd, r.buffer(Res::stepCost).buffer, 0, plane * r.info.channels, 0);
    if (r.info.robustVoxelization) {
        vkCmdFillBuffer(cmd, r.buffer(Res::raysX).buffer, 0, VK_WHOLE_SIZE, 0);
        vkCmdFillBuffer(cmd, r.buffer(Res::raysY).buffer, 0, VK_WHOLE_SIZE, 0);
    }
    gpu::transferToComputeBarrier(ctx, cmd);
    // Rays along z always; along x and y too for an open mesh (rays: (u, v) count, bits per ray).
    struct Rays {
        const gpu::Buffer* bits;
        uint32_t axis, count, length;
    };
    const Rays rays[3] = {{&r.buffer(Res::columnBits), 2, uint32_t(dims.x * dims.y), uint32_t(dims.z)},
                          {&r.buffer(Res::raysX), 0, uint32_t(dims.y * dims.z), uint32_t(dims.x)},
                          {&r.buffer(Res::raysY), 1, uint32_t(dims.z * dims.x), uint32_t(dims.y)}};
    // First the triangles that may cross a ray go on their axis's list, then one thread per listed
    // triangle flips the bits (voxelize_columns.comp, LISTED false and true). Each axis has its
    // own part of rayTriangles: its header, then its list.
    for (int pipeline = 0; pipeline < 2; ++pipeline) {
        for (int i = 0; i < axes; ++i) {
            const shader::VoxelizePush push{{rays[i].axis, (rays[i].length + 31) / 32, 0, 0}};
            const gpu::ComputePipeline& pass = pipeline == 0 ? p.columns : p.columnsListed;
            const gpu::BufferBinding list(r.buffer(Res::rayTriangles), VkDeviceSize(i) * axisBytes, axisBytes);
            gpu::bindCompute(ctx, cmd, pass, {&r.buffer(Res::gridParams), r.texels(Res::weldedPositions), r.texels(Res::weldedIndices), rays[i].bits, list}, &push);
            const uint32_t perThread = STEPMAP_VOXELIZE_TRIANGLES_PER_THREAD;
            if (pipeline == 0)
                gpu::dispatchThreads(cmd, pass, {(r.info.triangleCount + perThread - 1) / perThread, 1, 1});
            else
                vkCmdDispatchIndirect(cmd, r.buffer(Res::rayTriangles).buffer, VkDeviceSize(i) * axisBytes);
        }
        gpu::computeToComputeBarrier(ctx, cmd);
    }
    const uint32_t columns = uint32_t(dims.x) * uint32_t(dims.y);
    if (r.info.robustVoxelization) {
        gpu::bindCompute(ctx, cmd, p.vote, {&r.buffer(Res::gridParams), &r.buffer(Res::columnBits), &r.buffer(Res::raysX), &r.buffer(Res::raysY)});
        gpu::dispatchThreads(cmd, p.vote, {columns, 1, 1});
        gpu::computeToComputeBarrier(ctx, cmd);
    }
    gpu::bindCompute(ctx, cmd, p.classify, {&r.buffer(Res::gridParams), &r.buffer(Res::columnBits), &r.buffer(Res::voxelFlags), &r.buffer(Res::voxelCounters), &r.buffer(Res::density), &r.buffer(Res::stepCost), &r.buffer(Res::surfaceBits)});
    gpu::dispatchThreads(cmd, p.classify, {columns, 1, 1});
}

} // namespace stepmap::passes
