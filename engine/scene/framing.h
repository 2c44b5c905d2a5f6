// What --mesh and the viewer's model switch do with a model: shown in its own orientation, the
// camera fitted to its bounding sphere from a three-quarter view, one light behind and to the side
// of it as seen from the camera, so that its thin parts glow.
#pragma once

#include "scene/scene.h"

namespace stepmap {

// The view direction of the framing, from the object's centre towards the camera: front (+z, glTF's
// forward), to the right and a little above.
inline constexpr glm::vec3 kFramingViewDirection{0.55f, 0.3f, 1.0f};
// The bounding sphere fills this share of the image's shorter side.
inline constexpr float kFramingFill = 0.9f;

// Sets scene.transform (no rotation, no translation, scale 1), scene.camera (looking at the
// centre of scene.mesh's box from kFramingViewDirection, at the distance that makes the box's
// bounding sphere fill kFramingFill of the shorter side of scene.imageSize; near and far around
// it) and scene.light (directional, travelling from behind the object and to the side towards the
// camera: 140 degrees from the view, so classifyScene calls it back-lit), keeping the light's
// colour and intensity. scene.moreLights is cleared. Nothing else changes.
void frameMesh(Scene& scene);

} // namespace stepmap
