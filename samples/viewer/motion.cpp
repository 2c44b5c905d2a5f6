#include "motion.h"

#include <cmath>

namespace stepmap::viewer {

std::vector<DeformKind> deformKindsFor(const Mesh& mesh) {
    std::vector<DeformKind> kinds = {DeformKind::None, DeformKind::Twist, DeformKind::Bend,
                                     DeformKind::Breathe};
    if (mesh.animation && checkDeform({DeformKind::Animation}, mesh)) kinds.push_back(DeformKind::Animation);
    return kinds;
}

Transform spunTransform(const Transform& base, double spinDegrees) {
    Transform t = base;
    t.rotationDegrees.y += float(std::fmod(spinDegrees, 360.0));
    return t;
}

bool deformNeedsNewRenderer(const DeformSettings& a, const DeformSettings& b) {
    return (a.kind == DeformKind::None) != (b.kind == DeformKind::None);
}

} // namespace stepmap::viewer
