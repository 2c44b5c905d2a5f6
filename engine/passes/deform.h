// deform: the current positions and normals of a deforming mesh, every frame it moves
// (deform.comp, deform_fit.comp, deform_draw.comp). Procedural deformers (twist, bend, breathe)
// turn each vertex's rest normal through the deformer's Jacobian (deformProceduralNormal in
// deform_shared.h); glTF meshes get morph targets and linear blend skinning with normals through
// the skinning matrices. The pass also reduces the deformed bounds and places the grid around
// them on the GPU (GridParams.origin), so the frame needs no host round trip. Exists only for a
// deforming scene: a static mesh has neither these buffers nor this pass.
// Reads: deformParams, the rest data below, drawWeldIds. Writes: weldedPositions,
// drawPositions, drawNormals, gridParams (origin), deformBounds.
#pragma once

#include "core/error.h"
#include "core/mesh.h"
#include "deform_shared.h"
#include "gpu/pipeline.h"
#include "passes/frame_resources.h"
#include "scene/animation.h"

namespace stepmap::passes {

// The deform pass's own buffers. Those only one mode uses are 16-byte placeholders in the other.
struct DeformResources {
    bool animated = false;        // glTF skin/morph (true) or a procedural deformer (false)
    gpu::Buffer params;           // DeformParams (uniform, host-visible, written per frame)
    gpu::Buffer restPositions;    // vec4 per welded vertex: rest (procedural) or bind (animated) positions
    gpu::Buffer restNormals;      // vec4 per render vertex: rest (procedural) or bind (animated) normals
    gpu::Buffer skins;            // {uvec4 joints, vec4 weights} per welded vertex (animated)
    gpu::Buffer jointMatrices;    // mat4 per joint (animated, host-visible, written per frame)
    gpu::Buffer morphWeights;     // float per morph target (animated, host-visible, written per frame)
    gpu::Buffer positionDeltas;   // vec4 per target and welded vertex (animated)
    gpu::Buffer normalDeltas;     // vec4 per target and render vertex (animated)
    gpu::Buffer bounds;           // DeformBounds (host-visible: the host reads the chosen origin after the frame)
    // Texel-buffer views deform.comp reads through (lavapipe gathers a texel load for all lanes at
    // once, where a storage-buffer read is one load per lane).
    VkBufferView restPositionTexels = VK_NULL_HANDLE;
    VkBufferView restNormalTexels = VK_NULL_HANDLE;
    uint32_t renderVertexCount = 0;
    uint32_t jointCount = 0;
    uint32_t morphTargets = 0;
};

struct DeformPass {
    bool animated = false;
    // Procedural deformer on a mesh whose render vertices are its welded vertices, in order
    // (weldIsIdentity): deform.comp writes the draw's positions and normals itself, and
    // deform_draw.comp does not run.
    bool drawFromWelded = false;
    gpu::ComputePipeline vertices;
    gpu::ComputePipeline draw;    // deform_draw.comp; not created when drawFromWelded
    gpu::ComputePipeline fit;
};

// Whether every render vertex of `mesh` is its own welded vertex (no split seams, same order).
bool weldIsIdentity(const Mesh& mesh);

// `drawFromWelded` (procedural deformers only, see DeformPass) needs weldIsIdentity(mesh).
Expected<DeformPass> createDeformPass(const gpu::Context& ctx, bool animated, bool drawFromWelded = false);
void destroyDeformPass(const gpu::Context& ctx, DeformPass& pass);

// Creates and fills the rest data for `mesh`: its MeshAnimation when `animated`, else its welded
// rest positions and its render vertices' rest normals. After passes::createMeshViews, which
// checks the mesh's welded and render vertex counts against the device's texel-buffer limit.
Expected<DeformResources> createDeformResources(const gpu::Context& ctx, const Mesh& mesh, bool animated);
void destroyDeformResources(const gpu::Context& ctx, DeformResources& resources);

// Writes this frame's parameters (and, when animated, the pose) into the host-visible buffers.
void writeDeformFrame(DeformResources& resources, const shader::DeformParams& params, const Pose* pose);

// The result of the GPU's fit in the last finished frame.
shader::DeformBounds readDeformBounds(const DeformResources& resources);

void recordDeform(const gpu::Context& ctx, VkCommandBuffer cmd, const DeformPass& pass, const DeformResources& d,
                  const FrameResources& r);

} // namespace stepmap::passes
