// How the object moves over time. This is the viewer's one adapter over the engine's motion API:
// a rigid spin through Renderer::setTransform, and (once the renderer has its deform pass) the
// procedural deformers and glTF animation.
#pragma once

#include <vector>

#include "render/renderer.h"
#include "scene/scene.h"

namespace stepmap::viewer {

enum class MotionKind { Still, Spin };

struct MotionSettings {
    MotionKind kind = MotionKind::Spin;
    float amplitude = 1.0f; // deformers: strength; spin: unused
    float speed = 1.0f;     // how fast the motion's clock runs (spin: 1 = 20 degrees a second)
};

const char* motionName(MotionKind kind);
// The motions this build of the renderer supports, in panel order.
std::vector<MotionKind> availableMotions();

// Put the object where `motion` has it at motion time `t` (the integral of speed over seconds, so a
// speed change does not make the object jump); `base` is the model's rest transform.
// Returns the object-to-world transform it set.
Transform applyMotion(Renderer& renderer, const MotionSettings& motion, const Transform& base, double t);

} // namespace stepmap::viewer
