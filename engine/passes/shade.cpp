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

void recordShadeToDraw(RecordContext& r, const ShadePass& p, graph::StepId step) {
    const FrameInfo& f = r.info();
    if (f.drawVerticesAreWelded) return; // the draw reads vertexRadiance itself
    r.step(step);
    const shader::ShadeDrawPush push{{f.drawVertexCount, 0, 0, 0}};
    gpu::bindCompute(r.ctx(), r.cmd(), p.toDraw,
                     {&r.buffer(Res::vertexRadiance), &r.buffer(Res::drawWeldIds), &r.buffer(Res::drawRadiance)}, &push);
    gpu::dispatchThreads(r.cmd(), p.toDraw, {f.drawVertexCount, 1, 1});
}

graph::StepId declareShadeToDraw(const PassGraph& graph, PassDeclaration& pass) {
    if (graph.info().drawVerticesAreWelded) return {};
    pass.read(Res::drawWeldIds, Usage::StorageRead).write(Res::drawRadiance, Usage::StorageWrite);
    return pass.step("toDraw").read(Res::vertexRadiance, Usage::StorageRead).write(Res::drawRadiance, Usage::StorageWrite);
}

namespace {

void recordShade(RecordContext& r, const ShadePass& p) {
    r.step(p.steps.clear);
    vkCmdFillBuffer(r.cmd(), r.buffer(Res::shadeCounters).buffer, 0, VK_WHOLE_SIZE, 0);
    r.step(p.steps.shade);
    gpu::bindCompute(r.ctx(), r.cmd(), p.pipeline,
                     {&r.buffer(Res::gridParams), &r.buffer(Res::weldedPositions), r.texels(Res::voxelRadiance),
                      &r.buffer(Res::vertexRadiance), &r.buffer(Res::shadeCounters)});
    gpu::dispatchThreads(r.cmd(), p.pipeline, {r.info().weldedVertexCount, 1, 1});
    recordShadeToDraw(r, p, p.steps.toDraw);
}

} // namespace

graph::PassId addShadePass(PassGraph& graph, ShadePass& p) {
    PassDeclaration pass = graph.addPass("shade", [&p](RecordContext& r) { recordShade(r, p); });
    pass.read(Res::geometry, Usage::ParameterRead)
        .read(Res::gridParams, Usage::UniformRead)
        .read({Res::weldedPositions, Res::voxelRadiance}, Usage::StorageRead)
        .write({Res::vertexRadiance, Res::shadeCounters}, Usage::StorageWrite);
    p.steps.clear = pass.step("clear").write(Res::shadeCounters, Usage::TransferDst);
    p.steps.shade = pass.step("shade")
                        .write(Res::vertexRadiance, Usage::StorageWrite)
                        .write(Res::shadeCounters, Usage::StorageReadWrite);
    p.steps.toDraw = declareShadeToDraw(graph, pass);
    return pass;
}

} // namespace stepmap::passes
