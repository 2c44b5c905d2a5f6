// radiance: eq. (5), I(v) = exp(-w(v)) per voxel and channel (radiance.comp).
// Reads: gridParams, stepMap (softStepMap with soft-min propagation). Writes: radiance.
#pragma once

#include "core/error.h"
#include "gpu/pipeline.h"
#include "passes/frame_resources.h"

namespace stepmap::passes {

struct RadiancePass {
    gpu::ComputePipeline pipeline;
};

Expected<RadiancePass> createRadiancePass(const gpu::Context& ctx);
void destroyRadiancePass(const gpu::Context& ctx, RadiancePass& pass);
void recordRadiance(const gpu::Context& ctx, VkCommandBuffer cmd, const RadiancePass& pass, const FrameResources& r);

} // namespace stepmap::passes
