#include "scene/framing.h"

#include <algorithm>
#include <cmath>

namespace stepmap {

void frameMesh(Scene& scene) {
    scene.transform = Transform{};
    const Bounds box = scene.mesh.bounds();
    const glm::vec3 centre = box.center();
    const float radius = std::max(0.5f * glm::length(box.extent()), 1e-6f);

    const float aspect = float(scene.imageSize.x) / float(std::max(scene.imageSize.y, 1));
    const float halfY = 0.5f * glm::radians(scene.camera.fovYDegrees);
    const float halfX = std::atan(std::tan(halfY) * aspect);
    const float half = std::min(halfX, halfY); // the shorter side's half-angle
    // The sphere's silhouette subtends asin(r / d): fill kFramingFill of the shorter side.
    const float fillHalf = std::atan(kFramingFill * std::tan(half));
    const float distance = radius / std::sin(fillHalf);
    const glm::vec3 toCamera = glm::normalize(kFramingViewDirection);
    Camera& c = scene.camera;
    c.target = centre;
    c.position = centre + toCamera * distance;
    c.up = {0.0f, 1.0f, 0.0f};
    c.nearPlane = std::max(0.01f * distance, distance - 2.0f * radius);
    c.farPlane = distance + 4.0f * radius;
    c.imageShift = glm::vec2(0.0f);

    // Behind the object and to the camera's right: the way to the light is 140 degrees from the way
    // to the camera, turned about the camera's up axis.
    const glm::vec3 right = glm::normalize(glm::cross(c.up, toCamera));
    const float angle = glm::radians(140.0f);
    const glm::vec3 toLight = glm::normalize(std::cos(angle) * toCamera + std::sin(angle) * right + glm::vec3(0.0f, 0.25f, 0.0f));
    scene.light.type = LightType::Directional;
    scene.light.direction = -toLight;
    scene.moreLights.clear();
}

} // namespace stepmap
