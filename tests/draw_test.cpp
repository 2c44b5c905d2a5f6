// The draw pass culls back faces only where that cannot change the image, draws the mesh's own
// triangles in a vertex-cache-friendly order, and lights the vertices instead of the pixels only on
// a CPU device when the triangles are a few pixels on screen.
#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include "passes/draw.h"
#include "scene/mesh_io.h"
#include "scene/scene.h"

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

TEST(DrawCulling, AShiftedImageReachesFartherOnTheNearPlane) {
    // 0.012 from the box: beyond the centred near rectangle's corners (0.01 * 1.125, with the 1 %
    // margin 0.01136), within those of an image shifted by half its width (0.01 * 1.289).
    const glm::vec3 eye(0.0f, 0.0f, 0.512f);
    EXPECT_TRUE(passes::chooseCulling(true, kIdentity, kUnitBox, eye, 0.01f, 40.0f, 1.0f).cullBackFaces);
    EXPECT_FALSE(passes::chooseCulling(true, kIdentity, kUnitBox, eye, 0.01f, 40.0f, 1.0f, {1.0f, 0.0f}).cullBackFaces);
    EXPECT_FALSE(passes::chooseCulling(true, kIdentity, kUnitBox, eye, 0.01f, 40.0f, 1.0f, {0.0f, -1.0f}).cullBackFaces);
    EXPECT_TRUE(passes::chooseCulling(true, kIdentity, kUnitBox, {0.0f, 0.0f, 0.53f}, 0.01f, 40.0f, 1.0f, {1.0f, 0.0f})
                    .cullBackFaces);
}

