#include "passes/thickness.h"

#include "thickness_shared.h"

namespace stepmap::passes {

Expected<ThicknessPass> createThicknessPass(const gpu::Context& ctx, bool transmit) {
    const auto SB = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, UB = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
    ThicknessPass pass;
    auto map = gpu::createComputePipeline(ctx, {"thickness_map.comp", {UB, SB, SB, SB}, 0, {STEPMAP_WG_LINEAR, 1, 1}, {}});
    if (!map) return map.error();
    pass.map = *map;
    auto shade = gpu::createComputePipeline(ctx, {"thickness_shade.comp", {UB, UB, SB, SB, SB, SB}, 0, {STEPMAP_WG_LINEAR, 1, 1}, {/* TRANSMIT = */ transmit}});
    if (!shade) {
        destroyThicknessPass(ctx, pass);
        return shade.error();
    }
    pass.shade = *shade;
    return pass;
}

void destroyThicknessPass(const gpu::Context& ctx, ThicknessPass& p) {
    gpu::destroyComputePipeline(ctx, p.map);
    gpu::destroyComputePipeline(ctx, p.shade);
}

namespace {

// The radiance buffer the draw reads (draw.h): the welded vertices' when they are the render ones.
Res drawnRadiance(const FrameInfo& f) { return f.drawVerticesAreWelded ? Res::vertexRadiance : Res::drawRadiance; }

void recordLightDepth(RecordContext& r, const ThicknessPass& p) {
    r.step(p.steps.clear);
    vkCmdFillBuffer(r.cmd(), r.buffer(Res::lightDepthMaps).buffer, 0, VK_WHOLE_SIZE, STEPMAP_THICKNESS_EMPTY);
    r.step(p.steps.rasterize);
    gpu::bindCompute(r.ctx(), r.cmd(), p.map,
                     {&r.buffer(Res::thicknessParams), &r.buffer(Res::weldedPositions), &r.buffer(Res::weldedIndices),
                      &r.buffer(Res::lightDepthMaps)});
    gpu::dispatchThreads(r.cmd(), p.map, {r.info().triangleCount, r.info().thicknessLights, 1});
}

void recordThicknessShade(RecordContext& r, const ThicknessPass& p) {
    gpu::bindCompute(r.ctx(), r.cmd(), p.shade,
                     {&r.buffer(Res::thicknessParams), &r.buffer(Res::lightList), &r.buffer(Res::drawPositions),
                      &r.buffer(Res::drawNormals), &r.buffer(Res::lightDepthMaps), &r.buffer(drawnRadiance(r.info()))});
    gpu::dispatchThreads(r.cmd(), p.shade, {r.info().drawVertexCount, 1, 1});
}

} // namespace

graph::PassId addLightDepthPass(PassGraph& graph, ThicknessPass& p) {
    PassDeclaration pass = graph.addPass("lightdepth", [&p](RecordContext& r) { recordLightDepth(r, p); });
    pass.read({Res::geometry, Res::light}, Usage::ParameterRead)
        .read(Res::thicknessParams, Usage::UniformRead)
        .read({Res::weldedPositions, Res::weldedIndices}, Usage::StorageRead)
        .write(Res::lightDepthMaps, Usage::StorageReadWrite);
    p.steps.clear = pass.step("clear").write(Res::lightDepthMaps, Usage::TransferDst);
    p.steps.rasterize = pass.step("rasterize").write(Res::lightDepthMaps, Usage::StorageReadWrite);
    return pass;
}

graph::PassId addThicknessShadePass(PassGraph& graph, ThicknessPass& p, const char* name) {
    PassDeclaration pass = graph.addPass(name, [&p](RecordContext& r) { recordThicknessShade(r, p); });
    pass.read({Res::geometry, Res::light, Res::medium}, Usage::ParameterRead)
        .read({Res::thicknessParams, Res::lightList}, Usage::UniformRead)
        .read({Res::drawPositions, Res::drawNormals, Res::lightDepthMaps}, Usage::StorageRead)
        .write(drawnRadiance(graph.info()), Usage::StorageWrite);
    return pass;
}

} // namespace stepmap::passes
