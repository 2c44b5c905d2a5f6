#include "reference/deform.h"

#include <cmath>

namespace stepmap::reference {

namespace {

glm::vec3 unit(glm::vec3 n) {
    float len = std::sqrt(n.x * n.x + n.y * n.y + n.z * n.z);
    return len > 0.0f && std::isfinite(len) ? n / len : glm::vec3(0.0f, 0.0f, 1.0f);
}

} // namespace

shader::DeformParams proceduralParams(const ProceduralDeform& deform) {
    shader::DeformParams d{};
    int kind = STEPMAP_DEFORM_NONE;
    switch (deform.kind) {
    case DeformKind::Twist: kind = STEPMAP_DEFORM_TWIST; break;
    case DeformKind::Bend: kind = STEPMAP_DEFORM_BEND; break;
    case DeformKind::Breathe: kind = STEPMAP_DEFORM_BREATHE; break;
    case DeformKind::Animation: kind = STEPMAP_DEFORM_ANIMATION; break;
    case DeformKind::None: break;
    }
    const int a = deform.axis;
    // Across the axis in cyclic order; the bend curves towards x (towards y for a bend along x).
    d.axes = glm::ivec4(a, a == 0 ? 1 : 0, (a + 1) % 3, (a + 2) % 3);
    const glm::vec3 extent = deform.rest.extent();
    const float strength = deform.amplitude * deform.phase;
    d.counts = glm::ivec4(0, 0, 0, kind);
    d.restMin = glm::vec4(deform.rest.min, strength);
    glm::vec3 inv(0.0f);
    for (int i = 0; i < 3; ++i) inv[i] = extent[i] > 0.0f ? 1.0f / extent[i] : 0.0f;
    const float curvature = strength * inv[a];
    d.restCentre = glm::vec4(deform.rest.center(), curvature != 0.0f ? 1.0f / curvature : 0.0f);
    d.restInvExtent = glm::vec4(inv, curvature);
    return d;
}

DeformedMesh deformProcedural(const Mesh& mesh, const shader::DeformParams& params, bool withNormals) {
    DeformedMesh out;
    out.weldedPositions.resize(mesh.weldedPositions.size());
    for (size_t i = 0; i < mesh.weldedPositions.size(); ++i)
        out.weldedPositions[i] = shader::deformProcedural(mesh.weldedPositions[i], params);
    if (!withNormals) return out;
    // Each render vertex's own rest normal through the deformer's Jacobian at its welded rest point.
    out.normals.resize(mesh.positions.size());
    for (size_t v = 0; v < mesh.positions.size(); ++v)
        out.normals[v] = unit(shader::deformProceduralNormal(mesh.weldedPositions[mesh.weldIndex[v]], mesh.normals[v], params));
    return out;
}

DeformedMesh deformAnimated(const Mesh& mesh, const MeshAnimation& anim, const Pose& pose, bool withNormals) {
    DeformedMesh out;
    const size_t welded = anim.bindPositions.size(), render = anim.bindNormals.size();
    const size_t targets = size_t(anim.morphTargets);
    auto blend = [&](size_t i) {
        glm::uvec4 j = anim.joints[i];
        return shader::blendJoints(pose.jointMatrices[j.x], pose.jointMatrices[j.y], pose.jointMatrices[j.z],
                                   pose.jointMatrices[j.w], anim.weights[i]);
    };
    out.weldedPositions.resize(welded);
    for (size_t i = 0; i < welded; ++i) {
        glm::vec3 p = anim.bindPositions[i];
        for (size_t k = 0; k < targets; ++k) p = p + anim.positionDeltas[k * welded + i] * pose.morphWeights[k];
        out.weldedPositions[i] = shader::transformPoint(blend(i), p);
    }
    if (!withNormals) return out;
    out.normals.resize(render);
    for (size_t v = 0; v < render; ++v) {
        glm::vec3 n = anim.bindNormals[v];
        for (size_t k = 0; k < targets; ++k) n = n + anim.normalDeltas[k * render + v] * pose.morphWeights[k];
        out.normals[v] = unit(shader::transformNormal(blend(mesh.weldIndex[v]), n));
    }
    return out;
}

Bounds pointBounds(const std::vector<glm::vec3>& points) {
    Bounds b;
    if (points.empty()) return b;
    b.min = b.max = points[0];
    for (const glm::vec3& p : points) {
        b.min = glm::min(b.min, p);
        b.max = glm::max(b.max, p);
    }
    return b;
}

GridSpec followGrid(const Bounds& deformed, const shader::DeformParams& params, bool* fits) {
    GridSpec g;
    g.dims = glm::ivec3(params.windowDims);
    g.voxelSize = params.window.w;
    g.origin = shader::fitWindowOrigin(deformed.min, deformed.max, params);
    if (fits) *fits = shader::windowHolds(deformed.min, deformed.max, g.origin, params);
    return g;
}

} // namespace stepmap::reference
