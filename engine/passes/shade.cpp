#include "passes/shade.h"

namespace stepmap::passes {

Expected<ShadePass> createShadePass(const gpu::Context& ctx, bool rgb) {
    const auto SB = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, UB = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
    const auto TB = VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER; // radiance as texels (gathers)
    auto p = gpu::createComputePipeline(ctx, {"shade.comp", {UB, SB, TB, SB, SB}, 0, {STEPMAP_WG_LINEAR, 1, 1}, {/* RGB = */ rgb}});
    if (!p) return p.error();
    ShadePass pass{*p, {}};
    auto toDraw = gpu::createComputePipeline(ctx, {"shade_draw.comp", {SB, SB, SB}, sizeof(shader::ShadeDrawPush), {STEPMAP_WG_LINEAR, 1, 1}, {}});
    if (!toDraw) {
        destroyShadePass(ctx, pass);
        return toDraw.error();
    }
    pass.toDraw = *toDraw;
    return pass;
}

void destroyShadePass(const gpu::Context& ctx, ShadePass& p) {
    gpu::destroyComputePipeline(ctx, p.pipeline);
    gpu::destroyComputePipeline(ctx, p.toDraw);
}

void recordShade(const gpu::Context& ctx, VkCommandBuffer cmd, const ShadePass& p, const FrameResources& r) {
    vkCmdFillBuffer(cmd, r.buffer(Res::shadeCounters).buffer, 0, VK_WHOLE_SIZE, 0);
    gpu::transferToComputeBarrier(ctx, cmd);
    gpu::bindCompute(ctx, cmd, p.pipeline,
                     {&r.buffer(Res::gridParams), &r.buffer(Res::weldedPositions), r.texels(Res::voxelRadiance), &r.buffer(Res::vertexRadiance), &r.buffer(Res::shadeCounters)});
    gpu::dispatchThreads(cmd, p.pipeline, {r.info.weldedVertexCount, 1, 1});
    recordShadeToDraw(ctx, cmd, p, r);
}

void recordShadeToDraw(const gpu::Context& ctx, VkCommandBuffer cmd, const ShadePass& p, const FrameResources& r) {
    if (r.info.drawVerticesAreWelded) return; // the draw reads vertexRadiance itself
    gpu::computeToComputeBarrier(ctx, cmd);
    const shader::ShadeDrawPush push{{r.info.drawVertexCount, 0, 0, 0}};
    gpu::bindCompute(ctx, cmd, p.toDraw, {&r.buffer(Res::vertexRadiance), &r.buffer(Res::drawWeldIds), &r.buffer(Res::drawRadiance)}, &push);
    gpu::dispatchThreads(cmd, p.toDraw, {r.info.drawVertexCount, 1, 1});
}

} // namespace stepmap::passes
