// light: eq. (1)-(2) for the lights of lightList (light_shared.h). Accumulates, per surface voxel, the area-weighted
// Lambert term of the triangles touching it (light_accumulate.comp: one or two triangles a thread,
// LightTypes::pairs), then turns it into the
// source depth a = -ln(e T) and starts the step map at w = a (light_sources.comp).
// Reads: gridParams, lightList, weldedPositions, weldedIndices, surfaceBits (these three through their
// texel views). Writes: lightSums, sourceDepth, stepMap (filled with +inf, then the sources),
// sourceCounters. Steps: clear (the fills), accumulate, sources (addLightPass).
#pragma once

#include <vector>

#include "core/error.h"
#include "gpu/pipeline.h"
#include "core/mesh.h"
#include "passes/frame_resources.h"
#include "passes/pass_graph.h"
#include "light_shared.h"

namespace stepmap::passes {

// The lights light_accumulate.comp is compiled for (its specialisation constants,
// light_shared.h): their number and their types, 2 bits each. lavapipe runs every branch of a
// shader, masked, so the general loop over a uniform number of lights of any type paid for the
// point and spot code even for one directional light. `count` -1 is the general shader.
// `pairs`: two triangles a thread (STEPMAP_LIGHT_SPEC_PAIRS), for triangles small against a voxel
// (useTrianglePairs).
struct LightTypes {
    int32_t count = -1;
    uint32_t types = 0;
    bool pairs = false;
    bool operator==(const LightTypes&) const = default;
};

// The specialisation for `list` (count.x lights, each one's type in place.w).
LightTypes lightTypesOf(const shader::LightList& list, bool pairs);

// The order the GPU passes keep the mesh's triangles in (the welded index buffer): by the Morton
// code of each triangle's centroid, so neighbouring threads (SIMD lanes) get neighbouring
// triangles, with similar loop counts, and the light pass's pairs lie side by side. order[k] is
// the mesh's triangle at GPU position k. The passes that read the triangles do not depend on
// their order (integer and XOR atomics).
std::vector<uint32_t> spatialTriangleOrder(const Mesh& mesh);
// The same for the triangles `welded` (three indices each into mesh.weldedPositions: the lit mesh,
// passes/lit_mesh.h); order[k] is its triangle at GPU position k.
std::vector<uint32_t> spatialTriangleOrder(const Mesh& mesh, const std::vector<uint32_t>& welded);

// Whether the light pass should take two triangles a thread: when the mesh's triangles are small
// against a voxel (median longest side of their bounding boxes under `voxelSize`), so two
// neighbours usually fit one 4x4x4 box of candidates. Measured on the bunny: faster at N = 16-64,
// slower at N = 128, where its triangles are larger than a voxel.
bool useTrianglePairs(const Mesh& mesh, float voxelSize);
// The same for the triangles `welded` over mesh.weldedPositions (the lit mesh).
bool useTrianglePairs(const Mesh& mesh, const std::vector<uint32_t>& welded, float voxelSize);

struct LightPass {
    gpu::ComputePipeline accumulate; // the variant useLightTypes chose last
    LightTypes current;              // and what it was compiled for
    gpu::ComputePipeline sources;
    // One accumulate pipeline per light setup met so far, kept until destroyLightPass.
    std::vector<std::pair<LightTypes, gpu::ComputePipeline>> variants;
    struct {
        graph::StepId clear, accumulate, sources;
    } steps; // addLightPass
};

Expected<LightPass> createLightPass(const gpu::Context& ctx, LightTypes lights);
void destroyLightPass(const gpu::Context& ctx, LightPass& pass);
// Makes `lights`' accumulate pipeline the one the pass binds, compiling it the first time.
Status useLightTypes(const gpu::Context& ctx, LightPass& pass, LightTypes lights);
// Declares the pass (its reads, writes and steps) and records it with `pass`'s pipelines.
graph::PassId addLightPass(PassGraph& graph, LightPass& pass);

} // namespace stepmap::passes
