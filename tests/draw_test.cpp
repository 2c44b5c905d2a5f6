// The draw pass culls back faces only where that cannot change the image.
#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include "passes/draw.h"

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

} // namespace
} // namespace stepmap
