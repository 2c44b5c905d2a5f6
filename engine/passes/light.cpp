#include "passes/light.h"

#include <algorithm>

namespace stepmap::passes {

LightTypes lightTypesOf(const shader::LightList& list) {
    LightTypes lights;
    lights.count = std::clamp(list.count.x, 0, STEPMAP_MAX_LIGHTS);
    lights.types = 0;
    for (int l = 0; l < lights.count; ++l) lights.types |= (uint32_t(list.lights[l].place.w) & 3u) << (2 * l);
    return lights;
}

Expected<LightPass> createLightPass(const gpu::Context& ctx, LightTypes lights) {
    LightPass p;
    const auto SB = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, UB = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
    auto sources = gpu::createComputePipeline(ctx, {"light_sources.comp", {UB, SB, SB, SB, SB, SB}, 0, {STEPMAP_WG_LINEAR, 1, 1}, {}});
    if (!sources) return sources.error();
    p.sources = *sources;
    if (Status s = useLightTypes(ctx, p, lights); !s) {
        destroyLightPass(ctx, p);
        return s.error();
    }
    return p;
}

Status useLightTypes(const gpu::Context& ctx, LightPass& p, LightTypes lights) {
    for (const auto& [types, pipeline] : p.variants) {
        if (types == lights) {
            p.accumulate = pipeline;
            return {};
        }
    }
    const auto SB = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, UB = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
    const auto TB = VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER;
    std::vector<uint32_t> constants(2);
    constants[STEPMAP_LIGHT_SPEC_COUNT] = uint32_t(lights.count);
    constants[STEPMAP_LIGHT_SPEC_TYPES] = lights.types;
    auto accumulate = gpu::createComputePipeline(
        ctx, {"light_accumulate.comp", {UB, TB, TB, TB, SB, UB}, 0, {STEPMAP_WG_LINEAR, 1, 1}, constants});
    if (!accumulate) return accumulate.error();
    p.variants.emplace_back(lights, *accumulate);
    p.accumulate = *accumulate;
    return {};
}

void destroyLightPass(const gpu::Context& ctx, LightPass& p) {
    for (auto& [types, pipeline] : p.variants) gpu::destroyComputePipeline(ctx, pipeline);
    gpu::destroyComputePipeline(ctx, p.sources);
    p = LightPass{};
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
