// Loading and checking meshes.
#pragma once

#include <filesystem>

#include "core/error.h"
#include "core/mesh.h"

namespace stepmap {

// Load every triangle primitive of a glTF 2.0 file (.glb or .gltf) in its default scene, with
// node transforms applied, into one mesh; then finalizeMesh. Errors name the file and the glTF
// element (mesh, primitive, accessor) that is wrong.
Expected<Mesh> loadGltf(const std::filesystem::path& path);

// Check and prepare a mesh for the engine: reject NaN/inf positions or normals, indices out of
// range, no triangles, or all vertices at one point; drop zero-area triangles (counted in
// degenerateTriangles); compute normals when missing (area-weighted); weld vertices by exact
// position (weldIndex, weldedPositions); count boundary edges (holes).
Expected<Mesh> finalizeMesh(Mesh mesh);

// Centre a mesh on the origin and scale it so its longest side is 1 (what --mesh does).
void normaliseMesh(Mesh& mesh);

// Procedural meshes (closed, outward-facing, counter-clockwise). Sizes in world units. Each comes
// back already through finalizeMesh (normals, weldIndex, weldedPositions filled). The sphere has
// its poles on y; the torus lies in the xy plane around the z axis (face-on to a camera on +z);
// the box and the plate (thin along z) have every face subdivided into a grid, with flat normals.
Mesh makeSphere(float radius = 0.5f, int segments = 48, int rings = 32);
// The sphere above with three round holes cut in it, facing +x, -y and +z, each `holeDegrees`
// in angular radius: an open mesh (boundaryEdges > 0) for testing voxelization of meshes that
// are not watertight. Every vertex is kept, so its bounds are the closed sphere's.
Mesh makeHoledSphere(float radius = 0.5f, float holeDegrees = 25.0f);
Mesh makeTorus(float majorRadius = 0.35f, float minorRadius = 0.15f, int segments = 64, int sides = 32);
Mesh makeBox(glm::vec3 halfExtent = glm::vec3(0.5f, 0.3f, 0.2f));
Mesh makePlate(float width = 1.0f, float height = 0.7f, float thickness = 0.05f); // a thin box

} // namespace stepmap
