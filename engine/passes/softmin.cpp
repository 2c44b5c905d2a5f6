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

void recordSoftmin(const gpu::Context& ctx, VkCommandBuffer cmd, const SoftminPass& p,
                   const FrameResources& r, float tau, uint32_t sweeps, bool restart) {
    const uint32_t threads = r.info.voxelCount() * r.info.channels;
    const uint32_t groups = (threads + STEPMAP_WG_LINEAR - 1) / STEPMAP_WG_LINEAR;
    if (restart) {
        // The exact step map was just written by the propagation's compute dispatches (the frame
        // graph's barrier covers compute reads only), and the previous frame's radiance pass read
        // softStepMap and this pass's control block: make both safe for the transfers below.
        gpu::computeToTransferBarrier(ctx, cmd);
        shader::SoftminControl init{};
        init.dispatch = glm::uvec4(groups, 1, 1, 0);
        init.state = glm::uvec4(0, groups, 0, 0);
        vkCmdUpdateBuffer(cmd, r.buffer(Res::softminControl).buffer, 0, sizeof init, &init);
        VkBufferCopy copy{0, 0, VkDeviceSize(threads) * 4};
        vkCmdCopyBuffer(cmd, r.buffer(Res::stepMap).buffer, r.buffer(Res::softStepMap).buffer, 1, &copy);
        gpu::transferToComputeBarrier(ctx, cmd);
    }
    const shader::SoftminPush sweep{{1.0f / tau, tau, 0.0f, 0.0f},
                                    {STEPMAP_SOFTMIN_SWEEP, r.info.voxelCount(), r.info.channels, 0}};
    const shader::SoftminPush control{{1.0f / tau, tau, 0.0f, 0.0f},
                                      {STEPMAP_SOFTMIN_CONTROL, r.info.voxelCount(), r.info.channels, 0}};
    for (uint32_t i = 0; i < sweeps; ++i) {
        gpu::bindCompute(
            ctx, cmd, p.pipeline,
            {&r.buffer(Res::gridParams), &r.buffer(Res::stepCost), &r.buffer(Res::sourceDepth), &r.buffer(Res::stepMap), &r.buffer(Res::softStepMap), &r.buffer(Res::softminControl)}, &sweep);
        vkCmdDispatchIndirect(cmd, r.buffer(Res::softminControl).buffer, 0);
        gpu::computeToComputeBarrier(ctx, cmd);
        gpu::bindCompute(
            ctx, cmd, p.pipeline,
            {&r.buffer(Res::gridParams), &r.buffer(Res::stepCost), &r.buffer(Res::sourceDepth), &r.buffer(Res::stepMap), &r.buffer(Res::softStepMap), &r.buffer(Res::softminControl)},
            &control);
        vkCmdDispatch(cmd, 1, 1, 1);
        gpu::computeToComputeBarrier(ctx, cmd);
    }
}

bool softminConverged(const shader::SoftminControl& control) {
    return control.dispatch.x == 0;
}

} // namespace stepmap::passes
