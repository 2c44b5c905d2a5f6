// The draw's simplified levels (passes/draw_levels.h): the mesh's own triangles first, then copies
// with fewer triangles and larger errors, each within its error of the surface, closed and wound
// outwards for a closed mesh, with an open mesh's borders kept, over the mesh's own render
// vertices (each side of a hard edge with its own normals); and the level chosen for a view is the coarsest whose error is at most a pixel there.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include "passes/draw.h"
#include "passes/draw_levels.h"
#include "scene/mesh_io.h"

namespace stepmap {
namespace {

const glm::mat4 kIdentity(1.0f);

std::vector<uint32_t> levelIndices(const passes::DrawLevels& d, size_t k) {
    const passes::DrawLevel& l = d.levels[k];
    return {d.indices.begin() + l.firstIndex, d.indices.begin() + l.firstIndex + l.indexCount};
}

// Undirected edges over the welded vertices (render vertices split at seams are one vertex here)
// and how many triangles use each.
std::map<std::pair<uint32_t, uint32_t>, int> weldedEdgeUses(const Mesh& mesh, const std::vector<uint32_t>& indices) {
    std::map<std::pair<uint32_t, uint32_t>, int> uses;
    for (size_t t = 0; t + 2 < indices.size(); t += 3)
        for (int k = 0; k < 3; ++k) {
            uint32_t a = mesh.weldIndex[indices[t + k]], b = mesh.weldIndex[indices[t + (k + 1) % 3]];
            ++uses[{std::min(a, b), std::max(a, b)}];
        }
    return uses;
}

std::vector<std::pair<uint32_t, uint32_t>> weldedBoundary(const Mesh& mesh, const std::vector<uint32_t>& indices) {
    std::vector<std::pair<uint32_t, uint32_t>> edges;
    for (const auto& [edge, n] : weldedEdgeUses(mesh, indices))
        if (n == 1) edges.push_back(edge);
    return edges;
}

TEST(DrawLevels, FullIsTheMeshsOwnTrianglesInDrawOrder) {
    const Mesh mesh = makeSphere(0.5f, 128, 64);
    const passes::DrawLevels d = passes::makeDrawLevels(mesh, false);
    ASSERT_EQ(d.levels.size(), 1u);
    EXPECT_EQ(d.levels[0].firstIndex, 0u);
    EXPECT_EQ(d.levels[0].indexCount, mesh.indices.size());
    EXPECT_EQ(d.levels[0].error, 0.0f);
    EXPECT_EQ(d.levels[0].medianEdge, 0.0f); // the renderer takes the mesh's own (passes::medianLongestEdge)
    EXPECT_EQ(d.indices, passes::drawOrder(mesh.indices, mesh.positions.size()));
    EXPECT_TRUE(passes::makeDrawLevels(Mesh{}, true).levels.empty());
}

// A point's distance from the torus of makeTorus (the ring in the xy plane around the z axis), and
// the direction away from the ring's centre line there.
float torusDistance(glm::vec3 p, float major, float minor) {
    const float ring = std::sqrt(p.x * p.x + p.y * p.y) - major;
    return std::abs(std::sqrt(ring * ring + p.z * p.z) - minor);
}
glm::vec3 torusOutward(glm::vec3 p, float major) {
    const float r = std::sqrt(p.x * p.x + p.y * p.y);
    return p - (r > 0.0f ? glm::vec3(p.x, p.y, 0.0f) * (major / r) : glm::vec3(0.0f));
}

TEST(DrawLevels, EachLevelHasFewerTrianglesWithinItsErrorOfTheSurface) {
    const float major = 0.35f, minor = 0.15f;
    const Mesh mesh = makeTorus(major, minor, 384, 96); // 74k triangles, about the bunny's count
    const passes::DrawLevels d = passes::makeDrawLevels(mesh, true);
    ASSERT_GE(d.levels.size(), 4u);
    EXPECT_EQ(levelIndices(d, 0), passes::drawOrder(mesh.indices, mesh.positions.size()));
    const float extent = 2.0f * (major + minor);
    for (size_t k = 1; k < d.levels.size(); ++k) {
        SCOPED_TRACE("level " + std::to_string(k));
        const passes::DrawLevel& level = d.levels[k];
        const passes::DrawLevel& finer = d.levels[k - 1];
        EXPECT_EQ(level.firstIndex, finer.firstIndex + finer.indexCount);
        EXPECT_EQ(level.indexCount % 3, 0u);
        EXPECT_LE(4 * level.indexCount, 3 * finer.indexCount); // at least a quarter fewer
        EXPECT_GE(level.indexCount / 3, passes::kDrawLevelMinTriangles);
        EXPECT_GT(level.error, 0.0f);
        EXPECT_GE(level.error, finer.error);
        EXPECT_LE(level.error, passes::kDrawLevelMaxError * extent);
        // Fewer triangles, longer ones (per-vertex lighting's choice reads the drawn level's).
        EXPECT_GT(level.medianEdge, k == 1 ? passes::medianLongestEdge(mesh) : finer.medianEdge);
        const std::vector<uint32_t> tri = levelIndices(d, k);
        for (uint32_t v : tri) ASSERT_LT(v, mesh.positions.size()); // the mesh's own render vertices
        // Closed: every welded edge joins an even number of triangles (two, or four where
        // meshoptimizer 0.18 pinches the surface), so no hole opens.
        for (const auto& [edge, n] : weldedEdgeUses(mesh, tri)) ASSERT_EQ(n % 2, 0) << "edge " << edge.first << "-" << edge.second;
        float worst = 0.0f;
        double area = 0.0, inwards = 0.0;
        for (size_t t = 0; t < tri.size(); t += 3) {
            const glm::vec3 a = mesh.positions[tri[t]], b = mesh.positions[tri[t + 1]], c = mesh.positions[tri[t + 2]];
            const glm::vec3 centroid = (a + b + c) / 3.0f;
            // Wound outwards but for a few small folds (meshoptimizer 0.18 turns some triangles
            // over; measured here 0.002-0.02 % of the area at levels 1-5, 0.3 % at the coarsest),
            // where the triangles on either side still cover the fold from the front, so
            // back-face culling opens no hole.
            const glm::vec3 n = glm::cross(b - a, c - a);
            area += 0.5 * glm::length(n);
            if (glm::dot(n, torusOutward(centroid, major)) <= 0.0f) inwards += 0.5 * glm::length(n);
            // Every corner is a vertex of the mesh (on the torus); the centroid and edge midpoints
            // are where a flat triangle strays farthest from it.
            for (glm::vec3 p : {centroid, (a + b) * 0.5f, (b + c) * 0.5f, (c + a) * 0.5f})
                worst = std::max(worst, torusDistance(p, major, minor));
        }
        std::printf("level %zu: %u triangles, error %g, worst %g (%.2fx), inward area %.2e of %.4f\n", k, level.indexCount / 3,
                    level.error, worst, worst / level.error, inwards, area);
        EXPECT_LT(inwards, 5e-3 * area);
        // Within the level's error, the chord of the mesh itself (under 1e-4 here) aside.
        EXPECT_LE(worst, level.error + 1e-4f);
    }
}

TEST(DrawLevels, AnOpenMeshKeepsItsBorders) {
    // The fine torus with a hole cut in its outer side.
    Mesh torus = makeTorus(0.35f, 0.15f, 384, 96);
    std::vector<uint32_t> kept;
    for (size_t t = 0; t < torus.indices.size(); t += 3) {
        const glm::vec3 c = (torus.positions[torus.indices[t]] + torus.positions[torus.indices[t + 1]] +
                             torus.positions[torus.indices[t + 2]]) / 3.0f;
        if (c.x < 0.45f) kept.insert(kept.end(), {torus.indices[t], torus.indices[t + 1], torus.indices[t + 2]});
    }
    torus.indices = kept;
    auto finished = finalizeMesh(torus);
    ASSERT_TRUE(finished) << finished.error().message;
    const Mesh& mesh = *finished;
    ASSERT_GT(mesh.boundaryEdges, 0u);
    const passes::DrawLevels d = passes::makeDrawLevels(mesh, true);
    ASSERT_GE(d.levels.size(), 2u);
    // The hole's rim is the same welded edges in every level: the simplification locks the border.
    const auto rim = weldedBoundary(mesh, mesh.indices);
    for (size_t k = 1; k < d.levels.size(); ++k) {
        EXPECT_LT(d.levels[k].indexCount, mesh.indices.size());
        EXPECT_EQ(weldedBoundary(mesh, levelIndices(d, k)), rim) << "level " << k;
    }
}

TEST(DrawLevels, HardEdgesKeepEachSidesNormals) {
    // The box's faces are subdivided grids with flat normals: its render vertices split along
    // the edges. Each level draws every triangle with the render vertices of its own face.
    const Mesh mesh = makeBox(glm::vec3(0.5f, 0.3f, 0.2f));
    const passes::DrawLevels d = passes::makeDrawLevels(mesh, true);
    ASSERT_GE(d.levels.size(), 2u);
    for (size_t k = 1; k < d.levels.size(); ++k) {
        EXPECT_LT(d.levels[k].indexCount, d.levels[0].indexCount);
        const std::vector<uint32_t> tri = levelIndices(d, k);
        for (size_t t = 0; t < tri.size(); t += 3) {
            const glm::vec3 a = mesh.positions[tri[t]], b = mesh.positions[tri[t + 1]], c = mesh.positions[tri[t + 2]];
            const glm::vec3 face = glm::normalize(glm::cross(b - a, c - a));
            for (size_t j = 0; j < 3; ++j)
                ASSERT_GT(glm::dot(mesh.normals[tri[t + j]], face), 0.999f) << "level " << k << " triangle " << t / 3;
        }
    }
}

TEST(DrawLevels, ACoarseMeshHasNoLevelsToDrop) {
    // The 8-triangle octahedron is under kDrawLevelMinTriangles: nothing to simplify.
    Mesh mesh = makeSphere(0.5f, 4, 2);
    ASSERT_LE(mesh.triangleCount(), passes::kDrawLevelMinTriangles);
    EXPECT_EQ(passes::makeDrawLevels(mesh, true).levels.size(), 1u);
}

TEST(DrawLevels, TheChosenLevelIsTheCoarsestWithinAPixel) {
    const Mesh mesh = makeSphere(0.5f, 256, 128);
    const passes::DrawLevels d = passes::makeDrawLevels(mesh, true);
    ASSERT_GE(d.levels.size(), 4u);
    const Bounds bounds = mesh.bounds();
    const float fov = 40.0f;
    size_t previous = 0;
    // Farther away, never a finer level; and each choice is the coarsest within a pixel.
    for (float z : {0.75f, 1.0f, 1.5f, 2.2f, 4.0f, 8.0f, 16.0f}) {
        SCOPED_TRACE("eye at z = " + std::to_string(z));
        const glm::vec3 eye(0.0f, 0.0f, z);
        const size_t k = passes::chooseDrawLevel(d, kIdentity, bounds, eye, fov, 600);
        const float pixel = passes::pixelSizeAtBounds(kIdentity, bounds, eye, fov, 600);
        ASSERT_GT(pixel, 0.0f);
        EXPECT_LE(d.levels[k].error, passes::kDrawLevelMaxPixels * pixel);
        if (k + 1 < d.levels.size()) {
            EXPECT_GT(d.levels[k + 1].error, passes::kDrawLevelMaxPixels * pixel);
        }
        EXPECT_GE(k, previous);
        previous = k;
    }
    EXPECT_GT(previous, 0u); // far enough away, a simplified level
    const glm::vec3 eye(0.0f, 0.0f, 4.0f);
    // Twice the rows: half the pixel, never a coarser level.
    EXPECT_LE(passes::chooseDrawLevel(d, kIdentity, bounds, eye, fov, 1200), passes::chooseDrawLevel(d, kIdentity, bounds, eye, fov, 600));
    // The object scaled up by 4 is as near as if the eye were a quarter as far: a finer level.
    const glm::mat4 scaled = glm::scale(kIdentity, glm::vec3(4.0f));
    EXPECT_LT(passes::chooseDrawLevel(d, scaled, bounds, eye, fov, 600), passes::chooseDrawLevel(d, kIdentity, bounds, eye, fov, 600));
    // Inside the bounds, no image, or no levels: the mesh itself.
    EXPECT_EQ(passes::chooseDrawLevel(d, kIdentity, bounds, glm::vec3(0.0f, 0.1f, 0.2f), fov, 600), 0u);
    EXPECT_EQ(passes::chooseDrawLevel(d, kIdentity, bounds, eye, fov, 0), 0u);
    EXPECT_EQ(passes::chooseDrawLevel(passes::makeDrawLevels(mesh, false), kIdentity, bounds, eye, fov, 600), 0u);
}

} // namespace
} // namespace stepmap
