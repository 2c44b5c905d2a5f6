#include "passes/voxelize.h"

#include <algorithm>
#include <string>

#include "gpu/vk_check.h"

namespace stepmap::passes {

Status createMeshViews(const gpu::Context& ctx, FrameResources& r) {
    // Each view must fit the device's texel-buffer limit, and so must the deform pass's views of
    // its rest data: one element per welded vertex, and one per render vertex.
    const uint64_t limit = ctx.properties.limits.maxTexelBufferElements;
    const struct {
        uint64_t count;
        const char* what;
        const char* remedy;
    } views[] = {{r.weldedIndices.size / 4, "the mesh's triangle corners (indices)", "use a smaller mesh"},
                 {r.weldedPositions.size / 16, "the mesh's welded vertices", "use a smaller mesh"},
                 {r.drawPositions.size / 12, "the mesh's render vertices", "use a smaller mesh"},
                 {r.surfaceBits.size / 4, "the grid's surface bit words", "lower the resolution"}};
    for (const auto& v : views)
        if (v.count > limit)
            return makeError(std::string(v.what) + ", " + std::to_string(v.count) + " elements, exceed this device's texel buffer limit of " +
                             std::to_string(limit) + " (" + v.remedy + ")");
    r.positionTexels = gpu::createTexelView(ctx, r.weldedPositions, VK_FORMAT_R32G32B32A32_SFLOAT, "weldedPositionTexels");
    r.indexTexels = gpu::createTexelView(ctx, r.weldedIndices, VK_FORMAT_R32_UINT, "weldedIndexTexels");
    r.surfaceBitTexels = gpu::createTexelView(ctx, r.surfaceBits, VK_FORMAT_R32_UINT, "surfaceBitTexels");
    return {};
}

void destroyMeshViews(const gpu::Context& ctx, FrameResources& r) {
    for (VkBufferView* view : {&r.positionTexels, &r.indexTexels, &r.surfaceBitTexels}) gpu::destroyTexelView(ctx, *view);
}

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

uint32_t rayAxisCount(const FrameResources& r) { return r.robustVoxelization ? 3 : 1; }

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
    const glm::ivec3 dims = glm::ivec3(r.grid.dims);
    const int axes = int(rayAxisCount(r));
    // Each axis's list header: no workgroups yet (y = z = 1 for the indirect dispatch), no triangles.
    const VkDeviceSize axisBytes = rayTriangleAxisBytes(ctx, r.triangleCount);
    const shader::RayTriangleHeader header{{0, 1, 1, 0}};
    for (int i = 0; i < axes; ++i) vkCmdUpdateBuffer(cmd, r.rayTriangles.buffer, VkDeviceSize(i) * axisBytes, sizeof header, &header);
    vkCmdFillBuffer(cmd, r.columnBits.buffer, 0, VK_WHOLE_SIZE, 0);
    vkCmdFillBuffer(cmd, r.voxelCounters.buffer, 0, VK_WHOLE_SIZE, 0);
    // voxelize_classify.comp writes the solid voxels only; every other voxel is 0 (not solid, no cost).
    const VkDeviceSize plane = VkDeviceSize(r.voxelCount()) * 4;
    vkCmdFillBuffer(cmd, r.flags.buffer, 0, plane, 0);
    if (r.heterogeneous) vkCmdFillBuffer(cmd, r.cost.buffer, 0, plane * r.channels, 0);
    if (r.robustVoxelization) {
        vkCmdFillBuffer(cmd, r.raysX.buffer, 0, VK_WHOLE_SIZE, 0);
        vkCmdFillBuffer(cmd, r.raysY.buffer, 0, VK_WHOLE_SIZE, 0);
    }
    gpu::transferToComputeBarrier(ctx, cmd);
    // Rays along z always; along x and y too for an open mesh (rays: (u, v) count, bits per ray).
    struct Rays {
        const gpu::Buffer* bits;
        uint32_t axis, count, length;
    };
    const Rays rays[3] = {{&r.columnBits, 2, uint32_t(dims.x * dims.y), uint32_t(dims.z)},
                          {&r.raysX, 0, uint32_t(dims.y * dims.z), uint32_t(dims.x)},
                          {&r.raysY, 1, uint32_t(dims.z * dims.x), uint32_t(dims.y)}};
    // First the triangles that may cross a ray go on their axis's list, then one thread per listed
    // triangle flips the bits (voxelize_columns.comp, LISTED false and true). Each axis has its
    // own part of rayTriangles: its header, then its list.
    for (int pipeline = 0; pipeline < 2; ++pipeline) {
        for (int i = 0; i < axes; ++i) {
            const shader::VoxelizePush push{{rays[i].axis, (rays[i].length + 31) / 32, 0, 0}};
            const gpu::ComputePipeline& pass = pipeline == 0 ? p.columns : p.columnsListed;
            const gpu::BufferBinding list(r.rayTriangles, VkDeviceSize(i) * axisBytes, axisBytes);
            gpu::bindCompute(ctx, cmd, pass, {&r.gridParams, r.positionTexels, r.indexTexels, rays[i].bits, list}, &push);
            const uint32_t perThread = STEPMAP_VOXELIZE_TRIANGLES_PER_THREAD;
            if (pipeline == 0)
                gpu::dispatchThreads(cmd, pass, {(r.triangleCount + perThread - 1) / perThread, 1, 1});
            else
                vkCmdDispatchIndirect(cmd, r.rayTriangles.buffer, VkDeviceSize(i) * axisBytes);
        }
        gpu::computeToComputeBarrier(ctx, cmd);
    }
    const uint32_t columns = uint32_t(dims.x) * uint32_t(dims.y);
    if (r.robustVoxelization) {
        gpu::bindCompute(ctx, cmd, p.vote, {&r.gridParams, &r.columnBits, &r.raysX, &r.raysY});
        gpu::dispatchThreads(cmd, p.vote, {columns, 1, 1});
        gpu::computeToComputeBarrier(ctx, cmd);
    }
    gpu::bindCompute(ctx, cmd, p.classify, {&r.gridParams, &r.columnBits, &r.flags, &r.voxelCounters, &r.density, &r.cost, &r.surfaceBits});
    gpu::dispatchThreads(cmd, p.classify, {columns, 1, 1});
}

} // namespace stepmap::passes
