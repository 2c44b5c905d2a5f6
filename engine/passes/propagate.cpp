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
    if (!bricks) {
        destroyPropagatePass(ctx, p);
        return bricks.error();
    }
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

uint32_t propagateWorkChannels(const FrameInfo& f, bool rgbTogether) {
    return rgbTogether && f.channels == 3 ? f.stepMaps : f.stepMapPlanes();
}

namespace {

void recordPropagate(RecordContext& r, const PropagatePass& p, const PropagateRounds& rounds) {
    const FrameInfo& f = r.info();
    VkCommandBuffer cmd = r.cmd();
    const uint32_t bricks = propagateBrickCount(glm::ivec3(f.grid.dims));
    const uint32_t channels = propagateWorkChannels(f, p.rgbTogether);
    if (rounds.restart) {
        r.step(p.steps.reset);
        shader::PropagateControl init{};
        init.list0 = init.list1 = glm::uvec4(0, 1, 1, 0);
        vkCmdUpdateBuffer(cmd, r.buffer(Res::propagateControl).buffer, 0, sizeof init, &init);
        r.step(p.steps.init);
        shader::PropagatePush push{{0, f.voxelCount(), bricks, channels}};
        gpu::bindCompute(r.ctx(), cmd, p.init,
                         {&r.buffer(Res::gridParams), r.texels(Res::voxelFlags), &r.buffer(Res::propagateWork),
                          &r.buffer(Res::propagateControl)},
                         &push);
        gpu::dispatchThreads(cmd, p.init, {bricks, 1, 1});
    }
    for (uint32_t round = rounds.first; round < rounds.first + rounds.count; ++round) {
        r.step(p.steps.round);
        shader::PropagatePush push{{round, f.voxelCount(), bricks, channels}};
        gpu::bindCompute(r.ctx(), cmd, p.bricks,
                         {&r.buffer(Res::gridParams), &r.buffer(Res::propagateWork), &r.buffer(Res::propagateControl),
                          r.texels(Res::stepMap), r.texels(Res::stepCost)},
                         &push);
        const VkDeviceSize args =
            round % 2 == 0 ? offsetof(shader::PropagateControl, list0) : offsetof(shader::PropagateControl, list1);
        vkCmdDispatchIndirect(cmd, r.buffer(Res::propagateControl).buffer, args);
    }
}

} // namespace

graph::PassId addPropagatePass(PassGraph& graph, PropagatePass& p, const PropagateRounds& rounds) {
    PassDeclaration pass = graph.addPass("propagate", [&p, &rounds](RecordContext& r) { recordPropagate(r, p, rounds); });
    pass.read({Res::medium, Res::cutoff}, Usage::ParameterRead)
        .read(Res::gridParams, Usage::UniformRead)
        .read({Res::voxelFlags, Res::stepCost}, Usage::StorageRead)
        .write({Res::stepMap, Res::propagateWork, Res::propagateControl}, Usage::StorageReadWrite);
    p.steps.reset = pass.step("reset").write(Res::propagateControl, Usage::TransferDst);
    p.steps.init = pass.step("init").write({Res::propagateWork, Res::propagateControl}, Usage::StorageReadWrite);
    // A round's indirect dispatch reads the workgroup count the round before wrote.
    p.steps.round = pass.step("round")
                        .read(Res::propagateControl, Usage::IndirectRead)
                        .write({Res::propagateControl, Res::propagateWork, Res::stepMap}, Usage::StorageReadWrite);
    return pass;
}

bool propagateConverged(const shader::PropagateControl& control, uint32_t nextRound) {
    return (nextRound % 2 == 0 ? control.list0.w : control.list1.w) == 0;
}

} // namespace stepmap::passes
