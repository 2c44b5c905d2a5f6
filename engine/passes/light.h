// light: eq. (1)-(2) for the lights of lightList (light_shared.h). Accumulates, per surface voxel, the area-weighted
// Lambert term of the triangles touching it (light_accumulate.comp), then turns it into the
// source depth a = -ln(e T) and starts the step map at w = a (light_sources.comp).
// Reads: gridParams, lightList, weldedPositions, weldedIndices, surfaceBits (these three through their
// texel views, passes/voxelize.h createMeshViews), flags. Writes: accum, sourceDepth, stepMap,
// sourceCounters.
#pragma once

#include "core/error.h"
#include "gpu/pipeline.h"
#include "passes/frame_resources.h"

namespace stepmap::passes {

struct LightPass {
    gpu::ComputePipeline accumulate;
    gpu::ComputePipeline sources;
};

Expected<LightPass> createLightPass(const gpu::Context& ctx);
void destroyLightPass(const gpu::Context& ctx, LightPass& pass);
void recordLight(const gpu::Context& ctx, VkCommandBuffer cmd, const LightPass& pass, const FrameResources& r);

} // namespace stepmap::passes
