// The per-frame DensityWarp (shaders/shared/density_shared.h) that takes a deformed voxel back
// to the rest pose, where the density field is defined, so the field moves and bends with the mesh.
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include "density_shared.h"
#include "render/deform_frame.h"

namespace stepmap {

// The warp at `seconds` of a deforming scene: the procedural deformer's parameters (twist, bend
// and breathe are inverted exactly on the GPU), or for a glTF animation the affine map
// averageJointMatrix(rest pose) * inverse(averageJointMatrix(this frame's pose)).
shader::DensityWarp densityWarpAt(const DeformFrame& frame, const Mesh& mesh, double seconds);

// The joint matrices averaged with each joint's total skin weight over the welded vertices as
// its weight. Where every vertex moves with one rigid transform (node animation, or all joints
// alike) this is that transform, so the warp above is exact; for a skin it is the mean motion.
glm::mat4 averageJointMatrix(const MeshAnimation& animation, const std::vector<glm::mat4>& jointMatrices);

} // namespace stepmap
