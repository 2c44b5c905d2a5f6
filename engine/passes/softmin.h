// softmin: the soft-min propagation variant (softmin_shared.h; CPU: reference::softminPropagate),
// after the exact step map. The first recording copies w* into softStepMap and resets the control
// block; each sweep (an indirect dispatch) recomputes every voxel below the cutoff in place, and a
// one-thread control step after it empties the later sweeps' dispatches once a sweep changed
// nothing. If the recorded sweeps were not enough, the renderer records more (without restart).
// Reads: gridParams, stepCost, sourceDepth, stepMap. Writes: softStepMap, softminControl.
#pragma once

#include "core/error.h"
#include "gpu/pipeline.h"
#include "passes/frame_resources.h"
#include "passes/pass_graph.h"
#include "softmin_shared.h"

namespace stepmap::passes {

struct SoftminPass {
    gpu::ComputePipeline pipeline;
    struct {
        graph::StepId start, sweep, check;
    } steps; // addSoftminPass
};

// The sweeps the next recording holds, which the renderer chooses before each submit: `count`
// sweeps at `temperature` tau (> 0); with `restart`, from the exact step map (else a continuation).
struct SoftminSweeps {
    uint32_t count = 16;
    float temperature = 0.05f;
    bool restart = true;
};

Expected<SoftminPass> createSoftminPass(const gpu::Context& ctx, bool heterogeneous);
void destroySoftminPass(const gpu::Context& ctx, SoftminPass& pass);
// Declares the pass (steps: start, sweep, check) and records `sweeps` (read when the pass records).
graph::PassId addSoftminPass(PassGraph& graph, SoftminPass& pass, const SoftminSweeps& sweeps);

// After the GPU ran the recorded sweeps: true when the last one that ran changed nothing.
bool softminConverged(const shader::SoftminControl& control);

} // namespace stepmap::passes
