// The thickness technique (docs/method.md, "Baseline techniques"), two passes in place of every
// voxel pass:
// - lightdepth (thickness_map.comp): each light's depth map of the object's nearest faces, the
//   mesh's triangles rasterized by a compute shader (one thread per triangle and light, atomicMin);
//   rendered every frame from weldedPositions, so a deforming mesh's map follows it.
//   Reads: thicknessParams, weldedPositions, weldedIndices. Writes: lightDepthMaps.
// - thickness (thickness_shade.comp): per render vertex, the thickness along each light from the
//   map and the radiance it lets through (diffusion theory in a slab), or the lit face's diffuse
//   reflectance (thickness_shared.h). Reads: thicknessParams, lightList, drawPositions, drawNormals,
//   lightDepthMaps. Writes: drawRadiance (vertexRadiance when the render vertices are the welded ones),
//   which the draw reads.
// The CPU reference is reference/thickness.h.
#pragma once

#include "core/error.h"
#include "gpu/pipeline.h"
#include "passes/frame_resources.h"
#include "passes/pass_graph.h"

namespace stepmap::passes {

struct ThicknessPass {
    gpu::ComputePipeline map;   // thickness_map.comp
    gpu::ComputePipeline shade; // thickness_shade.comp
    struct {
        graph::StepId clear, rasterize;
    } steps; // addLightDepthPass
};

// `transmit` false: the shading pass gives the lit faces' reflectance alone (the screen-space
// technique's irradiance, passes/screen_space.h).
Expected<ThicknessPass> createThicknessPass(const gpu::Context& ctx, bool transmit = true);
void destroyThicknessPass(const gpu::Context& ctx, ThicknessPass& pass);

// The maps' bytes: `lights` maps of mapSize^2 texels, 4 bytes each.
inline uint64_t lightDepthMapBytes(uint64_t mapSize, uint64_t lights) { return mapSize * mapSize * lights * 4; }

// Declares the light depth maps' pass (steps: clear, rasterize) and the shading pass (named `name`:
// "thickness", or "irradiance" for the screen-space technique), and records them with `pass`'s pipelines.
graph::PassId addLightDepthPass(PassGraph& graph, ThicknessPass& pass);
graph::PassId addThicknessShadePass(PassGraph& graph, ThicknessPass& pass, const char* name = "thickness");

} // namespace stepmap::passes
