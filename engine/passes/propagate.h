// propagate: the step map, eq. (3), on the GPU (propagate_init.comp, propagate_bricks.comp).
// The grid is cut into 4x4x4 bricks. propagate_init records each brick's solid voxels and puts
// the bricks holding surface voxels (the light's sources) on a work list; each round then relaxes
// every brick on the list to local convergence, in registers, and lists the neighbouring bricks
// whose halo it lowered, until a round lists none: the exact multi-source shortest path.
// The rounds are recorded ahead as indirect dispatches whose workgroup counts the rounds write
// themselves, so finished rounds cost almost nothing and no host round trip happens inside a
// frame. If the recorded rounds were not enough, the renderer records more (continuing from the
// current lists) until the control block reports an empty list.
// Reads: gridParams, voxelFlags, stepCost. Reads and writes: stepMap, propagateWork, propagateControl.
#pragma once

#include "core/error.h"
#include "gpu/pipeline.h"
#include "passes/frame_resources.h"
#include "passes/pass_graph.h"

namespace stepmap::passes {

struct PropagatePass {
    gpu::ComputePipeline init;   // per-brick solid masks and the first work list
    gpu::ComputePipeline bricks; // one round over a work list
    bool rgbTogether = false;    // propagate_bricks_rgb.comp: one work item per (map, brick) relaxes all three colours
    struct {
        graph::StepId reset, init, round;
    } steps; // addPropagatePass
};

// The rounds the next recording holds, which the renderer chooses before each submit: rounds
// first .. first + count - 1. With `restart` (first must be 0) the control block is reset and the
// first work list built first (a new step map); without, the rounds continue from the lists the
// previous recording left (a continuation within a frame).
struct PropagateRounds {
    uint32_t first = 0;
    uint32_t count = 8;
    bool restart = true;
};

// `sweepPairs`: forward + backward sweeps per brick visit before the brick is re-queued (>= 1).
// `rgbTogether` (RGB materials only): relax the three colour channels of a step map together, as a
// vec3 per voxel (propagate_bricks_rgb.comp), instead of one work item per channel plane.
Expected<PropagatePass> createPropagatePass(const gpu::Context& ctx, bool heterogeneous, uint32_t sweepPairs = 4,
                                            bool rgbTogether = false);
void destroyPropagatePass(const gpu::Context& ctx, PropagatePass& pass);

// Bricks per channel of a grid of `dims` voxels, and the uints the work buffer needs for them.
uint32_t propagateBrickCount(glm::ivec3 dims);
uint64_t propagateWorkWords(uint32_t brickCount, uint32_t channels);
// The "channels" the work lists hold per brick: every step-map plane, or with rgbTogether one per map.
uint32_t propagateWorkChannels(const FrameInfo& f, bool rgbTogether);

// Declares the pass (steps: reset, init, round) and records `rounds` (read when the pass records).
graph::PassId addPropagatePass(PassGraph& graph, PropagatePass& pass, const PropagateRounds& rounds);

// After the GPU finished the recorded rounds up to `nextRound`: true when propagation converged
// (the list that round would read is empty).
bool propagateConverged(const shader::PropagateControl& control, uint32_t nextRound);

} // namespace stepmap::passes
