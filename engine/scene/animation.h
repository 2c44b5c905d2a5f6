// Deformation data and its evaluation on the CPU: glTF skins, morph targets and animation
// channels (loaded by loadGltf), and the procedural deformers (twist, bend, breathe) that work on
// any mesh. The deform pass (engine/passes/deform.*) runs the per-vertex part on the GPU; the
// per-frame part that is cheap (sampling the channels, the joint matrices) always runs here.
#pragma once

#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include "core/error.h"
#include "core/mesh.h"

namespace stepmap {

// Which deformation a scene (or the viewer) asks for.
enum class DeformKind { None, Twist, Bend, Breathe, Animation };

// Name as in scene files ("none", "twist", "bend", "breathe", "animation"); parseDeformKind
// returns false for an unknown name.
const char* deformKindName(DeformKind kind);
bool parseDeformKind(const std::string& name, DeformKind& kind);

struct DeformSettings {
    DeformKind kind = DeformKind::None;
    // Twist: the angle in radians between the two ends of the mesh along `axis` at the peak of
    // the motion. Bend: the total bend angle in radians. Breathe: the relative change of size
    // (0.05 = the mesh grows and shrinks by 5 %). Animation: unused.
    float amplitude = 1.0f;
    // Procedural: cycles per second. Animation: playback rate (1 = the file's own timing).
    float speed = 0.25f;
    int axis = 1;       // procedural: the axis the twist turns about / the bend follows (0 x, 1 y, 2 z)
    // Kind Animation: index into the mesh's glTF animations, or kAllAnimations to play them all at
    // once (files such as CesiumMan.glb store one animation per joint).
    int animation = -1;
    bool operator==(const DeformSettings&) const = default;
};

inline constexpr int kAllAnimations = -1;
inline constexpr int kRestPose = -2; // samplePose: the nodes' default transforms, no animation

// One glTF animation sampler: keyframe times (seconds, increasing) and values, `components`
// floats per key (3 translation/scale, 4 rotation quaternion x y z w, morph target count for
// weights); CUBICSPLINE keys hold in-tangent, value, out-tangent (3 * components floats).
struct AnimationSampler {
    enum class Interpolation { Linear, Step, CubicSpline } interpolation = Interpolation::Linear;
    std::vector<float> times;
    std::vector<float> values;
    int components = 0;
};

struct AnimationChannel {
    enum class Path { Translation, Rotation, Scale, Weights } path = Path::Translation;
    int node = 0;    // index into MeshAnimation::nodes
    int sampler = 0; // index into Animation::samplers
};

struct Animation {
    std::string name;
    std::vector<AnimationSampler> samplers;
    std::vector<AnimationChannel> channels;
    float duration = 0.0f; // last keyframe time over all samplers; playback loops over [0, duration]
};

// A glTF node as animation sees it: its default local transform and its parent.
struct AnimationNode {
    int parent = -1;
    bool hasMatrix = false; // a node with `matrix` cannot be animated (glTF rule); matrix is used as is
    glm::mat4 matrix{1.0f};
    glm::vec3 translation{0.0f};
    glm::quat rotation{1.0f, 0.0f, 0.0f, 0.0f};
    glm::vec3 scale{1.0f};
    std::vector<float> weights; // default morph weights of the node's mesh (from node or mesh)
};

// Everything that moves a loaded glTF mesh. Positions follow
//   p = post * sum_j w_j * joint_j * (bind + sum_k m_k * delta_k)
// with joint_j = global(node of joint j) * inverseBind_j. Primitives without a skin are rigid: one
// joint (their own node), weight 1, identity inverse bind matrix. Per-welded-vertex data comes from
// the welded vertex's first render vertex (vertices at one position share it in practice).
struct MeshAnimation {
    std::vector<AnimationNode> nodes;
    std::vector<int> jointNodes;          // per joint: the node that moves it
    std::vector<glm::mat4> inverseBind;   // per joint
    std::vector<glm::uvec4> joints;       // per welded vertex: four joint indices
    std::vector<glm::vec4> weights;       // per welded vertex: their weights, summing to 1
    std::vector<glm::vec3> bindPositions; // per welded vertex, before skinning and morphing
    std::vector<glm::vec3> bindNormals;   // per render vertex
    // Morph targets, concatenated over primitives: target k is driven by weight `morphWeight[k]`
    // of node `morphNode[k]`. Deltas are dense: target k's delta of vertex i at k * count + i.
    int morphTargets = 0;
    std::vector<int> morphNode;
    std::vector<int> morphWeight;
    std::vector<glm::vec3> positionDeltas; // morphTargets * welded vertices
    std::vector<glm::vec3> normalDeltas;   // morphTargets * render vertices (zero where absent)
    std::vector<Animation> animations;
    glm::mat4 post{1.0f}; // applied last (normaliseMesh's centring and scaling)
};

// The per-frame inputs of the deform pass at time t: one matrix per joint (with `post` folded in)
// and one weight per morph target.
struct Pose {
    std::vector<glm::mat4> jointMatrices;
    std::vector<float> morphWeights;
};

// The pose of `animation` (an index, kAllAnimations, or kRestPose for the nodes' default
// transforms) at `seconds`, looping over the animation's duration (the longest one for all).
Pose samplePose(const MeshAnimation& anim, int animation, double seconds);

// Procedural deformer parameters for one frame, derived from DeformSettings, the time and the
// mesh's rest bounds (the deformers are defined relative to them).
struct ProceduralDeform {
    DeformKind kind = DeformKind::None;
    int axis = 1;
    float phase = 0.0f; // sin(2 pi speed t), the motion's current strength in [-1, 1]
    float amplitude = 0.0f;
    Bounds rest;
};
ProceduralDeform proceduralDeform(const DeformSettings& settings, const Bounds& rest, double seconds);

// How long one loop of the deformation takes in seconds (0 for None or a zero speed).
double deformPeriod(const DeformSettings& settings, const Mesh& mesh);

// The ranges of DeformSettings, the same wherever they come from (the scene file's "deform", the
// programs' --amplitude and --speed): amplitude in [-100, 100], for breathe in (-1, 1) (a relative
// change of size: -1 would shrink the object to a point, below it turns it inside out); speed in
// [-1000, 1000]; axis x, y or z. The message starts with the scene file's key ("amplitude: must
// be in ..."), for the caller to put "deform." or "--" before it.
Status checkDeformRanges(const DeformSettings& settings);

// Whether `settings` can be applied to `mesh` (checkDeformRanges first) (animation kind needs glTF animation data and a
// valid index); the error names the problem.
Status checkDeform(const DeformSettings& settings, const Mesh& mesh);

} // namespace stepmap
