#include "passes/propagate.h"

namespace stepmap::passes {

Expected<PropagatePass> createPropagatePass(const gpu::Context& ctx, bool heterogeneous) {
    PropagatePass p;
    const auto SB = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, UB = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
    auto walk = gpu::createComputePipeline(ctx, {"propagate.comp", {UB, SB, SB, SB, SB}, sizeof(shader::ChannelPush),
                                                 {STEPMAP_WG_ROWS_X, STEPMAP_WG_ROWS_Y, 1}, {/* HETEROGENEOUS = */ heterogeneous}});
    if (!walk) return walk.error();
    p.walk = *walk;
    auto control = gpu::createComputePipeline(ctx, {"propagate_control.comp", {SB}, 0, {1, 1, 1}, {}});
    if (!control) return control.error();
    p.control = *control;
    return p;
}

void destroyPropagatePass(const gpu::Context& ctx, PropagatePass& p) {
    gpu::destroyComputePipeline(ctx, p.walk);
    gpu::destroyComputePipeline(ctx, p.control);
}

shader::PropagateControl initialControl(const PropagatePass& p, const FrameResources& r) {
    shader::PropagateControl c{};
    glm::ivec3 d(r.grid.dims);
    glm::uvec2 rows[3] = {{d.y, d.z}, {d.x, d.z}, {d.x, d.y}};
    glm::uvec4* args[3] = {&c.argsX, &c.argsY, &c.argsZ};
    for (int a = 0; a < 3; ++a) {
        glm::uvec3 wg = p.walk.workgroupSize;
        *args[a] = glm::uvec4((rows[a].x + wg.x - 1) / wg.x, (rows[a].y + wg.y - 1) / wg.y, 1, 0);
    }
    return c;
}

void recordPropagate(const gpu::Context& ctx, VkCommandBuffer cmd, const PropagatePass& p, const FrameResources& r,
                     uint32_t rounds, bool restart) {
    const VkDeviceSize blockSize = sizeof(shader::PropagateControl);
    if (restart) {
        shader::PropagateControl init = initialControl(p, r);
        for (uint32_t c = 0; c < r.channels; ++c) vkCmdUpdateBuffer(cmd, r.control.buffer, c * blockSize, blockSize, &init);
        transferToComputeBarrier(ctx, cmd);
    }
    for (uint32_t c = 0; c < r.channels; ++c) {
        for (uint32_t round = 0; round < rounds; ++round) {
            for (uint32_t axis = 0; axis < 3; ++axis) {
                shader::ChannelPush push{{c, r.voxelCount(), axis, 0}};
                gpu::bindCompute(ctx, cmd, p.walk,
                                 {&r.gridParams, &r.flags, &r.cost, &r.stepMap, {r.control, c * blockSize, blockSize}}, &push);
                vkCmdDispatchIndirect(cmd, r.control.buffer, c * blockSize + axis * sizeof(glm::uvec4));
                gpu::computeToComputeBarrier(ctx, cmd);
            }
            gpu::bindCompute(ctx, cmd, p.control, {{r.control, c * blockSize, blockSize}});
            vkCmdDispatch(cmd, 1, 1, 1);
            gpu::computeToComputeBarrier(ctx, cmd);
        }
    }
}

} // namespace stepmap::passes
