// multi: the sources of several step maps (multi_shared.h; CPU: reference::multiSources), after
// the light pass and before propagate, which then relaxes maps x colour channels planes at once.
// Source clusters of one light: one dispatch of propagate_multi_sources.comp splits the light
// pass's sources a into the maps and sums each cluster's share. One map per light: for each light,
// light_accumulate.comp with that light alone (mapLights, one list per light) into mapAccum, then
// propagate_multi_sources.comp turns those sums into the light's map.
// Reads: gridParams, voxelFlags, sourceDepth; per light also weldedPositions, weldedIndices,
// surfaceBits, mapLights. Writes: stepMap, mapSources, multiShares; per light also mapLightSums.
#pragma once

#include "core/error.h"
#include "gpu/pipeline.h"
#include "light_shared.h"
#include "multi_shared.h"
#include "passes/frame_resources.h"
#include "passes/pass_graph.h"

namespace stepmap::passes {

struct MultiPass {
    gpu::ComputePipeline accumulate; // light_accumulate.comp (per-light maps only)
    gpu::ComputePipeline sources;    // propagate_multi_sources.comp
    struct {
        graph::StepId clearShares, clearSums, accumulate, sources;
    } steps; // addMultiSourcesPass
};

// The cluster sectors' tangent and bitangent (reference::clusterFrame), which the renderer sets
// before each submit from the lights and the grid.
struct MultiClusters {
    glm::vec3 tangent{0.0f}, bitangent{0.0f};
};

Expected<MultiPass> createMultiPass(const gpu::Context& ctx, bool perLight);
void destroyMultiPass(const gpu::Context& ctx, MultiPass& pass);

// Bytes between the per-light lists in mapLights (a multiple of the uniform offset alignment).
VkDeviceSize multiLightStride(const gpu::Context& ctx);
// Per-light maps: write light k of `lights` as a one-light list at k * multiLightStride.
void writeMultiLights(const gpu::Context& ctx, FrameResources& r, const shader::LightList& lights);

// Declares the pass and records it: source clusters (steps clearShares, sources) or, for one map per
// light, per light clearSums, accumulate and sources. `clusters` is read when the pass records.
graph::PassId addMultiSourcesPass(PassGraph& graph, MultiPass& pass, const MultiClusters& clusters);

// The maps' weights from the share sums the last frame left (host-visible), as radiance.comp
// computes them: 1 each for per-light maps.
std::vector<float> multiWeights(const FrameResources& r);

} // namespace stepmap::passes
