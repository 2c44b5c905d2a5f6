// Sampling glTF animation channels and the per-frame parameters of the procedural deformers.
#include "scene/animation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <glm/gtc/matrix_transform.hpp>

namespace stepmap {

const char* deformKindName(DeformKind kind) {
    switch (kind) {
    case DeformKind::None: return "none";
    case DeformKind::Twist: return "twist";
    case DeformKind::Bend: return "bend";
    case DeformKind::Breathe: return "breathe";
    case DeformKind::Animation: return "animation";
    }
    return "none";
}

bool parseDeformKind(const std::string& name, DeformKind& kind) {
    for (DeformKind k : {DeformKind::None, DeformKind::Twist, DeformKind::Bend, DeformKind::Breathe, DeformKind::Animation})
        if (name == deformKindName(k)) {
            kind = k;
            return true;
        }
    return false;
}

namespace {

// Where `t` falls among the keys: interval [i, i + 1] and the fraction u within it. Before the
// first key: i = 0, u = 0; after the last: i = last, u = 0 (the value is held).
struct KeySpan {
    size_t i = 0;
    float u = 0.0f;
    float dt = 0.0f;
    bool last = false;
};

KeySpan findKey(const std::vector<float>& times, float t) {
    KeySpan k;
    if (times.size() < 2 || t <= times.front()) return k;
    if (t >= times.back()) {
        k.i = times.size() - 1;
        k.last = true;
        return k;
    }
    size_t hi = size_t(std::upper_bound(times.begin(), times.end(), t) - times.begin());
    k.i = hi - 1;
    k.dt = times[hi] - times[k.i];
    k.u = k.dt > 0.0f ? (t - times[k.i]) / k.dt : 0.0f;
    return k;
}

// The sampler's value at time t, `components` floats.
std::vector<float> sample(const AnimationSampler& s, float t, bool isRotation) {
    const size_t n = size_t(s.components);
    const bool cubic = s.interpolation == AnimationSampler::Interpolation::CubicSpline;
    const size_t stride = cubic ? 3 * n : n;
    const size_t offset = cubic ? n : 0; // the value sits between the in- and out-tangent
    auto value = [&](size_t key, size_t c) { return s.values[key * stride + offset + c]; };
    std::vector<float> out(n);
    KeySpan k = findKey(s.times, t);
    bool hold = k.last || s.times.size() < 2 || s.interpolation == AnimationSampler::Interpolation::Step || k.dt <= 0.0f;
    if (hold) {
        for (size_t c = 0; c < n; ++c) out[c] = value(k.i, c);
    } else if (cubic) {
        // glTF 2.0 appendix C: Hermite spline with tangents scaled by the key interval.
        float u = k.u, u2 = u * u, u3 = u2 * u;
        float h00 = 2 * u3 - 3 * u2 + 1, h10 = u3 - 2 * u2 + u, h01 = -2 * u3 + 3 * u2, h11 = u3 - u2;
        for (size_t c = 0; c < n; ++c) {
            float v0 = value(k.i, c), v1 = value(k.i + 1, c);
            float b0 = s.values[k.i * stride + 2 * n + c]; // out-tangent of key i
            float a1 = s.values[(k.i + 1) * stride + c];   // in-tangent of key i + 1
            out[c] = h00 * v0 + h10 * k.dt * b0 + h01 * v1 + h11 * k.dt * a1;
        }
    } else if (isRotation) {
        glm::quat q0(value(k.i, 3), value(k.i, 0), value(k.i, 1), value(k.i, 2));
        glm::quat q1(value(k.i + 1, 3), value(k.i + 1, 0), value(k.i + 1, 1), value(k.i + 1, 2));
        glm::quat q = glm::slerp(q0, q1, k.u); // glm takes the shorter arc
        out = {q.x, q.y, q.z, q.w};
    } else {
        for (size_t c = 0; c < n; ++c) out[c] = value(k.i, c) + (value(k.i + 1, c) - value(k.i, c)) * k.u;
    }
    if (isRotation && n == 4) {
        glm::quat q(out[3], out[0], out[1], out[2]);
        float len = glm::length(q);
        if (len > 0.0f) q /= len;
        out = {q.x, q.y, q.z, q.w};
    }
    return out;
}

float loopTime(double seconds, double duration) {
    if (!(duration > 0.0)) return 0.0f;
    double t = std::fmod(seconds, duration);
    if (t < 0.0) t += duration;
    return float(t);
}

} // namespace

Pose samplePose(const MeshAnimation& anim, int animation, double seconds) {
    std::vector<AnimationNode> nodes = anim.nodes;
    double duration = 0.0;
    for (size_t i = 0; i < anim.animations.size(); ++i)
        if (animation == kAllAnimations || int(i) == animation) duration = std::max(duration, double(anim.animations[i].duration));
    for (size_t i = 0; i < anim.animations.size(); ++i) {
        if (animation != kAllAnimations && int(i) != animation) continue;
        const Animation& a = anim.animations[i];
        const float t = loopTime(seconds, duration);
        for (const AnimationChannel& ch : a.channels) {
            AnimationNode& node = nodes[size_t(ch.node)];
            const AnimationSampler& s = a.samplers[size_t(ch.sampler)];
            std::vector<float> v = sample(s, t, ch.path == AnimationChannel::Path::Rotation);
            switch (ch.path) {
            case AnimationChannel::Path::Translation: node.translation = {v[0], v[1], v[2]}; break;
            case AnimationChannel::Path::Scale: node.scale = {v[0], v[1], v[2]}; break;
            case AnimationChannel::Path::Rotation: node.rotation = glm::quat(v[3], v[0], v[1], v[2]); break;
            case AnimationChannel::Path::Weights: node.weights = v; break;
            }
        }
    }
    // Global transforms, parents first, only for the nodes the joints need. A node's chain of
    // ancestors is climbed with a list, not a recursion, so a chain of any depth is fine, and each
    // node is computed once (the loader rejects cycles; a chain longer than the node count stops).
    std::vector<glm::mat4> global(nodes.size());
    std::vector<char> done(nodes.size(), 0);
    std::vector<size_t> chain;
    auto globalOf = [&](size_t i) -> const glm::mat4& {
        chain.clear();
        for (size_t k = i; !done[k] && chain.size() <= nodes.size();) {
            chain.push_back(k);
            if (nodes[k].parent < 0) break;
            k = size_t(nodes[k].parent);
        }
        for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
            const AnimationNode& n = nodes[*it];
            glm::mat4 local = n.hasMatrix ? n.matrix
                                          : glm::translate(glm::mat4(1.0f), n.translation) * glm::mat4_cast(n.rotation) *
                                                glm::scale(glm::mat4(1.0f), n.scale);
            global[*it] = n.parent >= 0 ? global[size_t(n.parent)] * local : local;
            done[*it] = 1;
        }
        return global[i];
    };
    Pose pose;
    pose.jointMatrices.resize(anim.jointNodes.size());
    for (size_t j = 0; j < anim.jointNodes.size(); ++j)
        pose.jointMatrices[j] = anim.post * globalOf(size_t(anim.jointNodes[j])) * anim.inverseBind[j];
    pose.morphWeights.resize(size_t(anim.morphTargets), 0.0f);
    for (int k = 0; k < anim.morphTargets; ++k) {
        const std::vector<float>& w = nodes[size_t(anim.morphNode[size_t(k)])].weights;
        size_t index = size_t(anim.morphWeight[size_t(k)]);
        pose.morphWeights[size_t(k)] = index < w.size() ? w[index] : 0.0f;
    }
    return pose;
}

