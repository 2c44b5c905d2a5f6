// fluence: the diffusion solve on the voxel grid that replaces the step map when
// propagation.method is "fluence" (fluence_shared.h; CPU: reference/fluence.h). In one pass:
// the light's power deposited in the solid voxels (fluence_source.comp), the finest level's system
// (fluence_operator.comp) and the coarser levels' Galerkin operators (fluence_coarsen.comp), then
// multigrid V-cycles (red-black Gauss-Seidel smoothing, restriction of the residual, prolongation
// of the correction), warm-started from the last frame's fluence, each followed by a convergence
// test that empties every later dispatch once the relative residual reaches the tolerance or the
// cycles reach the hard cap; last, the surface voxels' exitance into the radiance grid that shade
// reads. A continuation (restart false) records more cycles without rebuilding the system.
// With single scattering on, also the light-depth volume (fluence_source.comp's MODE_DEPTH), which
// shade_fluence.comp reads (recordFluenceShade) with the directional exit.
// Reads: gridParams, fluenceParams, lightList, weldedPositions, weldedIndices, voxelFlags,
// surfaceBits, stepCost. Writes: fluenceSource, fluenceMatrix, fluencePhi, fluenceRhs,
// fluenceControl, fluencePartials, fluenceShadow, fluenceLightDepth, voxelRadiance.
#pragma once

#include <vector>

#include "core/error.h"
#include "core/material.h"
#include "fluence_shared.h"
#include "gpu/pipeline.h"
#include "passes/frame_resources.h"
#include "passes/pass_graph.h"
#include "passes/shade.h"

namespace stepmap::passes {

struct FluencePass {
    gpu::ComputePipeline shadow, depth, source, operatorRows, coarsen, smooth, restrictResidual, prolong, norm, check, exitance,
        exitanceWhole, shade;
    struct {
        graph::StepId clear, shadow, source, operatorRows, coarsen, norm, check, smooth, restrictResidual, prolong,
            clearRadiance, exitance;    // addFluencePass
        graph::StepId shadeClear, shade, shadeToDraw; // addFluenceShadePass
    } steps;
};

// What the next recording of the solve holds, which the renderer chooses before each submit: with
// `restart`, the source, the system and a first convergence test, then `cycles` V-cycles (each
// with its test), then the exitance; without, a continuation of the last submit's solve.
// `clearFluence`: the fluence buffer is new (its content undefined), so the solve starts at 0
// instead of the last frame's fluence. `lightCount`: the scene's lights.
struct FluenceSolve {
    uint32_t cycles = 8;
    bool restart = true;
    bool clearFluence = true;
    int lightCount = 1;
};

// The camera in the object's frame, for the near-surface shade; the renderer sets it before each submit.
struct FluenceView {
    glm::vec3 eye{0.0f};
};

Expected<FluencePass> createFluencePass(const gpu::Context& ctx, uint32_t channels, bool heterogeneous);
void destroyFluencePass(const gpu::Context& ctx, FluencePass& pass);

// The multigrid hierarchy of a grid: level 0 is the grid itself, each next level halves every
// axis (rounding up) until no axis has more than STEPMAP_FLUENCE_COARSEST_CELLS cells.
struct FluenceLevels {
    uint32_t count = 0;
    glm::ivec3 dims[STEPMAP_FLUENCE_MAX_LEVELS]{};
    uint64_t first[STEPMAP_FLUENCE_MAX_LEVELS]{}; // the level's first cell in the all-levels arrays
    uint64_t totalCells = 0;
};
FluenceLevels fluenceLevels(glm::ivec3 gridDims);

// The uniform block for a medium (the object's coefficients, reference::fluenceMedium's values) on
// a grid.
shader::FluenceParams fluenceParams(const Material& objectMaterial, const PropagationSettings& settings, glm::ivec3 gridDims,
                                    uint32_t channels);

// Buffer sizes, bytes.
uint64_t fluenceSourceBytes(uint64_t voxels, uint32_t channels);
uint64_t fluenceCellBytes(glm::ivec3 gridDims, uint32_t channels, uint32_t bytesPerCell);
uint64_t fluenceShadowBytes(uint64_t voxels);     // the self-shadows and the chords
uint64_t fluenceLightDepthBytes(uint64_t voxels);
// shade_fluence.comp's normalRefs: per welded vertex the render vertices whose normals it sums.
std::vector<uint32_t> weldedNormalRefs(const std::vector<uint32_t>& weldIndex, size_t weldedCount);
uint64_t fluencePartialsBytes(uint64_t voxels, uint32_t channels);

// Declares the solve's pass and records `solve` (read when the pass records). Steps: clear,
// shadow, source, operator, coarsen, norm, check, smooth, restrict, prolong, clearRadiance,
// exitance; each binds every buffer of the solve and declares how it uses each.
graph::PassId addFluencePass(PassGraph& graph, FluencePass& pass, const FluenceSolve& solve);

// The shade pass of the fluence method with its near-surface terms (shade_fluence.comp) into
// vertexRadiance, then shade's copy to the draw's vertices; `view` is read when the pass records.
// In place of passes::addShadePass when the terms depend on the camera.
graph::PassId addFluenceShadePass(PassGraph& graph, FluencePass& pass, ShadePass& shade, const FluenceView& view);

// The exitance at every voxel (sign bit set off the surface), for Renderer::readGrid. Outside the
// frame graph: the caller places the barriers.
void recordFluenceExitanceWholeGrid(const gpu::Context& ctx, VkCommandBuffer cmd, const FluencePass& pass, const FrameResources& r);

// After the GPU ran the recorded cycles: converged (or stopped by the cap).
inline bool fluenceFinished(const shader::FluenceControl& control) { return control.state.y != 0; }

} // namespace stepmap::passes
