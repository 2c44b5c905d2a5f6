// The triangles the draw rasterizes: the mesh's own, or one of a chain of simplified copies chosen
// frame by frame for how large the object appears (RenderOptions::drawMesh).
//
// On lavapipe the draw is the largest pass of a frame of the scanned meshes: at 800x600 the bunny's
// 70k triangles are a few pixels across, each costs the driver's vertex stage, set-up and binning,
// and the rasterizer shades 4x4 blocks of pixels for every triangle that touches them, so most of
// its work for such small triangles is for pixels outside them. A copy of the mesh that strays
// from its surface by at most a pixel on screen looks the same except along the silhouette and in
// the highlights, by a few levels of 8-bit colour (docs/benchmarks.md).
//
// Each level is meshoptimizer's meshopt_simplify of the level before to about half its
// triangles, over the welded vertices (so render vertices split along seams neither look like
// borders nor come apart), with an open mesh's borders locked. Each corner then takes the render
// vertex of its welded vertex whose normal is nearest the new triangle's, so a hard edge keeps each
// side's normals. The deform pass, the shade pass and the draw's vertex buffers stay as they are:
// a level only draws fewer of the vertices. A level's error is its measured distance from the mesh
// in the rest pose (a deformation that stretches the mesh stretches it too), both ways: the mesh's
// vertices from the level's triangles and the level's centroids and edge midpoints from the mesh's
// triangles. meshoptimizer's own estimate was two to thirteen times smaller on the scanned meshes: it
// measures the kept vertices against the planes they replace, not the new triangles' interiors.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "core/mesh.h"

namespace stepmap::passes {

// A level is drawn only while its error appears at most this many pixels on screen (where the
// object is nearest the camera).
inline constexpr float kDrawLevelMaxPixels = 1.0f;
// Each level aims at this fraction of the triangles of the one before; the chain stops when a
// step removes less than a quarter of them, at kDrawLevelMinTriangles, or when a level's error
// reaches kDrawLevelMaxError of the mesh's extent (its longest side: a copy that coarse is only
// drawn for an object a hundred pixels across, which costs little to draw whole).
inline constexpr double kDrawLevelStep = 0.5;
inline constexpr size_t kDrawLevelMinTriangles = 256;
inline constexpr float kDrawLevelMaxError = 0.01f;

struct DrawLevel {
    uint32_t firstIndex = 0; // into DrawLevels::indices
    uint32_t indexCount = 0;
    float medianEdge = 0.0f; // the median over its triangles of their longest edge, object units (0 for level 0)
    float error = 0.0f;      // measured distance from the mesh's surface, object units (0 for level 0, the mesh itself)
};

struct DrawLevels {
    std::vector<uint32_t> indices; // every level's triangles, one after another, each in drawOrder
    std::vector<DrawLevel> levels; // levels[0] is the whole mesh; coarser levels follow, errors increasing
};

// Level 0 alone (`simplify` false), or the chain above. Empty for a mesh without triangles.
DrawLevels makeDrawLevels(const Mesh& mesh, bool simplify);

// The coarsest level whose error appears at most kDrawLevelMaxPixels on screen where the object
// is nearest the eye (the closest point of its object-space `bounds`, turned and scaled by
// `model`, its largest scale taken) in an image `imageHeight` pixels high with vertical field of
// view `fovYDegrees`. Level 0 when the eye is inside the bounds.
size_t chooseDrawLevel(const DrawLevels& levels, const glm::mat4& model, const Bounds& bounds, glm::vec3 eye,
                       float fovYDegrees, int imageHeight);

} // namespace stepmap::passes
