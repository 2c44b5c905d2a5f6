// propagate: the step map, eq. (3), on the GPU (propagate.comp, propagate_control.comp).
// Each round walks every row of the grid along x, y and z, forwards and backwards; rounds repeat
// until one changes nothing. The rounds are recorded ahead, with indirect dispatches that the
// control shader zeroes on convergence, so finished rounds cost almost nothing and no host round
// trip happens inside a frame. If the recorded rounds were not enough, the renderer records more
// (continuing from the current values) until the control block reports convergence.
// Reads: gridParams, flags, cost. Reads and writes: stepMap. Writes: control.
#pragma once

#include "core/error.h"
#include "gpu/pipeline.h"
#include "passes/frame_resources.h"

namespace stepmap::passes {

struct PropagatePass {
    gpu::ComputePipeline walk; // the row walk; the axis is a push constant
    gpu::ComputePipeline control;
};

Expected<PropagatePass> createPropagatePass(const gpu::Context& ctx, bool heterogeneous);
void destroyPropagatePass(const gpu::Context& ctx, PropagatePass& pass);

// Record `rounds` rounds for every channel. With `restart` the control blocks are reset first
// (a new step map); without, the rounds continue channels that have not converged yet.
void recordPropagate(const gpu::Context& ctx, VkCommandBuffer cmd, const PropagatePass& pass, const FrameResources& r,
                     uint32_t rounds, bool restart);

// The indirect arguments that start a channel's walks (all rows of each axis).
shader::PropagateControl initialControl(const PropagatePass& pass, const FrameResources& r);

} // namespace stepmap::passes
