// light: eq. (1)-(2) for the lights of lightList (light_shared.h). Accumulates, per surface voxel, the area-weighted
// Lambert term of the triangles touching it (light_accumulate.comp), then turns it into the
// source depth a = -ln(e T) and starts the step map at w = a (light_sources.comp).
// Reads: gridParams, lightList, weldedPositions, lightIndices, surfaceBits, flags. Writes: accum, sourceDepth, stepMap,
// sourceCounters.
// Where the device has subgroup vote and arithmetic in compute shaders, the accumulation sums the
// hits of a subgroup's lanes on the same voxel before its atomics (light_accumulate_merge.comp);
// the result is the same.
#pragma once

#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "core/error.h"
#include "gpu/pipeline.h"
#include "passes/frame_resources.h"

namespace stepmap::passes {

struct LightPass {
    gpu::ComputePipeline accumulate;
    gpu::ComputePipeline sources;
    bool subgroupMerge = false; // light_accumulate_merge.comp rather than light_accumulate.comp
};

// The triangles of `indices` (3 per triangle, into `positions`) in the Morton order of their
// centroids, for FrameResources::lightIndices: neighbouring threads of the light pass then reach
// neighbouring voxels (cache lines and the subgroup sums above). The light sums do not depend on
// the order. Computed once from the rest pose; a deforming mesh stays close to it.
std::vector<uint32_t> lightTriangleOrder(std::span<const glm::vec3> positions, std::span<const uint32_t> indices);

// Whether the device can run light_accumulate_merge.comp.
bool subgroupMergeSupported(const gpu::Context& ctx);

// allowSubgroupMerge = false: always light_accumulate.comp (the tests compare the two).
Expected<LightPass> createLightPass(const gpu::Context& ctx, bool allowSubgroupMerge = true);
void destroyLightPass(const gpu::Context& ctx, LightPass& pass);
void recordLight(const gpu::Context& ctx, VkCommandBuffer cmd, const LightPass& pass, const FrameResources& r);

} // namespace stepmap::passes