TEST(CameraImageShift, MovesEveryPointByTheShiftInNormalisedDeviceUnits) {
    Camera centred;
    Camera shifted = centred;
    shifted.imageShift = {0.4f, -0.25f};
    const float aspect = 1.5f;
    const glm::mat4 a = centred.projection(aspect) * centred.view();
    const glm::mat4 b = shifted.projection(aspect) * shifted.view();
    for (glm::vec3 p : {glm::vec3(0.0f), glm::vec3(0.3f, -0.2f, 0.4f), glm::vec3(-0.5f, 0.5f, -0.5f)}) {
        const glm::vec4 ca = a * glm::vec4(p, 1.0f), cb = b * glm::vec4(p, 1.0f);
        EXPECT_NEAR(cb.x / cb.w - ca.x / ca.w, 0.4f, 1e-5f);
        EXPECT_NEAR(cb.y / cb.w - ca.y / ca.w, -0.25f, 1e-5f);
        EXPECT_FLOAT_EQ(cb.z / cb.w, ca.z / ca.w); // depth unchanged
        EXPECT_FLOAT_EQ(cb.w, ca.w);
    }
    // No shift: glm's perspective matrix with y flipped, as before there was a shift.
    glm::mat4 expected = glm::perspective(glm::radians(centred.fovYDegrees), aspect, centred.nearPlane, centred.farPlane);
    expected[1][1] *= -1.0f;
    EXPECT_EQ(centred.projection(aspect), expected);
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

TEST(DrawLighting, MedianLongestEdgeOfTheWeldedTriangles) {
    // Three separate right triangles with legs (1, 1), (2, 0.5) and (3, 3): longest edges sqrt 2,
    // sqrt 4.25 and sqrt 18.
    Mesh mesh;
    const float legs[3][2] = {{1.0f, 1.0f}, {2.0f, 0.5f}, {3.0f, 3.0f}};
    for (int t = 0; t < 3; ++t) {
        const glm::vec3 o(10.0f * float(t), 0.0f, 0.0f);
        mesh.positions.insert(mesh.positions.end(), {o, o + glm::vec3(legs[t][0], 0, 0), o + glm::vec3(0, legs[t][1], 0)});
        for (uint32_t k = 0; k < 3; ++k) mesh.indices.push_back(uint32_t(3 * t) + k);
    }
    auto finished = finalizeMesh(mesh);
    ASSERT_TRUE(finished) << finished.error().message;
    EXPECT_FLOAT_EQ(passes::medianLongestEdge(*finished), std::sqrt(4.25f));
    EXPECT_EQ(passes::medianLongestEdge(Mesh{}), 0.0f);
}

// The unit box's triangles, 0.01 long, seen from z = 2.2 (1.7 from the box) with a 40 degree
// field of view: one pixel there is 2 * 1.7 * tan 20 / height = 1.24 / height.
TEST(DrawLighting, VertexLightingOnlyOnACpuDeviceForTrianglesOfAFewPixels) {
    const glm::vec3 eye(0.0f, 0.0f, 2.2f);
    const float pixels600 = 0.01f / (1.2375f / 600.0f); // about 4.8 pixels at 600 rows
    ASSERT_LT(pixels600, passes::kVertexLightingMaxPixels);
    EXPECT_TRUE(passes::useVertexLighting(true, 0.01f, kIdentity, kUnitBox, eye, 40.0f, 600));
    EXPECT_FALSE(passes::useVertexLighting(false, 0.01f, kIdentity, kUnitBox, eye, 40.0f, 600)); // a GPU
    // Twice the rows: about 9.7 pixels.
    EXPECT_FALSE(passes::useVertexLighting(true, 0.01f, kIdentity, kUnitBox, eye, 40.0f, 1200));
    // The object scaled by 2 (its box reaches z = 1, 1.2 from the eye): 0.02 long, 1.2 away.
    const glm::mat4 doubled = glm::scale(kIdentity, glm::vec3(2.0f));
    EXPECT_FALSE(passes::useVertexLighting(true, 0.01f, doubled, kUnitBox, eye, 40.0f, 600));
    // Half the size: 0.005 long at 1.95 from the eye, about 2.1 pixels.
    const glm::mat4 halved = glm::scale(kIdentity, glm::vec3(0.5f));
    EXPECT_TRUE(passes::useVertexLighting(true, 0.01f, halved, kUnitBox, eye, 40.0f, 600));
    // The camera closer: 0.2 from the box, about 41 pixels.
    EXPECT_FALSE(passes::useVertexLighting(true, 0.01f, kIdentity, kUnitBox, {0.0f, 0.0f, 0.7f}, 40.0f, 600));
    // Inside the bounds, or nothing to measure.
    EXPECT_FALSE(passes::useVertexLighting(true, 0.01f, kIdentity, kUnitBox, {0.0f, 0.1f, 0.2f}, 40.0f, 600));
    EXPECT_FALSE(passes::useVertexLighting(true, 0.0f, kIdentity, kUnitBox, eye, 40.0f, 600));
    EXPECT_FALSE(passes::useVertexLighting(true, 0.01f, kIdentity, kUnitBox, eye, 40.0f, 0));
}

// The draw's area: the pixels the object's bounds can cover, a pixel wider, clamped to the image.
TEST(DrawArea, HoldsEveryProjectedPointOfTheBoundsAndLittleMore) {
    Camera camera; // at z = 2.2, looking at the origin
    const glm::ivec2 size(800, 600);
    const glm::mat4 viewProjection = camera.projection(800.0f / 600.0f) * camera.view();
    const VkRect2D area = passes::drawAreaOf(kIdentity, viewProjection, kUnitBox, size);
    EXPECT_GT(area.extent.width, 0u);
    EXPECT_LT(uint64_t(area.extent.width) * area.extent.height, uint64_t(size.x) * size.y / 2);
    // Points on and in the box project inside the area, and the area is at most two pixels more
    // than the points' extent on each side.
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(-0.5f, 0.5f);
    glm::vec2 lo(1e9f), hi(-1e9f);
    for (int i = 0; i < 2000; ++i) {
        glm::vec3 p(u(rng), u(rng), u(rng));
        p[i % 3] = (i & 1) ? 0.5f : -0.5f; // on a face: the extremes lie there
        const glm::vec4 clip = viewProjection * glm::vec4(p, 1.0f);
        const glm::vec2 pixel = (glm::vec2(clip) / clip.w * 0.5f + 0.5f) * glm::vec2(size);
        lo = glm::min(lo, pixel);
        hi = glm::max(hi, pixel);
        EXPECT_GE(pixel.x, float(area.offset.x));
        EXPECT_GE(pixel.y, float(area.offset.y));
        EXPECT_LE(pixel.x, float(area.offset.x + int32_t(area.extent.width)));
        EXPECT_LE(pixel.y, float(area.offset.y + int32_t(area.extent.height)));
    }
    EXPECT_LE(lo.x - float(area.offset.x), 2.5f);
    EXPECT_LE(float(area.offset.x + int32_t(area.extent.width)) - hi.x, 2.5f);
    EXPECT_LE(lo.y - float(area.offset.y), 2.5f);
    EXPECT_LE(float(area.offset.y + int32_t(area.extent.height)) - hi.y, 2.5f);
}

TEST(DrawArea, WholeImageWhenTheBoundsReachTheEyeAndClampedAtTheEdges) {
    const glm::ivec2 size(320, 240);
    Camera camera;
    camera.position = {0.0f, 0.1f, 0.2f}; // inside the box
    const float aspect = 320.0f / 240.0f;
    VkRect2D area = passes::drawAreaOf(kIdentity, camera.projection(aspect) * camera.view(), kUnitBox, size);
    EXPECT_EQ(area.offset.x, 0);
    EXPECT_EQ(area.offset.y, 0);
    EXPECT_EQ(area.extent.width, 320u);
    EXPECT_EQ(area.extent.height, 240u);
    // Behind the eye altogether: the projection of w <= 0 corners is no bound either.
    camera.position = {0.0f, 0.0f, -3.0f};
    camera.target = {0.0f, 0.0f, -6.0f};
    area = passes::drawAreaOf(kIdentity, camera.projection(aspect) * camera.view(), kUnitBox, size);
    EXPECT_EQ(area.extent.width, 320u);
    EXPECT_EQ(area.extent.height, 240u);
    // Off to the side, partly outside the image: clamped to it.
    camera = Camera{};
    const glm::mat4 model = glm::translate(kIdentity, {0.9f, 0.0f, 0.0f});
    area = passes::drawAreaOf(model, camera.projection(aspect) * camera.view(), kUnitBox, size);
    EXPECT_GT(area.offset.x, 160);
    EXPECT_EQ(area.offset.x + int32_t(area.extent.width), 320);
    // Entirely outside the image: nothing to draw.
    const glm::mat4 far = glm::translate(kIdentity, {5.0f, 0.0f, 0.0f});
    area = passes::drawAreaOf(far, camera.projection(aspect) * camera.view(), kUnitBox, size);
    EXPECT_EQ(uint64_t(area.extent.width) * area.extent.height, 0u);
}

TEST(DrawArea, UnionHoldsBothAndSkipsEmptyRectangles) {
    const VkRect2D a{{10, 20}, {30, 40}}, b{{50, 5}, {10, 10}}, empty{{200, 200}, {0, 7}};
    const VkRect2D u = passes::unionOf(a, b);
    EXPECT_EQ(u.offset.x, 10);
    EXPECT_EQ(u.offset.y, 5);
    EXPECT_EQ(u.extent.width, 50u);
    EXPECT_EQ(u.extent.height, 55u);
    const VkRect2D ue = passes::unionOf(a, empty), eu = passes::unionOf(empty, a);
    EXPECT_EQ(ue.offset.x, a.offset.x);
    EXPECT_EQ(ue.extent.width, a.extent.width);
    EXPECT_EQ(eu.offset.y, a.offset.y);
    EXPECT_EQ(eu.extent.height, a.extent.height);
}

TEST(DrawArea, ChoosesFromTheOriginToTheFarCornerOfBoth) {
    const VkRect2D now{{10, 10}, {30, 20}}, before{{30, 20}, {30, 40}}, empty{{5, 5}, {0, 0}};
    const VkRect2D a = passes::chooseDrawArea(now, before);
    EXPECT_EQ(a.offset.x, 0);
    EXPECT_EQ(a.offset.y, 0);
    EXPECT_EQ(a.extent.width, 60u);  // before's right edge
    EXPECT_EQ(a.extent.height, 60u); // before's bottom edge
    const VkRect2D n = passes::chooseDrawArea(now, empty);
    EXPECT_EQ(n.extent.width, 40u);
    EXPECT_EQ(n.extent.height, 30u);
    const VkRect2D e = passes::chooseDrawArea(empty, empty);
    EXPECT_EQ(e.extent.width * e.extent.height, 0u);
}

} // namespace
} // namespace stepmap
