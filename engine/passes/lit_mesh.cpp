#include "passes/lit_mesh.h"

#include <algorithm>

#include <meshoptimizer.h>

namespace stepmap::passes {

std::vector<uint32_t> weldedTriangles(const Mesh& mesh) {
    std::vector<uint32_t> welded(mesh.indices.size());
    for (size_t i = 0; i < welded.size(); ++i) welded[i] = mesh.weldIndex[mesh.indices[i]];
    return welded;
}

LitMesh makeLitMesh(const Mesh& mesh, float voxelSize, int mode) {
    LitMesh lit;
    lit.indices = weldedTriangles(mesh);
    if (mode == 0 || lit.indices.empty() || !(voxelSize > 0.0f)) return lit;
    const float* positions = &mesh.weldedPositions[0].x;
    const size_t vertices = mesh.weldedPositions.size();
    // meshopt_simplify's error is relative to the mesh's extent (meshopt_simplifyScale).
    const float scale = meshopt_simplifyScale(positions, vertices, sizeof(glm::vec3));
    if (!(scale > 0.0f)) return lit;
    // It stops at whichever comes first: the error bound, or triangles of about half a voxel's face
    // on average (kLitMeshTrianglesPerVoxelArea per h^2 of surface). Larger triangles would spread
    // each one's facing over more surface voxels (eq. 2 adds a triangle's whole area to every
    // voxel it touches) and take the light pass's slow path for triangles beyond a 4x4x4 box.
    double area = 0.0;
    for (size_t t = 0; t + 2 < lit.indices.size(); t += 3) {
        const glm::vec3 a = mesh.weldedPositions[lit.indices[t]], b = mesh.weldedPositions[lit.indices[t + 1]],
                        c = mesh.weldedPositions[lit.indices[t + 2]];
        area += 0.5 * double(glm::length(glm::cross(b - a, c - a)));
    }
    const double targetTriangles = kLitMeshTrianglesPerVoxelArea * area / (double(voxelSize) * voxelSize);
    const size_t targetIndices = size_t(std::min(targetTriangles, double(lit.indices.size() / 3))) * 3;
    std::vector<uint32_t> simplified(lit.indices.size());
    float relativeError = 0.0f;
    // The borders of an open mesh stay where they are, so its holes keep their shape.
    const size_t count = meshopt_simplify(simplified.data(), lit.indices.data(), lit.indices.size(), positions, vertices,
                                          sizeof(glm::vec3), targetIndices, kLitMeshMaxError * voxelSize / scale,
                                          meshopt_SimplifyLockBorder, &relativeError);
    const bool worth = mode == 1 ? count < lit.indices.size() : 2 * count <= lit.indices.size();
    if (!worth || count == 0) return lit;
    simplified.resize(count);
    lit.indices = std::move(simplified);
    lit.simplified = true;
    lit.error = relativeError * scale;
    return lit;
}

} // namespace stepmap::passes
