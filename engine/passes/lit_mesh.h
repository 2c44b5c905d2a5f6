// The triangles the voxelize and light passes read (and the CPU reference's voxelize and light):
// the mesh's own, or a simplified copy of them when the mesh is much finer than the voxel grid.
// The draw and the shade pass always take the whole mesh; only the grid (which voxels are solid,
// which are surface voxels and how each surface voxel is lit) comes from the lit mesh.
//
// The simplified copy (meshoptimizer's meshopt_simplify, which keeps the topology and the mesh's
// borders and uses a subset of its vertices) strays from the mesh's surface by at most
// kLitMeshMaxError voxels by meshoptimizer's measure (its quadric error estimate; the tests
// check sample points of a simplified sphere against the bound). Its vertices are welded vertices of the mesh, so a deformation moves
// both alike. Voxelize and light cost about in proportion to the triangles (on lavapipe the
// light pass is the largest of the compute passes), and triangles much smaller than a voxel only
// repeat what their neighbours tell the grid: at N = 32 the scanned bunny's 70k triangles are
// about half a voxel across.
#pragma once

#include <cstdint>
#include <vector>

#include "core/mesh.h"

namespace stepmap::passes {

// The simplified copy's largest distance from the mesh's surface, in voxels.
inline constexpr float kLitMeshMaxError = 0.2f;
// and it keeps at least this many triangles per h^2 of the mesh's surface (h the voxel edge):
// on average a triangle covers half a voxel's face or less.
inline constexpr double kLitMeshTrianglesPerVoxelArea = 2.0;

struct LitMesh {
    std::vector<uint32_t> indices; // three per triangle, into Mesh::weldedPositions
    bool simplified = false;
    float error = 0.0f;            // simplified: its distance from the mesh's surface as meshoptimizer estimates it, object units
};

// The mesh's triangles over its welded vertices, in the mesh's order.
std::vector<uint32_t> weldedTriangles(const Mesh& mesh);

// `mode` 0: the mesh's own triangles. 1: simplified within kLitMeshMaxError * voxelSize (the
// mesh's own where that removes nothing). -1: simplified only when that keeps at most half of
// the triangles, else the mesh's own.
LitMesh makeLitMesh(const Mesh& mesh, float voxelSize, int mode);

} // namespace stepmap::passes
