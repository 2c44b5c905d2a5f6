#include "passes/screen_space.h"

#include "screen_space_shared.h"

namespace stepmap::passes {

Expected<ScreenSpacePass> createScreenSpacePass(const gpu::Context& ctx) {
    const auto SB = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, UB = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
    const auto SI = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE;
    ScreenSpacePass pass;
    for (bool vertical : {false, true}) {
        auto p = gpu::createComputePipeline(
            ctx, {"screen_space_blur.comp", {UB, SI, SB}, 0, {STEPMAP_SS_WG, STEPMAP_SS_WG, 1}, {/* VERTICAL = */ vertical}});
        if (!p) {
            destroyScreenSpacePass(ctx, pass);
            return p.error();
        }
        (vertical ? pass.vertical : pass.horizontal) = *p;
    }
    return pass;
}

void destroyScreenSpacePass(const gpu::Context& ctx, ScreenSpacePass& p) {
    gpu::destroyComputePipeline(ctx, p.horizontal);
    gpu::destroyComputePipeline(ctx, p.vertical);
}

namespace {

void recordBlur(RecordContext& r, const ScreenSpacePass& p) {
    r.step(p.steps.horizontal);
    const VkExtent2D extent = r.image(Res::colour).extent;
    const glm::uvec3 pixels{extent.width, extent.height, 1};
    gpu::bindCompute(r.ctx(), r.cmd(), p.horizontal,
                     {&r.buffer(Res::screenSpaceParams), gpu::BufferBinding::storageImage(r.image(Res::colour).view),
                      &r.buffer(Res::screenSpaceRows)});
    gpu::dispatchThreads(r.cmd(), p.horizontal, pixels);
    r.step(p.steps.vertical);
    gpu::bindCompute(r.ctx(), r.cmd(), p.vertical,
                     {&r.buffer(Res::screenSpaceParams), gpu::BufferBinding::storageImage(r.image(Res::colour).view),
                      &r.buffer(Res::screenSpaceRows)});
    gpu::dispatchThreads(r.cmd(), p.vertical, pixels);
}

} // namespace

graph::PassId addScreenSpaceBlurPass(PassGraph& graph, ScreenSpacePass& p) {
    PassDeclaration pass = graph.addPass("ssblur", [&p](RecordContext& r) { recordBlur(r, p); });
    pass.read({Res::view, Res::look}, Usage::ParameterRead)
        .read(Res::screenSpaceParams, Usage::UniformRead)
        // The draw's depth, which the blur does not touch, orders it after the draw: colour cannot,
        // as both passes read and write it (an attachment and a storage image).
        .read(Res::depth, Usage::StorageRead)
        .write({Res::screenSpaceRows, Res::colour}, Usage::StorageReadWrite);
    // The horizontal step only reads the colour image, but declares it read and written: the
    // barrier into it (the layout transition from the draw's attachment) must make the image visible
    // to the vertical step's writes too, which a read-only access would not.
    p.steps.horizontal =
        pass.step("horizontal").write(Res::colour, Usage::StorageReadWrite).write(Res::screenSpaceRows, Usage::StorageWrite);
    p.steps.vertical = pass.step("vertical").read(Res::screenSpaceRows, Usage::StorageRead).write(Res::colour, Usage::StorageWrite);
    return pass;
}

} // namespace stepmap::passes
