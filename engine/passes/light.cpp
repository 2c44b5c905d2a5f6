#include "passes/light.h"

namespace stepmap::passes {

Expected<LightPass> createLightPass(const gpu::Context& ctx) {
    LightPass p;
    const auto SB = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, UB = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
    const auto TB = VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER;
    auto accumulate = gpu::createComputePipeline(ctx, {"light_accumulate.comp", {UB, TB, TB, TB, SB, UB}, 0, {STEPMAP_WG_LINEAR, 1, 1}, {}});
    if (!accumulate) return accumulate.error();
    p.accumulate = *accumulate;
    auto sources = gpu::createComputePipeline(ctx, {"light_sources.comp", {UB, SB, SB, SB, SB, SB}, 0, {STEPMAP_WG_LINEAR, 1, 1}, {}});
    if (!sources) return sources.error();
    p.sources = *sources;
    return p;
}

void destroyLightPass(const gpu::Context& ctx, LightPass& p) {
    gpu::destroyComputePipeline(ctx, p.accumulate);
    gpu::destroyComputePipeline(ctx, p.sources);
}

void recordLight(const gpu::Context& ctx, VkCommandBuffer cmd, const LightPass& p, const FrameResources& r) {
    vkCmdFillBuffer(cmd, r.accum.buffer, 0, VK_WHOLE_SIZE, 0);
    vkCmdFillBuffer(cmd, r.sourceCounters.buffer, 0, VK_WHOLE_SIZE, 0);
    transferToComputeBarrier(ctx, cmd);
    gpu::bindCompute(ctx, cmd, p.accumulate, {&r.gridParams, r.positionTexels, r.indexTexels, r.surfaceBitTexels, &r.accum, &r.lightList});
    gpu::dispatchThreads(cmd, p.accumulate, {r.triangleCount, 1, 1});
    gpu::computeToComputeBarrier(ctx, cmd);
    gpu::bindCompute(ctx, cmd, p.sources, {&r.gridParams, &r.flags, &r.accum, &r.sourceDepth, &r.stepMap, &r.sourceCounters});
    gpu::dispatchThreads(cmd, p.sources, {r.voxelCount(), 1, 1});
}

} // namespace stepmap::passes
