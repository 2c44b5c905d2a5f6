// The lit mesh (passes/lit_mesh.h): the mesh's own welded triangles unless asked for the
// simplified copy, which stays within a fifth of a voxel of the surface, keeps a closed mesh
// closed and consistently wound, keeps an open mesh's borders, uses only the mesh's own welded
// vertices, and keeps about two triangles per voxel face of surface.
#include <cmath>
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "passes/lit_mesh.h"
#include "scene/mesh_io.h"

namespace stepmap {
namespace {

// Undirected welded edges and how many triangles use each.
std::map<std::pair<uint32_t, uint32_t>, int> edgeUses(const std::vector<uint32_t>& indices) {
    std::map<std::pair<uint32_t, uint32_t>, int> uses;
    for (size_t t = 0; t + 2 < indices.size(); t += 3)
        for (int k = 0; k < 3; ++k) {
            uint32_t a = indices[t + k], b = indices[t + (k + 1) % 3];
            ++uses[{std::min(a, b), std::max(a, b)}];
        }
    return uses;
}

std::vector<std::pair<uint32_t, uint32_t>> boundaryEdges(const std::vector<uint32_t>& indices) {
    std::vector<std::pair<uint32_t, uint32_t>> edges;
    for (const auto& [edge, n] : edgeUses(indices))
        if (n == 1) edges.push_back(edge);
    return edges;
}

double surfaceArea(const Mesh& mesh, const std::vector<uint32_t>& indices) {
    double area = 0.0;
    for (size_t t = 0; t + 2 < indices.size(); t += 3) {
        const glm::vec3 a = mesh.weldedPositions[indices[t]], b = mesh.weldedPositions[indices[t + 1]],
                        c = mesh.weldedPositions[indices[t + 2]];
        area += 0.5 * double(glm::length(glm::cross(b - a, c - a)));
    }
    return area;
}

TEST(LitMesh, FullIsTheMeshsOwnWeldedTriangles) {
    const Mesh mesh = makeSphere(0.5f, 256, 128);
    const passes::LitMesh lit = passes::makeLitMesh(mesh, 1.0f / 16.0f, 0);
    EXPECT_FALSE(lit.simplified);
    EXPECT_EQ(lit.error, 0.0f);
    EXPECT_EQ(lit.indices, passes::weldedTriangles(mesh));
    ASSERT_EQ(lit.indices.size(), mesh.indices.size());
    for (size_t i = 0; i < lit.indices.size(); ++i) EXPECT_EQ(lit.indices[i], mesh.weldIndex[mesh.indices[i]]);
}

TEST(LitMesh, AFineSphereIsSimplifiedWithinAFifthOfAVoxel) {
    const float radius = 0.5f, h = 1.0f / 16.0f;
    const Mesh mesh = makeSphere(radius, 256, 128); // 65k triangles, each far smaller than a voxel
    const passes::LitMesh lit = passes::makeLitMesh(mesh, h, -1);
    ASSERT_TRUE(lit.simplified);
    ASSERT_EQ(lit.indices.size() % 3, 0u);
    const size_t triangles = lit.indices.size() / 3;
    EXPECT_LE(2 * triangles, mesh.triangleCount());
    EXPECT_GT(lit.error, 0.0f);
    EXPECT_LE(lit.error, passes::kLitMeshMaxError * h);
    // About kLitMeshTrianglesPerVoxelArea triangles per h^2 of surface: it stops at that count.
    const double target = passes::kLitMeshTrianglesPerVoxelArea * surfaceArea(mesh, passes::weldedTriangles(mesh)) / (h * h);
    EXPECT_GE(double(triangles), 0.95 * target);
    EXPECT_LE(double(triangles), 1.05 * target);
    // The mesh's own welded vertices, a closed surface wound outwards, near the sphere: every
    // corner is a vertex of the mesh (on the sphere), and each triangle's centroid and edge
    // midpoints lie within the bound (a fifth of a voxel) of it, the chord of the fine mesh
    // (under 2e-4 here) aside.
    for (uint32_t v : lit.indices) ASSERT_LT(v, mesh.weldedPositions.size());
    EXPECT_TRUE(boundaryEdges(lit.indices).empty());
    for (const auto& [edge, n] : edgeUses(lit.indices)) EXPECT_EQ(n, 2) << "edge " << edge.first << "-" << edge.second;
    float worst = 0.0f;
    for (size_t t = 0; t < lit.indices.size(); t += 3) {
        const glm::vec3 a = mesh.weldedPositions[lit.indices[t]], b = mesh.weldedPositions[lit.indices[t + 1]],
                        c = mesh.weldedPositions[lit.indices[t + 2]];
        const glm::vec3 centroid = (a + b + c) / 3.0f;
        EXPECT_GT(glm::dot(glm::cross(b - a, c - a), centroid), 0.0f) << "triangle " << t / 3 << " faces inwards";
        for (glm::vec3 p : {centroid, (a + b) * 0.5f, (b + c) * 0.5f, (c + a) * 0.5f})
            worst = std::max(worst, std::abs(glm::length(p) - radius));
    }
    EXPECT_LE(worst, passes::kLitMeshMaxError * h + 2e-4f);
}

TEST(LitMesh, AutoKeepsACoarseMeshsOwnTriangles) {
    // 3k triangles on a 16^3 grid: simplifying would not halve them.
    const Mesh mesh = makeSphere(); // 48 x 32
    const passes::LitMesh lit = passes::makeLitMesh(mesh, 1.0f / 16.0f, -1);
    EXPECT_FALSE(lit.simplified);
    EXPECT_EQ(lit.indices, passes::weldedTriangles(mesh));
}

TEST(LitMesh, AnOpenMeshKeepsItsBorders) {
    const Mesh mesh = makeHoledSphere();
    ASSERT_GT(mesh.boundaryEdges, 0u);
    const passes::LitMesh lit = passes::makeLitMesh(mesh, 1.0f / 8.0f, 1);
    ASSERT_TRUE(lit.simplified);
    EXPECT_LT(lit.indices.size(), mesh.indices.size());
    // The holes' rims are the same welded edges: the simplification locks the border vertices.
    EXPECT_EQ(boundaryEdges(lit.indices), boundaryEdges(passes::weldedTriangles(mesh)));
}

TEST(LitMesh, NothingToSimplifyGivesTheMeshsOwn) {
    Mesh mesh = makeSphere();
    EXPECT_FALSE(passes::makeLitMesh(mesh, 0.0f, 1).simplified);    // no voxel size
    EXPECT_FALSE(passes::makeLitMesh(mesh, 1.0e-4f, 1).simplified); // voxels far smaller than the triangles
}

} // namespace
} // namespace stepmap
