// shade: per-vertex metaball interpolation of the surface voxels' radiance, eq. (6) in its
// normalised reading (shade.comp). One value per welded vertex, so seams do not show.
// Reads: gridParams, weldedPositions, radiance. Writes: vertexRadiance, shadeCounters.
#pragma once

#include "core/error.h"
#include "gpu/pipeline.h"
#include "passes/frame_resources.h"

namespace stepmap::passes {

struct ShadePass {
    gpu::ComputePipeline pipeline;
};

// `rgb`: three colour channels (else one, grey).
Expected<ShadePass> createShadePass(const gpu::Context& ctx, bool rgb);
void destroyShadePass(const gpu::Context& ctx, ShadePass& pass);
void recordShade(const gpu::Context& ctx, VkCommandBuffer cmd, const ShadePass& pass, const FrameResources& r);

} // namespace stepmap::passes
