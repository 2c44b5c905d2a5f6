// radiance: eq. (5), I(v) = exp(-w(v)) per voxel and channel (radiance.comp); with several step
// maps the sum over the maps of weight_k exp(-w_k) (multi_shared.h).
// Reads: gridParams, stepMap (softStepMap with soft-min propagation), multiShares, voxelFlags,
// surfaceBits. Writes: voxelRadiance.
#pragma once

#include "core/error.h"
#include "gpu/pipeline.h"
#include "passes/frame_resources.h"
#include "passes/pass_graph.h"

namespace stepmap::passes {

struct RadiancePass {
    gpu::ComputePipeline surface; // the frame's: the surface voxels only, every other voxel the marker
    gpu::ComputePipeline whole;   // every voxel (readGrid)
    struct {
        graph::StepId clear, surface;
    } steps; // addRadiancePass
};

// `maps` step maps (1: the paper's), `weighted`: by the clusters' shares (else weight 1 each).
Expected<RadiancePass> createRadiancePass(const gpu::Context& ctx, uint32_t maps = 1, bool weighted = false);
void destroyRadiancePass(const gpu::Context& ctx, RadiancePass& pass);

// Declares the pass and records the frame's radiance: I at the surface voxels, which are all that
// shade reads, and STEPMAP_RADIANCE_NOT_SURFACE (-0.0) at every other voxel (steps: clear, the fill;
// surface, a thread per column and channel over its surface bits).
graph::PassId addRadiancePass(PassGraph& graph, RadiancePass& pass);

// I at every voxel, the sign bit set where the voxel is not a surface voxel (the same value as the
// pass's at the surface voxels): what Renderer::readGrid returns, for the grid dump and the
// comparisons with the CPU reference. Outside the frame graph: the caller places the barriers.
void recordRadianceWholeGrid(const gpu::Context& ctx, VkCommandBuffer cmd, const RadiancePass& pass, const FrameResources& r);

} // namespace stepmap::passes
