#include "passes/voxelize.h"

#include <algorithm>
#include <string>

#include "gpu/vk_check.h"

namespace stepmap::passes {

Expected<VoxelizePass> createVoxelizePass(const gpu::Context& ctx, bool heterogeneous) {
    VoxelizePass p;
    // The grid's parameters are a storage buffer here, not a uniform buffer: lavapipe (Mesa 22.3)
    // inlines the uniform-buffer values a loop bound uses (voxelize_classify.comp's loop over a
    // column's words) and compiles a new variant of the shader each time the pass runs again,
    // keeping every variant until the pipeline goes: about 340 KB of heap and 4 KB of machine
    // code for each frame in which the object moved.
    const auto SB = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    const auto TB = VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER;
    const gpu::ComputePipelineDesc descs[4] = {
        {"voxelize_columns.comp", {SB, TB, TB, SB, SB}, sizeof(shader::VoxelizePush), {STEPMAP_WG_LINEAR, 1, 1}, {/* LISTED = */ 0}},
        {"voxelize_columns.comp", {SB, TB, TB, SB, SB}, sizeof(shader::VoxelizePush), {STEPMAP_WG_LINEAR, 1, 1}, {/* LISTED = */ 1}},
        {"voxelize_classify.comp", {SB, SB, SB, SB, SB, SB, SB}, 0, {STEPMAP_WG_LINEAR, 1, 1}, {/* HETEROGENEOUS = */ heterogeneous}},
        {"voxelize_vote.comp", {SB, SB, SB, SB}, 0, {STEPMAP_WG_LINEAR, 1, 1}, {}}};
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

namespace {

void clearGrid(RecordContext& r, const FrameInfo& f, VkDeviceSize axisBytes, int axes) {
    VkCommandBuffer cmd = r.cmd();
    // Each axis's list header: no workgroups yet (y = z = 1 for the indirect dispatch), no triangles.
    const shader::RayTriangleHeader header{{0, 1, 1, 0}};
    for (int i = 0; i < axes; ++i)
        vkCmdUpdateBuffer(cmd, r.buffer(Res::rayTriangles).buffer, VkDeviceSize(i) * axisBytes, sizeof header, &header);
    vkCmdFillBuffer(cmd, r.buffer(Res::columnBits).buffer, 0, VK_WHOLE_SIZE, 0);
    vkCmdFillBuffer(cmd, r.buffer(Res::voxelCounters).buffer, 0, VK_WHOLE_SIZE, 0);
    // voxelize_classify.comp writes the solid voxels only; every other voxel is 0 (not solid, no cost).
    const VkDeviceSize plane = VkDeviceSize(f.voxelCount()) * 4;
    vkCmdFillBuffer(cmd, r.buffer(Res::voxelFlags).buffer, 0, plane, 0);
    if (f.heterogeneous) vkCmdFillBuffer(cmd, r.buffer(Res::stepCost).buffer, 0, plane * f.channels, 0);
    if (f.robustVoxelization) {
        vkCmdFillBuffer(cmd, r.buffer(Res::raysX).buffer, 0, VK_WHOLE_SIZE, 0);
        vkCmdFillBuffer(cmd, r.buffer(Res::raysY).buffer, 0, VK_WHOLE_SIZE, 0);
    }
}

void recordVoxelize(RecordContext& r, const VoxelizePass& p) {
    const FrameInfo& f = r.info();
    VkCommandBuffer cmd = r.cmd();
    const glm::ivec3 dims = glm::ivec3(f.grid.dims);
    const int axes = f.robustVoxelization ? 3 : 1;
    const VkDeviceSize axisBytes = rayTriangleAxisBytes(r.ctx(), f.triangleCount);
    r.step(p.steps.clear);
    clearGrid(r, f, axisBytes, axes);
    // Rays along z always; along x and y too for an open mesh (rays: (u, v) count, bits per ray).
    struct Rays {
        Res bits;
        uint32_t axis, count, length;
    };
    const Rays rays[3] = {{Res::columnBits, 2, uint32_t(dims.x * dims.y), uint32_t(dims.z)},
                          {Res::raysX, 0, uint32_t(dims.y * dims.z), uint32_t(dims.x)},
                          {Res::raysY, 1, uint32_t(dims.z * dims.x), uint32_t(dims.y)}};
    // First the triangles that may cross a ray go on their axis's list, then one thread per listed
    // triangle flips the bits (voxelize_columns.comp, LISTED false and true). Each axis has its
    // own part of rayTriangles: its header, then its list.
    for (int pipeline = 0; pipeline < 2; ++pipeline) {
        r.step(pipeline == 0 ? p.steps.list : p.steps.flip);
        for (int i = 0; i < axes; ++i) {
            const shader::VoxelizePush push{{rays[i].axis, (rays[i].length + 31) / 32, 0, 0}};
            const gpu::ComputePipeline& pass = pipeline == 0 ? p.columns : p.columnsListed;
            const gpu::BufferBinding list(r.buffer(Res::rayTriangles), VkDeviceSize(i) * axisBytes, axisBytes);
            gpu::bindCompute(r.ctx(), cmd, pass,
                             {&r.buffer(Res::gridParams), r.texels(Res::weldedPositions), r.texels(Res::weldedIndices),
                              &r.buffer(rays[i].bits), list},
                             &push);
            const uint32_t perThread = STEPMAP_VOXELIZE_TRIANGLES_PER_THREAD;
            if (pipeline == 0)
                gpu::dispatchThreads(cmd, pass, {(f.triangleCount + perThread - 1) / perThread, 1, 1});
            else
                vkCmdDispatchIndirect(cmd, r.buffer(Res::rayTriangles).buffer, VkDeviceSize(i) * axisBytes);
        }
    }
    const uint32_t columns = uint32_t(dims.x) * uint32_t(dims.y);
    if (f.robustVoxelization) {
        r.step(p.steps.vote);
        gpu::bindCompute(r.ctx(), cmd, p.vote,
                         {&r.buffer(Res::gridParams), &r.buffer(Res::columnBits), &r.buffer(Res::raysX),
                          &r.buffer(Res::raysY)});
        gpu::dispatchThreads(cmd, p.vote, {columns, 1, 1});
    }
    r.step(p.steps.classify);
    gpu::bindCompute(r.ctx(), cmd, p.classify,
                     {&r.buffer(Res::gridParams), &r.buffer(Res::columnBits), &r.buffer(Res::voxelFlags),
                      &r.buffer(Res::voxelCounters), &r.buffer(Res::density), &r.buffer(Res::stepCost),
                      &r.buffer(Res::surfaceBits)});
    gpu::dispatchThreads(cmd, p.classify, {columns, 1, 1});
}

} // namespace

graph::PassId addVoxelizePass(PassGraph& graph, VoxelizePass& p) {
    PassDeclaration pass = graph.addPass("voxelize", [&p](RecordContext& r) { recordVoxelize(r, p); });
    const std::initializer_list<Res> bits = {Res::columnBits, Res::raysX, Res::raysY};
    pass.read({Res::geometry, Res::medium}, Usage::ParameterRead)
        .read({Res::gridParams, Res::weldedPositions, Res::weldedIndices, Res::density}, Usage::StorageRead)
        .write(bits, Usage::StorageWrite)
        .write({Res::rayTriangles, Res::voxelFlags, Res::surfaceBits, Res::stepCost, Res::voxelCounters},
               Usage::StorageWrite);
    p.steps.clear = pass.step("clear")
                        .write(bits, Usage::TransferDst)
                        .write({Res::rayTriangles, Res::voxelCounters, Res::voxelFlags, Res::stepCost}, Usage::TransferDst);
    // voxelize_columns.comp lists the triangles (LISTED false), then flips the ray bits for the
    // listed ones (LISTED true, an indirect dispatch): each step declares what either variant can
    // write, as the validation layer's synchronization checks see the shader.
    p.steps.list = pass.step("list").write(bits, Usage::StorageReadWrite).write(Res::rayTriangles, Usage::StorageReadWrite);
    p.steps.flip = pass.step("flip")
                       .read(Res::rayTriangles, Usage::IndirectRead)
                       .write(Res::rayTriangles, Usage::StorageReadWrite)
                       .write(bits, Usage::StorageReadWrite);
    p.steps.vote = pass.step("vote")
                       .read({Res::raysX, Res::raysY}, Usage::StorageRead)
                       .write(Res::columnBits, Usage::StorageReadWrite);
    p.steps.classify = pass.step("classify")
                           .read(Res::columnBits, Usage::StorageRead)
                           .write({Res::voxelFlags, Res::stepCost, Res::surfaceBits}, Usage::StorageWrite)
                           .write(Res::voxelCounters, Usage::StorageReadWrite);
    return pass;
}

} // namespace stepmap::passes
