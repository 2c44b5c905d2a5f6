// deform: the current positions and normals of a deforming mesh, every frame it moves
// (deform.comp, deform_fit.comp, deform_draw.comp). Procedural deformers (twist, bend, breathe)
// turn each vertex's rest normal through the deformer's Jacobian (deformProceduralNormal in
// deform_shared.h); glTF meshes get morph targets and linear blend skinning with normals through
// the skinning matrices. The pass also reduces the deformed bounds and places the grid around
// them on the GPU (GridParams.origin), so the frame needs no host round trip. Exists only for a
// deforming scene: a static mesh has neither these buffers nor this pass.
// Reads: deformParams, the rest data (deformRestPositions ... deformNormalDeltas), drawWeldIds.
// Writes: weldedPositions, drawPositions, drawNormals, gridParams (origin), deformBounds.
#pragma once

#include "core/error.h"
#include "core/mesh.h"
#include "deform_shared.h"
#include "gpu/pipeline.h"
#include "passes/frame_resources.h"
#include "passes/pass_graph.h"
#include "scene/animation.h"

namespace stepmap::passes {

struct DeformPass {
    bool animated = false;
    // Procedural deformer on a mesh whose render vertices are its welded vertices, in order
    // (weldIsIdentity): deform.comp writes the draw's positions and normals itself, and
    // deform_draw.comp does not run.
    bool drawFromWelded = false;
    gpu::ComputePipeline vertices;
    gpu::ComputePipeline draw;    // deform_draw.comp; not created when drawFromWelded
    gpu::ComputePipeline fit;
    struct {
        graph::StepId clear, vertices, fitAndDraw;
    } steps; // addDeformPass
};

// Whether every render vertex of `mesh` is its own welded vertex (no split seams, same order).
bool weldIsIdentity(const Mesh& mesh);

// `drawFromWelded` (procedural deformers only, see DeformPass) needs weldIsIdentity(mesh).
Expected<DeformPass> createDeformPass(const gpu::Context& ctx, bool animated, bool drawFromWelded = false);
void destroyDeformPass(const gpu::Context& ctx, DeformPass& pass);

// Fills the deform pass's rest data (frame_resources.h: deformRestPositions ... deformNormalDeltas)
// for `mesh`: its MeshAnimation when `skinned`, else its welded rest positions and its render
// vertices' rest normals.
Status uploadDeformRest(const gpu::Context& ctx, FrameResources& r, const Mesh& mesh, bool skinned);

// Writes this frame's parameters (and, when skinned, the pose) into the host-visible buffers.
void writeDeformFrame(FrameResources& r, const shader::DeformParams& params, const Pose* pose);

// The result of the GPU's fit in the last finished frame.
shader::DeformBounds readDeformBounds(const FrameResources& r);

// Declares the pass (steps: clear, vertices, fitAndDraw) and records it with `pass`'s pipelines.
graph::PassId addDeformPass(PassGraph& graph, DeformPass& pass);

} // namespace stepmap::passes
