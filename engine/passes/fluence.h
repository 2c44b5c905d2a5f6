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
// Reads: gridParams, fluenceParams, lightList, welded mesh, flags, surfaceBits, cost.
// Writes: fluenceSource, fluenceMatrix, fluencePhi, fluenceRhs, fluenceControl, fluencePartials,
// fluenceShadow, fluenceLightDepth, radiance.
#pragma once

#include <vector>

#include "core/error.h"
#include "core/material.h"
#include "fluence_shared.h"
#include "gpu/pipeline.h"
#include "passes/frame_resources.h"

namespace stepmap::passes {

struct FluencePass {
    gpu::ComputePipeline shadow, depth, source, operatorRows, coarsen, smooth, restrictResidual, prolong, norm, check, exitance,
        exitanceWhole, shade;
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

// Record the solve: with `restart` the source, the system and a first convergence test, then
// `cycles` V-cycles (each with its test), then the exitance. `lightCount`: the scene's lights. `clearFluence`: the fluence buffer is
// new (its content undefined): start it at 0 instead of last frame's.
void recordFluence(const gpu::Context& ctx, VkCommandBuffer cmd, const FluencePass& pass, const FrameResources& r,
                   uint32_t cycles, bool restart, bool clearFluence, int lightCount);

// shade with the near-surface terms (shade_fluence.comp) into vertexRadiance; `eye` the camera in
// the object's frame. (recordShadeToDraw then copies it to the draw's vertices.)
void recordFluenceShade(const gpu::Context& ctx, VkCommandBuffer cmd, const FluencePass& pass, const FrameResources& r, glm::vec3 eye);

// The exitance at every voxel (sign bit set off the surface), for Renderer::readGrid.
void recordFluenceExitanceWholeGrid(const gpu::Context& ctx, VkCommandBuffer cmd, const FluencePass& pass, const FrameResources& r);

// After the GPU ran the recorded cycles: converged (or stopped by the cap).
inline bool fluenceFinished(const shader::FluenceControl& control) { return control.state.y != 0; }

} // namespace stepmap::passes
