#include "passes/softmin.h"

namespace stepmap::passes {

Expected<SoftminPass> createSoftminPass(const gpu::Context& ctx, bool heterogeneous) {
    const auto SB = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, UB = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
    auto p = gpu::createComputePipeline(ctx, {"propagate_softmin.comp",
                                              {UB, SB, SB, SB, SB, SB},
                                              sizeof(shader::SoftminPush),
                                              {STEPMAP_WG_LINEAR, 1, 1},
                                              {/* HETEROGENEOUS = */ heterogeneous}});
    if (!p) return p.error();
    return SoftminPass{*p};
}

void destroySoftminPass(const gpu::Context& ctx, SoftminPass& p) {
    gpu::destroyComputePipeline(ctx, p.pipeline);
}

namespace {

void recordSoftmin(RecordContext& r, const SoftminPass& p, const SoftminSweeps& sweeps) {
    const FrameInfo& f = r.info();
    VkCommandBuffer cmd = r.cmd();
    const uint32_t threads = f.voxelCount() * f.channels;
    const uint32_t groups = (threads + STEPMAP_WG_LINEAR - 1) / STEPMAP_WG_LINEAR;
    if (sweeps.restart) {
        r.step(p.steps.start);
        shader::SoftminControl init{};
        init.dispatch = glm::uvec4(groups, 1, 1, 0);
        init.state = glm::uvec4(0, groups, 0, 0);
        vkCmdUpdateBuffer(cmd, r.buffer(Res::softminControl).buffer, 0, sizeof init, &init);
        VkBufferCopy copy{0, 0, VkDeviceSize(threads) * 4};
        vkCmdCopyBuffer(cmd, r.buffer(Res::stepMap).buffer, r.buffer(Res::softStepMap).buffer, 1, &copy);
    }
    const float tau = sweeps.temperature;
    const shader::SoftminPush sweep{{1.0f / tau, tau, 0.0f, 0.0f}, {STEPMAP_SOFTMIN_SWEEP, f.voxelCount(), f.channels, 0}};
    const shader::SoftminPush check{{1.0f / tau, tau, 0.0f, 0.0f}, {STEPMAP_SOFTMIN_CONTROL, f.voxelCount(), f.channels, 0}};
    for (uint32_t i = 0; i < sweeps.count; ++i) {
        for (bool sweepStep : {true, false}) {
            r.step(sweepStep ? p.steps.sweep : p.steps.check);
            gpu::bindCompute(r.ctx(), cmd, p.pipeline,
                             {&r.buffer(Res::gridParams), &r.buffer(Res::stepCost), &r.buffer(Res::sourceDepth),
                              &r.buffer(Res::stepMap), &r.buffer(Res::softStepMap), &r.buffer(Res::softminControl)},
                             sweepStep ? &sweep : &check);
            if (sweepStep)
                vkCmdDispatchIndirect(cmd, r.buffer(Res::softminControl).buffer, 0);
            else
                vkCmdDispatch(cmd, 1, 1, 1);
        }
    }
}

} // namespace

graph::PassId addSoftminPass(PassGraph& graph, SoftminPass& p, const SoftminSweeps& sweeps) {
    PassDeclaration pass = graph.addPass("softmin", [&p, &sweeps](RecordContext& r) { recordSoftmin(r, p, sweeps); });
    pass.read({Res::medium, Res::cutoff}, Usage::ParameterRead)
        .read(Res::gridParams, Usage::UniformRead)
        .read({Res::stepCost, Res::sourceDepth, Res::stepMap}, Usage::StorageRead)
        .write({Res::softStepMap, Res::softminControl}, Usage::StorageReadWrite);
    // The first recording copies w* into softStepMap and resets the control block.
    p.steps.start = pass.step("start")
                        .read(Res::stepMap, Usage::TransferSrc)
                        .write({Res::softStepMap, Res::softminControl}, Usage::TransferDst);
    // A sweep (an indirect dispatch) recomputes every voxel below the cutoff; the check after it
    // empties the later sweeps' dispatches once a sweep changed nothing. One shader does both (a
    // push constant picks), so each step declares what either can write.
    p.steps.sweep = pass.step("sweep")
                        .read(Res::stepMap, Usage::StorageRead)
                        .read(Res::softminControl, Usage::IndirectRead)
                        .write({Res::softStepMap, Res::softminControl}, Usage::StorageReadWrite);
    p.steps.check = pass.step("check")
                        .read(Res::stepMap, Usage::StorageRead)
                        .write({Res::softStepMap, Res::softminControl}, Usage::StorageReadWrite);
    return pass;
}

bool softminConverged(const shader::SoftminControl& control) {
    return control.dispatch.x == 0;
}

} // namespace stepmap::passes
