// The density field's rest-pose lookup for deforming meshes (density_warp.h).
#include "render/density_warp.h"

#include <cmath>

namespace stepmap {

glm::mat4 averageJointMatrix(const MeshAnimation& animation, const std::vector<glm::mat4>& jointMatrices) {
    std::vector<double> weight(jointMatrices.size(), 0.0);
    for (size_t v = 0; v < animation.joints.size() && v < animation.weights.size(); ++v)
        for (int k = 0; k < 4; ++k)
            if (animation.joints[v][k] < weight.size())
                weight[animation.joints[v][k]] += double(animation.weights[v][k]);
    glm::dmat4 sum(0.0);
    double total = 0.0;
    for (size_t j = 0; j < jointMatrices.size(); ++j) {
        if (weight[j] <= 0.0) continue;
        sum += glm::dmat4(jointMatrices[j]) * weight[j];
        total += weight[j];
    }
    return total > 0.0 ? glm::mat4(sum / total) : glm::mat4(1.0f);
}

shader::DensityWarp densityWarpAt(const DeformFrame& frame, const Mesh& mesh, double seconds) {
    shader::DensityWarp w{};
    Pose pose;
    const shader::DeformParams d = deformParamsAt(frame, mesh, seconds, &pose);
    w.kind = glm::ivec4(d.counts.w, 0, 0, 0);
    w.axes = d.axes;
    w.restMin = d.restMin;
    w.restCentre = d.restCentre;
    w.restInvExtent = d.restInvExtent;
    if (d.counts.w == STEPMAP_DEFORM_ANIMATION) {
        glm::mat4 map(1.0f);
        if (mesh.animation) {
            const Pose rest = samplePose(*mesh.animation, kRestPose, 0.0);
            const glm::dmat4 now(averageJointMatrix(*mesh.animation, pose.jointMatrices));
            if (std::fabs(glm::determinant(now)) > 1e-12)
                map = glm::mat4(glm::dmat4(averageJointMatrix(*mesh.animation, rest.jointMatrices)) *
                                glm::inverse(now));
        }
        const glm::mat4 rows = glm::transpose(map);
        w.affine0 = rows[0];
        w.affine1 = rows[1];
        w.affine2 = rows[2];
    }
    return w;
}

} // namespace stepmap
