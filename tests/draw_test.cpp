// The draw pass culls back faces only where that cannot change the image, and draws the mesh's own
// triangles in a vertex-cache-friendly order.
#include <algorithm>
#include <array>
#include <deque>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include "passes/draw.h"
#include "scene/mesh_io.h"

namespace stepmap {
namespace {

const Bounds kUnitBox{glm::vec3(-0.5f), glm::vec3(0.5f)};
const glm::mat4 kIdentity(1.0f);

TEST(DrawCulling, ClosedMeshSeenFromOutsideIsCulled) {
    passes::DrawCulling c =
        passes::chooseCulling(true, kIdentity, kUnitBox, {0.0f, 0.0f, 2.2f}, 0.01f, 40.0f, 4.0f / 3.0f);
    EXPECT_TRUE(c.cullBackFaces);
    EXPECT_FALSE(c.mirrored);
}

TEST(DrawCulling, OpenOrInconsistentMeshIsNeverCulled) {
    passes::DrawCulling c =
        passes::chooseCulling(false, kIdentity, kUnitBox, {0.0f, 0.0f, 2.2f}, 0.01f, 40.0f, 1.0f);
    EXPECT_FALSE(c.cullBackFaces);
}

TEST(DrawCulling, CameraInsideTheBoundsOrWithinTheNearPlaneIsNotCulled) {
    EXPECT_FALSE(passes::chooseCulling(true, kIdentity, kUnitBox, {0.0f, 0.1f, 0.2f}, 0.01f, 40.0f, 1.0f)
                     .cullBackFaces);
    // 0.005 from the box, closer than the near rectangle's corners (0.01 * ~1.07).
    EXPECT_FALSE(passes::chooseCulling(true, kIdentity, kUnitBox, {0.0f, 0.0f, 0.505f}, 0.01f, 40.0f, 1.0f)
                     .cullBackFaces);
    EXPECT_TRUE(passes::chooseCulling(true, kIdentity, kUnitBox, {0.0f, 0.0f, 0.53f}, 0.01f, 40.0f, 1.0f)
                    .cullBackFaces);
}

TEST(DrawCulling, BoundsFollowTheModelMatrix) {
    // Scaled by 4 and moved to z = -1: the eye at the origin is inside the world bounds.
    glm::mat4 model = glm::scale(glm::translate(kIdentity, {0.0f, 0.0f, -1.0f}), glm::vec3(4.0f));
    EXPECT_FALSE(
        passes::chooseCulling(true, model, kUnitBox, {0.0f, 0.0f, 0.0f}, 0.01f, 40.0f, 1.0f).cullBackFaces);
    EXPECT_TRUE(
        passes::chooseCulling(true, model, kUnitBox, {0.0f, 0.0f, 5.0f}, 0.01f, 40.0f, 1.0f).cullBackFaces);
}

TEST(DrawCulling, DistanceIsMeasuredToTheTurnedBoxNotItsWorldAxisBox) {
    // Turned 45 degrees about z, the unit box's world-axis box reaches 0.707 along x and y; the eye
    // at (0.6, 0.6, 0) is inside that but 0.35 outside the turned box itself.
    glm::mat4 model = glm::rotate(kIdentity, glm::radians(45.0f), glm::vec3(0.0f, 0.0f, 1.0f));
    EXPECT_TRUE(passes::chooseCulling(true, model, kUnitBox, {0.6f, 0.6f, 0.0f}, 0.01f, 40.0f, 1.0f).cullBackFaces);
    EXPECT_FALSE(passes::chooseCulling(true, model, kUnitBox, {0.3f, 0.3f, 0.0f}, 0.01f, 40.0f, 1.0f).cullBackFaces);
}

TEST(DrawCulling, MirroringModelFlipsTheFrontFace) {
    glm::mat4 mirror = glm::scale(kIdentity, {-1.0f, 1.0f, 1.0f});
    passes::DrawCulling c =
        passes::chooseCulling(true, mirror, kUnitBox, {0.0f, 0.0f, 2.2f}, 0.01f, 40.0f, 1.0f);
    EXPECT_TRUE(c.mirrored);
    EXPECT_TRUE(c.cullBackFaces);
}

// Vertices shaded per triangle by a first-in first-out post-transform cache of `size` entries.
double fifoMissesPerTriangle(const std::vector<uint32_t>& indices, size_t size) {
    std::deque<uint32_t> cache;
    size_t misses = 0;
    for (uint32_t i : indices) {
        if (std::find(cache.begin(), cache.end(), i) != cache.end()) continue;
        ++misses;
        cache.push_back(i);
        if (cache.size() > size) cache.pop_front();
    }
    return double(misses) / double(indices.size() / 3);
}

// Each triangle as its three indices rotated to start at the smallest (winding kept), sorted.
std::vector<std::array<uint32_t, 3>> triangleSet(const std::vector<uint32_t>& indices) {
    std::vector<std::array<uint32_t, 3>> set;
    for (size_t t = 0; t + 2 < indices.size(); t += 3) {
        std::array<uint32_t, 3> tri{indices[t], indices[t + 1], indices[t + 2]};
        std::rotate(tri.begin(), std::min_element(tri.begin(), tri.end()), tri.end());
        set.push_back(tri);
    }
    std::sort(set.begin(), set.end());
    return set;
}

TEST(DrawOrder, SameTrianglesAndWindingWithFewerShadedVertices) {
    Mesh mesh = makeSphere(0.5f, 48, 32);
    // A scanned mesh's order: the sphere's triangles shuffled (fixed seed).
    const size_t triangles = mesh.indices.size() / 3;
    std::vector<size_t> order(triangles);
    for (size_t t = 0; t < triangles; ++t) order[t] = t;
    std::shuffle(order.begin(), order.end(), std::mt19937(7));
    std::vector<uint32_t> shuffled;
    for (size_t t : order) shuffled.insert(shuffled.end(), mesh.indices.begin() + 3 * t, mesh.indices.begin() + 3 * t + 3);

    const std::vector<uint32_t> drawn = passes::drawOrder(shuffled, mesh.positions.size());
    ASSERT_EQ(drawn.size(), shuffled.size());
    EXPECT_EQ(triangleSet(drawn), triangleSet(shuffled)); // a reordering of whole triangles only
    const double before = fifoMissesPerTriangle(shuffled, 32);
    const double after = fifoMissesPerTriangle(drawn, 32);
    EXPECT_GT(before, 2.0);  // about every vertex of every triangle shaded again
    EXPECT_LT(after, 0.8);   // near the 0.5 of a large regular mesh
}

TEST(DrawOrder, EmptyMeshGivesNoIndices) {
    EXPECT_TRUE(passes::drawOrder({}, 0).empty());
}

} // namespace
} // namespace stepmap
