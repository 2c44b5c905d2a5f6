#include "passes/propagate.h"

#include <algorithm>
#include <cstddef>
#include <string>

#include "gpu/vk_check.h"

namespace stepmap::passes {

Expected<PropagatePass> createPropagatePass(const gpu::Context& ctx, bool heterogeneous, uint32_t sweepPairs,
                                            bool rgbTogether) {
    PropagatePass p;
    p.rgbTogether = rgbTogether;
    const auto SB = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, UB = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
    const auto TB = VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER;
    auto init = gpu::createComputePipeline(ctx, {"propagate_init.comp", {UB, TB, SB, SB}, sizeof(shader::PropagatePush),
                                                 {STEPMAP_WG_LINEAR, 1, 1}, {}});
    if (!init) return init.error();
    p.init = *init;
    auto bricks = gpu::createComputePipeline(ctx, {rgbTogether ? "propagate_bricks_rgb.comp" : "propagate_bricks.comp", {UB, SB, SB, TB, TB}, sizeof(shader::PropagatePush),
                                                   {STEPMAP_WG_BRICKS, 1, 1}, {/* HETEROGENEOUS = */ heterogeneous, /* MAX_SWEEP_PAIRS = */ std::max(sweepPairs, 1u)}});
    if (!bricks) return bricks.error();
    p.bricks = *bricks;
    return p;
}

void destroyPropagatePass(const gpu::Context& ctx, PropagatePass& p) {
    gpu::destroyComputePipeline(ctx, p.init);
    gpu::destroyComputePipeline(ctx, p.bricks);
}

uint32_t propagateBrickCount(glm::ivec3 dims) {
    glm::uvec3 d(dims);
    glm::uvec3 b = (d + uint32_t(STEPMAP_BRICK - 1)) / uint32_t(STEPMAP_BRICK);
    return b.x * b.y * b.z;
}

uint64_t propagateWorkWords(uint32_t brickCount, uint32_t channels) {
    // state and two work lists per (channel, brick), a solid mask (two words) per brick
    return uint64_t(brickCount) * (3u * channels + 2u);
}

uint32_t propagateWorkChannels(const FrameResources& r, bool rgbTogether) {
    return rgbTogether && r.info.channels == 3 ? r.info.stepMaps : r.info.stepMapPlanes();
}

void recordPropagate(const gpu::Context& ctx, VkCommandBuffer cmd, const PropagatePass& p, const FrameResources& r,
                     uint32_t firstRound, uint32_t rounds, bool restart) {
    const uint32_t bricks = propagateBrickCount(glm::ivec3(r.info.grid.dims));
    const uint32_t channels = propagateWorkChannels(r, p.rgbTogether);
    if (restart) {
        shader::PropagateControl init{};
        init.list0 = init.list1 = glm::uvec4(0, 1, 1, 0);
        vkCmdUpdateBuffer(cmd, r.buffer(Res::propagateControl).buffer, 0, sizeof init, &init);
        gpu::transferToComputeBarrier(ctx, cmd);
        shader::PropagatePush push{{0, r.info.voxelCount(), bricks, channels}};
        gpu::bindCompute(ctx, cmd, p.init, {&r.buffer(Res::gridParams), r.texels(Res::voxelFlags), &r.buffer(Res::propagateWork), &r.buffer(Res::propagateControl)}, &push);
        gpu::dispatchThreads(cmd, p.init, {bricks, 1, 1});
        gpu::computeToComputeBarrier(ctx, cmd);
    }
    for (uint32_t round = firstRound; round < firstRound + rounds; ++round) {
        shader::PropagatePush push{{round, r.info.voxelCount(), bricks, channels}};
        gpu::bindCompute(ctx, cmd, p.bricks, {&r.buffer(Res::gridParams), &r.buffer(Res::propagateWork), &r.buffer(Res::propagateControl), r.texels(Res::stepMap), r.texels(Res::stepCost)}, &push);
        VkDeviceSize args = (round % 2 == 0) ? offsetof(shader::PropagateControl, list0) : offsetof(shader::PropagateControl, list1);
        vkCmdDispatchIndirect(cmd, r.buffer(Res::propagateControl).buffer, args);
        gpu::computeToComputeBarrier(ctx, cmd);
    }
}

bool propagateConverged(const shader::PropagateControl& control, uint32_t nextRound) {
    return (nextRound % 2 == 0 ? control.list0.w : control.list1.w) == 0;
}

} // namespace stepmap::passes
