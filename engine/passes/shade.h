// shade: per-vertex metaball interpolation of the surface voxels' radiance, eq. (6) in its
// normalised reading (shade.comp). One value per welded vertex, so seams do not show.
// Then each vertex of the draw mesh takes its welded vertex's value (shade_draw.comp), so that
// the draw reads it as a vertex attribute; not needed when the render vertices are the welded
// ones (FrameResources::drawVerticesAreWelded).
// Reads: gridParams, weldedPositions, radiance, drawWeldIds. Writes: vertexRadiance, shadeCounters,
// drawRadiance.
#pragma once

#include "core/error.h"
#include "gpu/pipeline.h"
#include "passes/frame_resources.h"

namespace stepmap::passes {

struct ShadePass {
    gpu::ComputePipeline pipeline;
    gpu::ComputePipeline toDraw; // shade_draw.comp
};

// `rgb`: three colour channels (else one, grey).
Expected<ShadePass> createShadePass(const gpu::Context& ctx, bool rgb);
void destroyShadePass(const gpu::Context& ctx, ShadePass& pass);
void recordShade(const gpu::Context& ctx, VkCommandBuffer cmd, const ShadePass& pass, const FrameResources& r);
// The copy of vertexRadiance to the draw's vertices alone (after another shade, such as the fluence
// method's recordFluenceShade, wrote vertexRadiance).
void recordShadeToDraw(const gpu::Context& ctx, VkCommandBuffer cmd, const ShadePass& pass, const FrameResources& r);

} // namespace stepmap::passes
