#include "passes/radiance.h"

namespace stepmap::passes {

Expected<RadiancePass> createRadiancePass(const gpu::Context& ctx, uint32_t maps, bool weighted) {
    const auto SB = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, UB = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER,
               TB = VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER;
    RadiancePass pass;
    for (bool surfaceOnly : {true, false}) {
        auto p = gpu::createComputePipeline(ctx, {"radiance.comp", {UB, SB, SB, SB, SB, TB}, 0, {STEPMAP_WG_LINEAR, 1, 1},
                                                  {/* MAPS = */ maps, /* WEIGHTED = */ weighted, /* SURFACE_ONLY = */ surfaceOnly}});
        if (!p) {
            destroyRadiancePass(ctx, pass);
            return p.error();
        }
        (surfaceOnly ? pass.surface : pass.whole) = *p;
    }
    return pass;
}

void destroyRadiancePass(const gpu::Context& ctx, RadiancePass& p) {
    gpu::destroyComputePipeline(ctx, p.surface);
    gpu::destroyComputePipeline(ctx, p.whole);
}

namespace {

void bind(const gpu::Context& ctx, VkCommandBuffer cmd, const gpu::ComputePipeline& pipeline, const FrameResources& r) {
    gpu::bindCompute(ctx, cmd, pipeline,
                     {&r.buffer(Res::gridParams), r.info.softmin ? &r.buffer(Res::softStepMap) : &r.buffer(Res::stepMap), &r.buffer(Res::voxelRadiance), &r.buffer(Res::multiShares), &r.buffer(Res::voxelFlags), r.texels(Res::surfaceBits)});
}

} // namespace

void recordRadiance(const gpu::Context& ctx, VkCommandBuffer cmd, const RadiancePass& p, const FrameResources& r) {
    vkCmdFillBuffer(cmd, r.buffer(Res::voxelRadiance).buffer, 0, VK_WHOLE_SIZE, STEPMAP_RADIANCE_NOT_SURFACE);
    gpu::transferToComputeBarrier(ctx, cmd);
    bind(ctx, cmd, p.surface, r);
    gpu::dispatchThreads(cmd, p.surface, {uint32_t(r.info.grid.dims.x * r.info.grid.dims.y) * r.info.channels, 1, 1});
}

void recordRadianceWholeGrid(const gpu::Context& ctx, VkCommandBuffer cmd, const RadiancePass& p, const FrameResources& r) {
    bind(ctx, cmd, p.whole, r);
    gpu::dispatchThreads(cmd, p.whole, {r.info.voxelCount() * r.info.channels, 1, 1});
}

} // namespace stepmap::passes
