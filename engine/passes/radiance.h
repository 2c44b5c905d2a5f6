// radiance: eq. (5), I(v) = exp(-w(v)) per voxel and channel (radiance.comp); with several step
// maps the sum over the maps of weight_k exp(-w_k) (multi_shared.h).
// Reads: gridParams, stepMap (softStepMap with soft-min propagation), multiShares, flags. Writes: radiance.
#pragma once

#include "core/error.h"
#include "gpu/pipeline.h"
#include "passes/frame_resources.h"

namespace stepmap::passes {

struct RadiancePass {
    gpu::ComputePipeline pipeline;
};

// `maps` step maps (1: the paper's), `weighted`: by the clusters' shares (else weight 1 each).
Expected<RadiancePass> createRadiancePass(const gpu::Context& ctx, uint32_t maps = 1, bool weighted = false);
void destroyRadiancePass(const gpu::Context& ctx, RadiancePass& pass);
void recordRadiance(const gpu::Context& ctx, VkCommandBuffer cmd, const RadiancePass& pass, const FrameResources& r);

} // namespace stepmap::passes
