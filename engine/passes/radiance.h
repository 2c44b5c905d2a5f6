// radiance: eq. (5), I(v) = exp(-w(v)) per voxel and channel (radiance.comp); with several step
// maps the sum over the maps of weight_k exp(-w_k) (multi_shared.h).
// Reads: gridParams, stepMap (softStepMap with soft-min propagation), multiShares, flags,
// surfaceBits. Writes: radiance.
#pragma once

#include "core/error.h"
#include "gpu/pipeline.h"
#include "passes/frame_resources.h"

namespace stepmap::passes {

struct RadiancePass {
    gpu::ComputePipeline surface; // the frame's: the surface voxels only, every other voxel the marker
    gpu::ComputePipeline whole;   // every voxel (readGrid)
};

// `maps` step maps (1: the paper's), `weighted`: by the clusters' shares (else weight 1 each).
Expected<RadiancePass> createRadiancePass(const gpu::Context& ctx, uint32_t maps = 1, bool weighted = false);
void destroyRadiancePass(const gpu::Context& ctx, RadiancePass& pass);

// The frame's radiance: I at the surface voxels, which are all that shade reads, and
// STEPMAP_RADIANCE_NOT_SURFACE (-0.0) at every other voxel (a fill, then a thread per column and
// channel over its surface bits).
void recordRadiance(const gpu::Context& ctx, VkCommandBuffer cmd, const RadiancePass& pass, const FrameResources& r);

// I at every voxel, the sign bit set where the voxel is not a surface voxel (the same value as
// recordRadiance's at the surface voxels): what Renderer::readGrid returns, for the grid dump and
// the comparisons with the CPU reference.
void recordRadianceWholeGrid(const gpu::Context& ctx, VkCommandBuffer cmd, const RadiancePass& pass, const FrameResources& r);

} // namespace stepmap::passes
