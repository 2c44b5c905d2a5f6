// deform: the current positions and normals of a deforming mesh, every frame it moves
// (deform.comp, deform_normals.comp, deform_draw.comp, deform_fit.comp). Procedural deformers
// (twist, bend, breathe) recompute area-weighted normals over the welded vertices (face normals
// once per triangle in deform_faces.comp, summed per vertex); glTF meshes get
// morph targets and linear blend skinning with normals through the skinning matrices. The pass
// also reduces the deformed bounds and places the grid around them on the GPU (GridParams.origin),
// so the frame needs no host round trip. Exists only for a deforming scene: a static mesh has
// neither these buffers nor this pass.
// Reads: deformParams, the rest data below, weldedIndices, drawWeldIds. Writes: weldedPositions,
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
    gpu::Buffer restNormals;      // vec4 per render vertex: bind normals (animated)
    gpu::Buffer skins;            // {uvec4 joints, vec4 weights} per welded vertex (animated)
    gpu::Buffer jointMatrices;    // mat4 per joint (animated, host-visible, written per frame)
    gpu::Buffer morphWeights;     // float per morph target (animated, host-visible, written per frame)
    gpu::Buffer positionDeltas;   // vec4 per target and welded vertex (animated)
    gpu::Buffer normalDeltas;     // vec4 per target and render vertex (animated)
    gpu::Buffer adjacencyStart;   // uint per welded vertex + 1: where its triangle list starts (procedural)
    gpu::Buffer adjacencyTriangles; // triangle indices, grouped by welded vertex, in index order (procedural)
    gpu::Buffer faceNormals;      // vec4 per triangle: faceNormal, area-weighted (procedural)
    gpu::Buffer weldedNormals;    // vec4 per welded vertex (procedural; only for deform_draw.comp, so not written when it does not run)
    gpu::Buffer bounds;           // DeformBounds (host-visible: the host reads the chosen origin after the frame)
    // Texel-buffer views the shaders read through (lavapipe gathers a texel load for all lanes at
    // once, where a storage-buffer read is one load per lane): restPositions (both modes, for
    // deform.comp), and faceNormals, adjacencyTriangles and adjacencyStart (procedural, for
    // deform_normals.comp).
    VkBufferView restPositionTexels = VK_NULL_HANDLE;
    VkBufferView faceNormalTexels = VK_NULL_HANDLE;
    VkBufferView adjacencyTexels = VK_NULL_HANDLE;
    VkBufferView adjacencyStartTexels = VK_NULL_HANDLE;
    uint32_t renderVertexCount = 0;
    uint32_t jointCount = 0;
    uint32_t morphTargets = 0;
};

struct DeformPass {
    bool animated = false;
    // Procedural deformer on a mesh whose render vertices are its welded vertices, in order
    // (weldIsIdentity): deform.comp and deform_normals.comp write the draw's positions and normals
    // themselves, and deform_draw.comp does not run.
    bool drawFromWelded = false;
    gpu::ComputePipeline vertices;
    gpu::ComputePipeline faces;
    gpu::ComputePipeline normals;
    gpu::ComputePipeline draw;    // deform_draw.comp; not created when drawFromWelded
    gpu::ComputePipeline fit;
};

// Whether every render vertex of `mesh` is its own welded vertex (no split seams, same order).
bool weldIsIdentity(const Mesh& mesh);

// `drawFromWelded` (procedural deformers only, see DeformPass) needs weldIsIdentity(mesh).
Expected<DeformPass> createDeformPass(const gpu::Context& ctx, bool animated, bool drawFromWelded = false);
void destroyDeformPass(const gpu::Context& ctx, DeformPass& pass);

// Creates and fills the rest data for `mesh`: its MeshAnimation when `animated`, else its welded
// rest positions and the welded-vertex -> triangles adjacency.
// After passes::createMeshViews, which checks the mesh's index and welded vertex counts against
// the device's texel-buffer limit (the procedural normals' views hold one element per index, and
// one per welded vertex plus one, at most).
// triangleOrder: the GPU's order of the triangles (passes::spatialTriangleOrder); the normals'
// adjacency lists name the triangles by their GPU position but keep the mesh's order, so the sums
// are those of the CPU reference.
Expected<DeformResources> createDeformResources(const gpu::Context& ctx, const Mesh& mesh, bool animated,
                                                const std::vector<uint32_t>& triangleOrder);
void destroyDeformResources(const gpu::Context& ctx, DeformResources& resources);

// Writes this frame's parameters (and, when animated, the pose) into the host-visible buffers.
void writeDeformFrame(DeformResources& resources, const shader::DeformParams& params, const Pose* pose);

// The result of the GPU's fit in the last finished frame.
shader::DeformBounds readDeformBounds(const DeformResources& resources);

void recordDeform(const gpu::Context& ctx, VkCommandBuffer cmd, const DeformPass& pass, const DeformResources& d,
                  const FrameResources& r);

} // namespace stepmap::passes
