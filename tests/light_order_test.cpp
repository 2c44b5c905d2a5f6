// The light pass reads the triangles in the Morton order of their centroids: the same triangles,
// each with its own corners in their own order, sorted along the curve.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>

#include "passes/light.h"

namespace stepmap {
namespace {

using Triangle = std::array<uint32_t, 3>;

std::vector<Triangle> trianglesOf(const std::vector<uint32_t>& indices) {
    std::vector<Triangle> t(indices.size() / 3);
    for (size_t i = 0; i < t.size(); ++i) t[i] = {indices[3 * i], indices[3 * i + 1], indices[3 * i + 2]};
    return t;
}

TEST(LightTriangleOrder, IsAPermutationOfTheTrianglesSortedAlongTheCurve) {
    // A row of small triangles along x, listed far end first then alternating, over a grid of
    // vertices: the order must bring them back to increasing x (the Morton code of points on one
    // line of constant y and z grows with x).
    std::vector<glm::vec3> positions;
    for (int i = 0; i < 16; ++i) {
        positions.push_back({float(i), 0.0f, 0.0f});
        positions.push_back({float(i) + 0.5f, 1.0f, 0.0f});
    }
    std::vector<uint32_t> indices;
    const int listed[] = {14, 0, 13, 1, 12, 2, 11, 3, 10, 4, 9, 5, 8, 6, 7};
    for (int i : listed) {
        // corners rotated differently per triangle: the order within a triangle is kept
        const uint32_t a = uint32_t(2 * i), b = uint32_t(2 * i + 2), c = uint32_t(2 * i + 1);
        if (i % 2) indices.insert(indices.end(), {b, c, a});
        else indices.insert(indices.end(), {a, b, c});
    }
    const std::vector<uint32_t> sorted = passes::lightTriangleOrder(positions, indices);
    ASSERT_EQ(sorted.size(), indices.size());
    std::vector<Triangle> before = trianglesOf(indices), after = trianglesOf(sorted);
    for (size_t i = 0; i < after.size(); ++i) {
        const uint32_t first = *std::min_element(after[i].begin(), after[i].end());
        EXPECT_EQ(first, 2u * uint32_t(i)) << "triangle " << i << " of the sorted list";
    }
    std::sort(before.begin(), before.end());
    std::sort(after.begin(), after.end());
    EXPECT_EQ(before, after);
}

TEST(LightTriangleOrder, EmptyAndDegenerateMeshes) {
    EXPECT_TRUE(passes::lightTriangleOrder({}, {}).empty());
    const std::vector<glm::vec3> point(3, glm::vec3(1.0f));
    const std::vector<uint32_t> one = {0, 1, 2, 2, 1, 0};
    EXPECT_EQ(passes::lightTriangleOrder(point, one), one); // one position: every code equal, order kept
}

} // namespace
} // namespace stepmap
