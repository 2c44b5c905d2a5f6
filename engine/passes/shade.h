// shade: per-vertex metaball interpolation of the surface voxels' radiance, eq. (6) in its
// normalised reading (shade.comp). One value per welded vertex, so seams do not show.
// Then each vertex of the draw mesh takes its welded vertex's value (shade_draw.comp), so that
// the draw reads it as a vertex attribute; not needed when the render vertices are the welded
// ones (FrameInfo::drawVerticesAreWelded).
// Reads: gridParams, weldedPositions, voxelRadiance, drawWeldIds. Writes: vertexRadiance,
// shadeCounters, drawRadiance.
#pragma once

#include "core/error.h"
#include "gpu/pipeline.h"
#include "passes/frame_resources.h"
#include "passes/pass_graph.h"

namespace stepmap::passes {

struct ShadePass {
    gpu::ComputePipeline pipeline;
    gpu::ComputePipeline toDraw; // shade_draw.comp
    struct {
        graph::StepId clear, shade, toDraw;
    } steps; // addShadePass
};

// `rgb`: three colour channels (else one, grey).
Expected<ShadePass> createShadePass(const gpu::Context& ctx, bool rgb);
void destroyShadePass(const gpu::Context& ctx, ShadePass& pass);
// Declares the pass (steps: clear, shade, toDraw) and records it with `pass`'s pipelines.
graph::PassId addShadePass(PassGraph& graph, ShadePass& pass);

// The copy of vertexRadiance to the draw's vertices alone, for a pass that wrote vertexRadiance
// (also the fluence method's shade, passes/fluence.h): declareShadeToDraw adds its reads, writes and
// step to `pass` and returns the step (none when the render vertices are the welded ones);
// recordShadeToDraw records it in that step.
graph::StepId declareShadeToDraw(const PassGraph& graph, PassDeclaration& pass);
void recordShadeToDraw(RecordContext& r, const ShadePass& pass, graph::StepId step);

} // namespace stepmap::passes
