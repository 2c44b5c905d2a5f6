#include "render/deform_frame.h"

#include <algorithm>
#include <cmath>
#include <set>

namespace stepmap {

namespace {

// Seconds into the file's animation for renderer time `seconds`.
double animationSeconds(const DeformSettings& s, double seconds) { return seconds * double(s.speed); }

} // namespace

shader::DeformParams deformParamsAt(const DeformFrame& frame, const Mesh& mesh, double seconds, Pose* pose) {
    shader::DeformParams d{};
    if (frame.animated) {
        d.counts = glm::ivec4(0, 0, mesh.animation ? mesh.animation->morphTargets : 0, STEPMAP_DEFORM_ANIMATION);
        if (pose && mesh.animation) *pose = samplePose(*mesh.animation, frame.settings.animation, animationSeconds(frame.settings, seconds));
    } else {
        d = reference::proceduralParams(proceduralDeform(frame.settings, frame.rest, seconds));
    }
    d.counts.x = int(mesh.weldedPositions.size());
    d.counts.y = int(mesh.positions.size());
    const GridSpec& w = frame.window;
    d.window = glm::vec4(glm::vec3(w.dims) * (0.5f * w.voxelSize), w.voxelSize);
    d.anchor = glm::vec4(w.origin, 1.0f / w.voxelSize);
    d.windowDims = glm::ivec4(w.dims, 0);
    return d;
}

reference::DeformedMesh deformOnCpu(const DeformFrame& frame, const Mesh& mesh, double seconds, bool withNormals) {
    Pose pose;
    shader::DeformParams d = deformParamsAt(frame, mesh, seconds, &pose);
    if (frame.animated) return reference::deformAnimated(mesh, *mesh.animation, pose, withNormals);
    return reference::deformProcedural(mesh, d, withNormals);
}

Expected<DeformFrame> makeDeformFrame(const Mesh& mesh, const DeformSettings& settings, int N, int marginVoxels) {
    Status ok = checkDeform(settings, mesh);
    if (!ok) return ok.error();
    DeformFrame f;
    f.settings = settings;
    f.animated = settings.kind == DeformKind::Animation;
    f.rest = mesh.bounds();
    std::set<double> times;
    const double period = deformPeriod(settings, mesh);
    const int samples = 64;
    for (int i = 0; i < (period > 0.0 ? samples : 1); ++i) times.insert(period * i / samples);
    if (f.animated && period > 0.0) {
        for (size_t a = 0; a < mesh.animation->animations.size(); ++a) {
            if (settings.animation != kAllAnimations && int(a) != settings.animation) continue;
            for (const AnimationSampler& s : mesh.animation->animations[a].samplers)
                for (float key : s.times)
                    if (times.size() < 1024) times.insert(double(key) / std::fabs(double(settings.speed)));
        }
    }
    glm::vec3 extent(0.0f);
    f.reach = Bounds{glm::vec3(INFINITY), glm::vec3(-INFINITY)};
    f.window.voxelSize = 1.0f; // deformParamsAt needs a valid window; the real one follows
    f.window.dims = glm::ivec3(1);
    for (double t : times) {
        reference::DeformedMesh d = deformOnCpu(f, mesh, t, false);
        Bounds b = reference::pointBounds(d.weldedPositions);
        for (int a = 0; a < 3; ++a)
            if (!std::isfinite(b.min[a]) || !std::isfinite(b.max[a]))
                return makeError("the deformation moves a vertex to a position that is not finite (time " + std::to_string(t) + " s)");
        extent = glm::max(extent, b.extent());
        f.reach.min = glm::min(f.reach.min, b.min);
        f.reach.max = glm::max(f.reach.max, b.max);
    }
    const float longest = std::fmax(extent.x, std::fmax(extent.y, extent.z));
    if (!(longest > 0.0f)) return makeError("the deformed mesh has no extent");
    GridSpec& g = f.window;
    g.voxelSize = longest / float(N);
    for (int a = 0; a < 3; ++a) g.dims[a] = std::max(1, int(std::ceil(extent[a] / g.voxelSize - 1e-4f))) + 2 + 2 * marginVoxels;
    g.origin = f.rest.center() - glm::vec3(g.dims) * (0.5f * g.voxelSize);
    // Poses between the samples may reach a little further: grow by the grid's margin and padding.
    f.reach.min -= glm::vec3(float(1 + marginVoxels) * g.voxelSize);
    f.reach.max += glm::vec3(float(1 + marginVoxels) * g.voxelSize);
    return f;
}

} // namespace stepmap