ProceduralDeform proceduralDeform(const DeformSettings& settings, const Bounds& rest, double seconds) {
    ProceduralDeform d;
    d.kind = settings.kind;
    d.axis = settings.axis;
    d.amplitude = settings.amplitude;
    d.rest = rest;
    // The phase in whole cycles, reduced before the sine so long run times keep their precision.
    double cycles = seconds * double(settings.speed);
    cycles -= std::floor(cycles);
    d.phase = float(std::sin(2.0 * M_PI * cycles));
    return d;
}

double deformPeriod(const DeformSettings& settings, const Mesh& mesh) {
    if (settings.kind == DeformKind::None || settings.speed == 0.0f) return 0.0;
    if (settings.kind == DeformKind::Animation) {
        if (!mesh.animation) return 0.0;
        double duration = 0.0;
        for (size_t i = 0; i < mesh.animation->animations.size(); ++i)
            if (settings.animation == kAllAnimations || int(i) == settings.animation)
                duration = std::max(duration, double(mesh.animation->animations[i].duration));
        return duration / std::fabs(double(settings.speed));
    }
    return 1.0 / std::fabs(double(settings.speed));
}

namespace {
std::string shown(float v) {
    char text[32];
    std::snprintf(text, sizeof text, "%g", double(v));
    return text;
}
} // namespace

Status checkDeformRanges(const DeformSettings& settings) {
    const float a = settings.amplitude, s = settings.speed;
    if (!(std::fabs(a) <= 100.0f)) return makeError("amplitude: must be in [-100, 100], got " + shown(a));
    if (settings.kind == DeformKind::Breathe && !(a > -1.0f && a < 1.0f))
        return makeError("amplitude: a breathing pulse must stay in (-1, 1) (a relative change of size), got " + shown(a));
    if (!(std::fabs(s) <= 1000.0f)) return makeError("speed: must be in [-1000, 1000], got " + shown(s));
    if (settings.axis < 0 || settings.axis > 2) return makeError("axis: must be x, y or z");
    return {};
}

Status checkDeform(const DeformSettings& settings, const Mesh& mesh) {
    if (Status ok = checkDeformRanges(settings); !ok) return ok;
    if (settings.kind != DeformKind::Animation) return {};
    if (!mesh.animation || mesh.animation->animations.empty())
        return makeError("the mesh has no glTF animation (only glTF files with animations can use \"animation\")");
    size_t count = mesh.animation->animations.size();
    if (settings.animation == kAllAnimations) return {};
    if (settings.animation < 0 || size_t(settings.animation) >= count)
        return makeError("animation " + std::to_string(settings.animation) + " does not exist (the mesh has " +
                         std::to_string(count) + (count == 1 ? " animation)" : " animations)"));
    return {};
}

} // namespace stepmap
