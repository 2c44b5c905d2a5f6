// softmin: the soft-min propagation variant (softmin_shared.h; CPU: reference::softminPropagate),
// after the exact step map. The first recording copies w* into softStepMap and resets the control
// block; each sweep (an indirect dispatch) recomputes every voxel below the cutoff in place, and a
// one-thread control step after it empties the later sweeps' dispatches once a sweep changed
// nothing. If the recorded sweeps were not enough, the renderer records more (without restart).
// Reads: gridParams, cost, sourceDepth, stepMap. Writes: softStepMap, softminControl.
#pragma once

#include "core/error.h"
#include "gpu/pipeline.h"
#include "passes/frame_resources.h"
#include "softmin_shared.h"

namespace stepmap::passes {

struct SoftminPass {
    gpu::ComputePipeline pipeline;
};

Expected<SoftminPass> createSoftminPass(const gpu::Context& ctx, bool heterogeneous);
void destroySoftminPass(const gpu::Context& ctx, SoftminPass& pass);

// Record `sweeps` sweeps at temperature tau (> 0); with `restart`, start from the exact step map.
void recordSoftmin(const gpu::Context& ctx, VkCommandBuffer cmd, const SoftminPass& pass,
                   const FrameResources& r, float tau, uint32_t sweeps, bool restart);

// After the GPU ran the recorded sweeps: true when the last one that ran changed nothing.
bool softminConverged(const shader::SoftminControl& control);

} // namespace stepmap::passes
