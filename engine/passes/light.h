// light: eq. (1)-(2) for the lights of lightList (light_shared.h). Accumulates, per surface voxel, the area-weighted
// Lambert term of the triangles touching it (light_accumulate.comp), then turns it into the
// source depth a = -ln(e T) and starts the step map at w = a (light_sources.comp).
// Reads: gridParams, lightList, weldedPositions, weldedIndices, surfaceBits (these three through their
// texel views, passes/voxelize.h createMeshViews), flags. Writes: accum, sourceDepth, stepMap,
// sourceCounters.
#pragma once

#include <vector>

#include "core/error.h"
#include "gpu/pipeline.h"
#include "passes/frame_resources.h"
#include "light_shared.h"

namespace stepmap::passes {

// The lights light_accumulate.comp is compiled for (its specialisation constants,
// light_shared.h): their number and their types, 2 bits each. lavapipe runs every branch of a
// shader, masked, so the general loop over a uniform number of lights of any type paid for the
// point and spot code even for one directional light. `count` -1 is the general shader.
struct LightTypes {
    int32_t count = -1;
    uint32_t types = 0;
    bool operator==(const LightTypes&) const = default;
};

// The specialisation for `list` (count.x lights, each one's type in place.w).
LightTypes lightTypesOf(const shader::LightList& list);

struct LightPass {
    gpu::ComputePipeline accumulate; // the variant useLightTypes chose last
    gpu::ComputePipeline sources;
    // One accumulate pipeline per light setup met so far, kept until destroyLightPass.
    std::vector<std::pair<LightTypes, gpu::ComputePipeline>> variants;
};

Expected<LightPass> createLightPass(const gpu::Context& ctx, LightTypes lights);
void destroyLightPass(const gpu::Context& ctx, LightPass& pass);
// Makes `lights`' accumulate pipeline the one recordLight binds, compiling it the first time.
Status useLightTypes(const gpu::Context& ctx, LightPass& pass, LightTypes lights);
void recordLight(const gpu::Context& ctx, VkCommandBuffer cmd, const LightPass& pass, const FrameResources& r);

} // namespace stepmap::passes
