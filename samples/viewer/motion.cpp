#include "motion.h"

#include <cmath>

namespace stepmap::viewer {

const char* motionName(MotionKind kind) {
    switch (kind) {
    case MotionKind::Still: return "still";
    case MotionKind::Spin: return "spin";
    }
    return "?";
}

std::vector<MotionKind> availableMotions() { return {MotionKind::Still, MotionKind::Spin}; }

Transform applyMotion(Renderer& renderer, const MotionSettings& motion, const Transform& base, double t) {
    Transform tr = base;
    if (motion.kind == MotionKind::Spin) {
        // A turntable about the world's vertical axis (after the model's own tilt).
        double degrees = std::fmod(20.0 * t, 360.0);
        tr.rotationDegrees.y += float(degrees);
    }
    renderer.setTransform(tr);
    return tr;
}

} // namespace stepmap::viewer
