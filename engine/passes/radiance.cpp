#include "passes/radiance.h"

namespace stepmap::passes {

Expected<RadiancePass> createRadiancePass(const gpu::Context& ctx, uint32_t maps, bool weighted) {
    const auto SB = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, UB = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
    auto p = gpu::createComputePipeline(ctx, {"radiance.comp", {UB, SB, SB, SB, SB}, 0, {STEPMAP_WG_LINEAR, 1, 1},
                                              {/* MAPS = */ maps, /* WEIGHTED = */ weighted}});
    if (!p) return p.error();
    return RadiancePass{*p};
}

void destroyRadiancePass(const gpu::Context& ctx, RadiancePass& p) { gpu::destroyComputePipeline(ctx, p.pipeline); }

void recordRadiance(const gpu::Context& ctx, VkCommandBuffer cmd, const RadiancePass& p, const FrameResources& r) {
    gpu::bindCompute(ctx, cmd, p.pipeline, {&r.gridParams, r.softmin ? &r.softStepMap : &r.stepMap, &r.radiance, &r.multiShares, &r.flags});
    gpu::dispatchThreads(cmd, p.pipeline, {r.voxelCount() * r.channels, 1, 1});
}

} // namespace stepmap::passes
