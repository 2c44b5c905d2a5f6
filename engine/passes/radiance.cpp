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

void recordRadiance(RecordContext& r, const RadiancePass& p) {
    const FrameInfo& f = r.info();
    r.step(p.steps.clear);
    vkCmdFillBuffer(r.cmd(), r.buffer(Res::voxelRadiance).buffer, 0, VK_WHOLE_SIZE, STEPMAP_RADIANCE_NOT_SURFACE);
    r.step(p.steps.surface);
    gpu::bindCompute(r.ctx(), r.cmd(), p.surface,
                     {&r.buffer(Res::gridParams), &r.buffer(f.softmin ? Res::softStepMap : Res::stepMap),
                      &r.buffer(Res::voxelRadiance), &r.buffer(Res::multiShares), &r.buffer(Res::voxelFlags),
                      r.texels(Res::surfaceBits)});
    gpu::dispatchThreads(r.cmd(), p.surface, {uint32_t(f.grid.dims.x * f.grid.dims.y) * f.channels, 1, 1});
}

} // namespace

graph::PassId addRadiancePass(PassGraph& graph, RadiancePass& p) {
    PassDeclaration pass = graph.addPass("radiance", [&p](RecordContext& r) { recordRadiance(r, p); });
    // multiShares: the clusters' weights with several maps, else a binding the shader does not read.
    pass.read(Res::cutoff, Usage::ParameterRead)
        .read(Res::gridParams, Usage::UniformRead)
        .read({graph.info().softmin ? Res::softStepMap : Res::stepMap, Res::voxelFlags, Res::surfaceBits, Res::multiShares},
              Usage::StorageRead)
        .write(Res::voxelRadiance, Usage::StorageWrite);
    p.steps.clear = pass.step("clear").write(Res::voxelRadiance, Usage::TransferDst);
    p.steps.surface = pass.step("surface").write(Res::voxelRadiance, Usage::StorageWrite);
    return pass;
}

void recordRadianceWholeGrid(const gpu::Context& ctx, VkCommandBuffer cmd, const RadiancePass& p, const FrameResources& r) {
    gpu::bindCompute(ctx, cmd, p.whole,
                     {&r.buffer(Res::gridParams), &r.buffer(r.info.softmin ? Res::softStepMap : Res::stepMap),
                      &r.buffer(Res::voxelRadiance), &r.buffer(Res::multiShares), &r.buffer(Res::voxelFlags),
                      r.texels(Res::surfaceBits)});
    gpu::dispatchThreads(cmd, p.whole, {r.info.voxelCount() * r.info.channels, 1, 1});
}

} // namespace stepmap::passes
