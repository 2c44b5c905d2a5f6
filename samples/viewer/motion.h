// How the object moves: the renderer's deformation (twist, bend, breathe, or the glTF file's own
// animation; Renderer::setDeform / setTime) and, on top, an optional slow turntable spin of the
// whole object (Renderer::setTransform). This is the viewer's one adapter over that engine API.
#pragma once

#include <vector>

#include "render/renderer.h"
#include "scene/scene.h"

namespace stepmap::viewer {

struct MotionSettings {
    DeformSettings deform{DeformKind::Twist, 0.8f, 0.25f, 1, 0};
    bool spin = true;
    float spinDegreesPerSecond = 12.0f;
};

// The deform kinds that apply to `mesh`: none and the procedural ones always, animation when the
// mesh came from a glTF file with animations.
std::vector<DeformKind> deformKindsFor(const Mesh& mesh);

// `base` turned about the world's vertical axis by `spinDegrees` (after the model's own tilt).
Transform spunTransform(const Transform& base, double spinDegrees);

// Whether going from `a` to `b` needs a new Renderer (a static renderer has no deform buffers).
bool deformNeedsNewRenderer(const DeformSettings& a, const DeformSettings& b);

} // namespace stepmap::viewer
