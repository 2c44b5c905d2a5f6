// CPU reference of the deform pass (engine/passes/deform.*): the same per-vertex arithmetic
// (shaders/shared/deform_shared.h), written as plain loops, and the grid that follows the object.
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include "core/grid.h"
#include "core/mesh.h"
#include "deform_shared.h"
#include "scene/animation.h"

namespace stepmap::reference {

// A deformed frame: one position per welded vertex (what voxelize, light and shade use) and one
// unit normal per render vertex (what the draw pass uses). Render vertex v sits at
// weldedPositions[weldIndex[v]].
struct DeformedMesh {
    std::vector<glm::vec3> weldedPositions;
    std::vector<glm::vec3> normals;
};

// The procedural part of DeformParams (kind, axes, rest bounds, strength) for `deform`; the
// window fields are left zero (see followGrid).
shader::DeformParams proceduralParams(const ProceduralDeform& deform);

// Twist, bend or breathe of the mesh's welded rest positions. Normals turn with the surface: each
// render vertex's rest normal through the deformer's Jacobian at its rest point
// (deformProceduralNormal), normalised. So the mesh keeps its own normals, hard edges and smooth
// seams alike, and a deformer at zero strength leaves them as they are.
DeformedMesh deformProcedural(const Mesh& mesh, const shader::DeformParams& params, bool withNormals = true);

// Skinning and morph targets of `anim` (loaded with the mesh) in `pose`: per welded vertex,
// p = transformPoint(blendJoints(joints, weights), bind + sum_k w_k delta_k); per render vertex the
// bind normal plus its morph deltas through transformNormal of the welded vertex's blend, normalised.
DeformedMesh deformAnimated(const Mesh& mesh, const MeshAnimation& anim, const Pose& pose, bool withNormals = true);

// Exact bounds of a point set (empty set: a zero box).
Bounds pointBounds(const std::vector<glm::vec3>& points);

// The grid of a deformed frame: the capacity grid (params.windowDims, voxel size params.window.w)
// placed by fitWindowOrigin around `deformed`. `fits` says whether windowHolds.
GridSpec followGrid(const Bounds& deformed, const shader::DeformParams& params, bool* fits = nullptr);

} // namespace stepmap::reference
