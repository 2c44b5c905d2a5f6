// glTF skins, morph targets and animation channels, checked like the rest of the loader: every
// index and accessor is validated before it is read, and a problem is one line naming the element.
#include <cmath>
#include <cstring>
#include <map>

#include <glm/gtc/type_ptr.hpp>

#include "reference/deform.h"
#include "scene/gltf_internal.h"
#include "scene/limits.h"

namespace stepmap::gltf {

size_t componentSize(int componentType) {
    switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_INT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    case TINYGLTF_COMPONENT_TYPE_DOUBLE: return 8;
    default: return 0;
    }
}

size_t componentCount(int type) {
    switch (type) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    case TINYGLTF_TYPE_MAT2: return 4;
    case TINYGLTF_TYPE_MAT3: return 9;
    case TINYGLTF_TYPE_MAT4: return 16;
    default: return 0;
    }
}

std::vector<int> nodeParents(const tinygltf::Model& model) {
    const size_t n = model.nodes.size();
    std::vector<int> parent(n, -1);
    for (size_t i = 0; i < n; ++i)
        for (int child : model.nodes[i].children) {
            if (child < 0 || size_t(child) >= n)
                fail("node " + std::to_string(i), "child " + std::to_string(child) + " does not exist");
            int& p = parent[size_t(child)];
            if (p == int(i)) fail("node " + std::to_string(i), "lists child " + std::to_string(child) + " twice");
            if (p >= 0)
                fail("node " + std::to_string(child), "has two parents (nodes " + std::to_string(p) + " and " + std::to_string(i) + ")");
            p = int(i);
        }
    // With one parent each, a cycle is a parent chain that comes back to itself. Each node is
    // walked up from once: 1 = on the chain being walked, 2 = leads to a root.
    std::vector<char> state(n, 0);
    std::vector<int> chain;
    for (size_t i = 0; i < n; ++i) {
        int k = int(i);
        chain.clear();
        while (k >= 0 && state[size_t(k)] == 0) {
            state[size_t(k)] = 1;
            chain.push_back(k);
            k = parent[size_t(k)];
        }
        if (k >= 0 && state[size_t(k)] == 1) fail("node " + std::to_string(k), "the node hierarchy has a cycle");
        for (int c : chain) state[size_t(c)] = 2;
    }
    return parent;
}

CheckedAccessor checkAccessor(const tinygltf::Model& model, int index, const std::string& user) {
    if (index < 0 || size_t(index) >= model.accessors.size())
        fail(user, "accessor " + std::to_string(index) + " does not exist");
    const std::string element = "accessor " + std::to_string(index);
    const tinygltf::Accessor& acc = model.accessors[size_t(index)];
    if (acc.sparse.isSparse) fail(element, "sparse accessors are not supported");
    if (acc.bufferView < 0 || size_t(acc.bufferView) >= model.bufferViews.size())
        fail(element, "bufferView " + std::to_string(acc.bufferView) + " does not exist");
    const tinygltf::BufferView& view = model.bufferViews[size_t(acc.bufferView)];
    const std::string viewElement = "bufferView " + std::to_string(acc.bufferView);
    if (view.buffer < 0 || size_t(view.buffer) >= model.buffers.size())
        fail(viewElement, "buffer " + std::to_string(view.buffer) + " does not exist");
    const tinygltf::Buffer& buffer = model.buffers[size_t(view.buffer)];
    if (view.byteOffset > buffer.data.size() || view.byteLength > buffer.data.size() - view.byteOffset)
        fail(viewElement, "bytes " + std::to_string(view.byteOffset) + " + " + std::to_string(view.byteLength) +
                              " run past the end of buffer " + std::to_string(view.buffer) + " (" +
                              std::to_string(buffer.data.size()) + " bytes)");
    const size_t elementSize = componentSize(acc.componentType) * componentCount(acc.type);
    if (elementSize == 0) fail(element, "unknown componentType or type");
    if (acc.count == 0) fail(element, "count is 0");
    const size_t stride = view.byteStride != 0 ? view.byteStride : elementSize;
    if (stride < elementSize)
        fail(element, "byteStride " + std::to_string(stride) + " is smaller than one element (" +
                          std::to_string(elementSize) + " bytes)");
    // Last byte read: byteOffset + (count - 1) * stride + elementSize, checked without overflow.
    const size_t available = view.byteLength;
    bool fits = acc.byteOffset <= available && elementSize <= available - acc.byteOffset &&
                (acc.count - 1) <= (available - acc.byteOffset - elementSize) / stride;
    if (!fits)
        fail(element, std::to_string(acc.count) + " elements of " + std::to_string(elementSize) + " bytes (stride " +
                          std::to_string(stride) + ", offset " + std::to_string(acc.byteOffset) +
                          ") run past the end of " + viewElement + " (" + std::to_string(view.byteLength) + " bytes)");
    return {buffer.data.data() + view.byteOffset + acc.byteOffset, stride, acc.count, acc.componentType, acc.normalized};
}

glm::vec3 readVec3(const CheckedAccessor& a, size_t i) {
    float v[3];
    std::memcpy(v, a.data + i * a.stride, sizeof v);
    return {v[0], v[1], v[2]};
}

namespace {

std::string accessorName(int index) { return "accessor " + std::to_string(index); }

// Component c of element i as a float: floats as they are, normalised integers scaled to [0, 1]
// (unsigned) or [-1, 1] (signed), other integers as their value.
float readComponent(const CheckedAccessor& a, size_t i, size_t c, bool normalized) {
    const unsigned char* p = a.data + i * a.stride + c * componentSize(a.componentType);
    switch (a.componentType) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
        float v;
        std::memcpy(&v, p, 4);
        return v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? float(*p) / 255.0f : float(*p);
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
        int8_t v;
        std::memcpy(&v, p, 1);
        return normalized ? std::fmax(float(v) / 127.0f, -1.0f) : float(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        uint16_t v;
        std::memcpy(&v, p, 2);
        return normalized ? float(v) / 65535.0f : float(v);
    }
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
        int16_t v;
        std::memcpy(&v, p, 2);
        return normalized ? std::fmax(float(v) / 32767.0f, -1.0f) : float(v);
    }
    default: {
        uint32_t v;
        std::memcpy(&v, p, 4);
        return float(v);
    }
    }
}

const tinygltf::Accessor& accessorOf(const tinygltf::Model& model, int index) { return model.accessors[size_t(index)]; }

// An accessor of `type` whose components are float, or (when allowNormalized) normalised
// unsigned byte/short, with exactly `count` elements when count > 0.
CheckedAccessor checkTyped(const tinygltf::Model& model, int index, const std::string& user, const char* what, int type,
                           bool allowNormalized, size_t count) {
    CheckedAccessor a = checkAccessor(model, index, user);
    const tinygltf::Accessor& acc = accessorOf(model, index);
    bool floatType = acc.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT;
    bool normalizedType = allowNormalized && acc.normalized &&
                          (acc.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
                           acc.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT);
    if (acc.type != type || !(floatType || normalizedType))
        fail(accessorName(index), std::string(what) + " must be " + (allowNormalized ? "float or normalized unsigned byte/short " : "float ") +
                                      (type == TINYGLTF_TYPE_SCALAR ? "SCALAR" : type == TINYGLTF_TYPE_VEC3 ? "VEC3" : type == TINYGLTF_TYPE_VEC4 ? "VEC4" : "MAT4"));
    if (count > 0 && a.count != count)
        fail(accessorName(index), std::string(what) + " has " + std::to_string(a.count) + " elements but POSITION has " +
                                      std::to_string(count));
    return a;
}

glm::mat4 localDefault(const tinygltf::Node& node) {
    if (!node.matrix.empty()) return glm::mat4(glm::make_mat4(node.matrix.data()));
    return glm::mat4(1.0f); // TRS nodes are composed by samplePose from their parts
}

class AnimationReader {
  public:
    AnimationReader(const tinygltf::Model& model, const std::vector<PrimitiveRecord>& primitives, Mesh& mesh)
        : model_(model), primitives_(primitives), mesh_(mesh) {}

    std::shared_ptr<MeshAnimation> read() {
        readNodes();
        const size_t render = mesh_.positions.size();
        renderJoints_.assign(render, glm::uvec4(0));
        renderWeights_.assign(render, glm::vec4(1, 0, 0, 0));
        bindPositions_.assign(render, glm::vec3(0.0f));
        anim_.bindNormals.assign(render, glm::vec3(0.0f, 0.0f, 1.0f));
        for (const PrimitiveRecord& r : primitives_) readPrimitive(r);
        readAnimations();
        perWeldedVertex();
        return std::make_shared<MeshAnimation>(std::move(anim_));
    }

  private:
    void readNodes() {
        const size_t n = model_.nodes.size();
        anim_.nodes.resize(n);
        for (size_t i = 0; i < n; ++i) {
            const tinygltf::Node& node = model_.nodes[i];
            AnimationNode& a = anim_.nodes[i];
            if (!node.matrix.empty() && node.matrix.size() != 16) fail("node " + std::to_string(i), "matrix must have 16 numbers");
            a.hasMatrix = !node.matrix.empty();
            a.matrix = localDefault(node);
            // gltf.cpp's mesh reader already checked the sizes of these.
            if (node.translation.size() == 3) a.translation = glm::vec3(glm::make_vec3(node.translation.data()));
            if (node.rotation.size() == 4)
                a.rotation = glm::normalize(glm::quat(float(node.rotation[3]), float(node.rotation[0]), float(node.rotation[1]),
                                                      float(node.rotation[2])));
            if (node.scale.size() == 3) a.scale = glm::vec3(glm::make_vec3(node.scale.data()));
            const std::vector<double>* w = &node.weights;
            if (w->empty() && node.mesh >= 0 && size_t(node.mesh) < model_.meshes.size()) w = &model_.meshes[size_t(node.mesh)].weights;
            a.weights.assign(w->begin(), w->end());
        }
        const std::vector<int> parents = nodeParents(model_);
        for (size_t i = 0; i < n; ++i) anim_.nodes[i].parent = parents[i];
    }

    // The joint that moves a primitive without a skin rigidly with its node.
    uint32_t rigidJoint(int node) {
        auto it = rigidJoints_.find(node);
        if (it != rigidJoints_.end()) return it->second;
        uint32_t j = uint32_t(anim_.jointNodes.size());
        anim_.jointNodes.push_back(node);
        anim_.inverseBind.push_back(glm::mat4(1.0f));
        rigidJoints_[node] = j;
        return j;
    }

    uint32_t skinJoints(int skinIndex) {
        auto it = skinOffsets_.find(skinIndex);
        if (it != skinOffsets_.end()) return it->second;
        const std::string element = "skin " + std::to_string(skinIndex);
        if (skinIndex < 0 || size_t(skinIndex) >= model_.skins.size()) fail(element, "does not exist");
        const tinygltf::Skin& skin = model_.skins[size_t(skinIndex)];
        if (skin.joints.empty()) fail(element, "has no joints");
        if (skin.joints.size() > limits::kJointsPerSkin)
            fail(element, "joints: " + std::to_string(skin.joints.size()) + " joints, more than the " +
                              std::to_string(limits::kJointsPerSkin) + " a skin may have (JOINTS_0 counts them in 16 bits)");
        if (anim_.jointNodes.size() + skin.joints.size() > limits::kJoints)
            fail(element, "joints: the skins in use have more than the " + std::to_string(limits::kJoints) +
                              " joints a model may have");
        uint32_t offset = uint32_t(anim_.jointNodes.size());
        CheckedAccessor ibm;
        if (skin.inverseBindMatrices >= 0) {
            ibm = checkTyped(model_, skin.inverseBindMatrices, element + " inverseBindMatrices", "inverseBindMatrices",
                             TINYGLTF_TYPE_MAT4, false, 0);
            if (ibm.count < skin.joints.size())
                fail(accessorName(skin.inverseBindMatrices),
                     "inverseBindMatrices has " + std::to_string(ibm.count) + (ibm.count == 1 ? " matrix" : " matrices") + " but " + element + " has " +
                         std::to_string(skin.joints.size()) + " joints");
        }
        for (size_t j = 0; j < skin.joints.size(); ++j) {
            int node = skin.joints[j];
            if (node < 0 || size_t(node) >= model_.nodes.size())
                fail(element, "joint " + std::to_string(j) + " is node " + std::to_string(node) + ", which does not exist");
            glm::mat4 m(1.0f);
            if (ibm.data) {
                float v[16];
                std::memcpy(v, ibm.data + j * ibm.stride, sizeof v);
                m = glm::make_mat4(v);
                for (float x : v)
                    if (!std::isfinite(x))
                        fail(accessorName(skin.inverseBindMatrices), "inverse bind matrix " + std::to_string(j) + " is not finite");
            }
            anim_.jointNodes.push_back(node);
            anim_.inverseBind.push_back(m);
        }
        skinOffsets_[skinIndex] = offset;
        return offset;
    }

    void readPrimitive(const PrimitiveRecord& r) {
        const tinygltf::Primitive& prim = *r.primitive;
        const CheckedAccessor positions = checkAccessor(model_, prim.attributes.at("POSITION"), r.element + " POSITION");
        CheckedAccessor normals;
        if (auto it = prim.attributes.find("NORMAL"); it != prim.attributes.end())
            normals = checkAccessor(model_, it->second, r.element + " NORMAL");
        for (uint32_t i = 0; i < r.count; ++i) {
            bindPositions_[r.base + i] = readVec3(positions, i);
            if (normals.data) anim_.bindNormals[r.base + i] = readVec3(normals, i);
        }
        if (!normals.data) missingNormals_ = true;

        if (prim.attributes.count("JOINTS_1") || prim.attributes.count("WEIGHTS_1"))
            fail(r.element, "JOINTS_1/WEIGHTS_1 (more than four joints per vertex) are not supported");
        if (r.skin >= 0) {
            auto jointsIt = prim.attributes.find("JOINTS_0");
            auto weightsIt = prim.attributes.find("WEIGHTS_0");
            if (jointsIt == prim.attributes.end() || weightsIt == prim.attributes.end())
                fail(r.element, "node " + std::to_string(r.node) + " uses skin " + std::to_string(r.skin) +
                                    " but the primitive has no " + (jointsIt == prim.attributes.end() ? "JOINTS_0" : "WEIGHTS_0"));
            uint32_t offset = skinJoints(r.skin);
            size_t jointCount = model_.skins[size_t(r.skin)].joints.size();
            CheckedAccessor joints = checkAccessor(model_, jointsIt->second, r.element + " JOINTS_0");
            const tinygltf::Accessor& jacc = accessorOf(model_, jointsIt->second);
            if (jacc.type != TINYGLTF_TYPE_VEC4 || (jacc.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
                                                    jacc.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT))
                fail(accessorName(jointsIt->second), "JOINTS_0 must be unsigned byte or short VEC4");
            if (joints.count != r.count)
                fail(accessorName(jointsIt->second), "JOINTS_0 has " + std::to_string(joints.count) + " elements but POSITION has " +
                                                         std::to_string(r.count));
            CheckedAccessor weights = checkTyped(model_, weightsIt->second, r.element + " WEIGHTS_0", "WEIGHTS_0",
                                                 TINYGLTF_TYPE_VEC4, true, r.count);
            for (uint32_t i = 0; i < r.count; ++i) {
                glm::uvec4 j;
                glm::vec4 w;
                float sum = 0.0f;
                for (int c = 0; c < 4; ++c) {
                    float jv = readComponent(joints, i, size_t(c), false);
                    w[c] = readComponent(weights, i, size_t(c), weights.normalized);
                    if (!std::isfinite(w[c]) || w[c] < 0.0f)
                        fail(r.element, "WEIGHTS_0 of vertex " + std::to_string(i) + " is negative or not finite");
                    if (w[c] > 0.0f && size_t(jv) >= jointCount)
                        fail(r.element, "JOINTS_0 of vertex " + std::to_string(i) + " is " + std::to_string(uint32_t(jv)) +
                                            ", but skin " + std::to_string(r.skin) + " has only " + std::to_string(jointCount) + " joints");
                    j[c] = w[c] > 0.0f ? offset + uint32_t(jv) : offset;
                    sum += w[c];
                }
                if (!(sum > 0.0f)) fail(r.element, "WEIGHTS_0 of vertex " + std::to_string(i) + " are all zero");
                renderJoints_[r.base + i] = j;
                renderWeights_[r.base + i] = w / sum;
            }
        } else {
            // glTF ignores the transform of a skinned mesh's node; other meshes move with theirs.
            uint32_t j = r.node >= 0 ? rigidJoint(r.node) : rigidJoint(-1);
            for (uint32_t i = 0; i < r.count; ++i) renderJoints_[r.base + i] = glm::uvec4(j, j, j, j);
        }

        for (size_t t = 0; t < prim.targets.size(); ++t) {
            const std::string element = r.element + " target " + std::to_string(t);
            morphDeltas_ += r.count;
            if (morphDeltas_ > limits::kMorphDeltas)
                fail(element, "the morph targets add up to more than the " + std::to_string(limits::kMorphDeltas) +
                                  " vertex deltas a model may have (targets x vertices)");
            Target target{r.base, r.count, r.node, int(t), {}, {}};
            for (const auto& [semantic, index] : prim.targets[t]) {
                if (semantic != "POSITION" && semantic != "NORMAL") continue; // TANGENT etc. are not used
                CheckedAccessor a = checkTyped(model_, index, element + " " + semantic, semantic.c_str(), TINYGLTF_TYPE_VEC3,
                                               false, r.count);
                std::vector<glm::vec3>& out = semantic == "POSITION" ? target.positions : target.normals;
                out.resize(r.count);
                for (uint32_t i = 0; i < r.count; ++i) {
                    out[i] = readVec3(a, i);
                    if (!std::isfinite(out[i].x) || !std::isfinite(out[i].y) || !std::isfinite(out[i].z))
                        fail(accessorName(index), semantic + " delta of vertex " + std::to_string(i) + " is not finite");
                }
            }
            targets_.push_back(std::move(target));
        }
        if (!prim.targets.empty() && r.node >= 0) {
            const std::vector<float>& w = anim_.nodes[size_t(r.node)].weights;
            if (!w.empty() && w.size() != prim.targets.size())
                fail("mesh " + std::to_string(r.mesh), "weights has " + std::to_string(w.size()) + " values but " + r.element +
                                                           " has " + std::to_string(prim.targets.size()) + " morph targets");
        }
    }

    static AnimationSampler::Interpolation interpolation(const std::string& name, const std::string& element) {
        if (name.empty() || name == "LINEAR") return AnimationSampler::Interpolation::Linear;
        if (name == "STEP") return AnimationSampler::Interpolation::Step;
        if (name == "CUBICSPLINE") return AnimationSampler::Interpolation::CubicSpline;
        fail(element, "unknown interpolation \"" + name + "\" (expected LINEAR, STEP or CUBICSPLINE)");
    }

    void readAnimations() {
        for (size_t ai = 0; ai < model_.animations.size(); ++ai) {
            const tinygltf::Animation& src = model_.animations[ai];
            const std::string element = "animation " + std::to_string(ai);
            Animation a;
            a.name = src.name.empty() ? element : src.name;
            std::vector<int> samplerComponents(src.samplers.size(), -1);
            std::vector<char> samplerIsWeights(src.samplers.size(), 0);
            for (size_t ci = 0; ci < src.channels.size(); ++ci) {
                const tinygltf::AnimationChannel& ch = src.channels[ci];
                const std::string chElement = element + " channel " + std::to_string(ci);
                if (ch.target_node < 0 || size_t(ch.target_node) >= model_.nodes.size())
                    fail(chElement, "target node " + std::to_string(ch.target_node) + " does not exist");
                if (ch.sampler < 0 || size_t(ch.sampler) >= src.samplers.size())
                    fail(chElement, "sampler " + std::to_string(ch.sampler) + " does not exist");
                AnimationChannel out;
                out.node = ch.target_node;
                out.sampler = ch.sampler;
                int components = 0;
                if (ch.target_path == "translation") out.path = AnimationChannel::Path::Translation, components = 3;
                else if (ch.target_path == "rotation") out.path = AnimationChannel::Path::Rotation, components = 4;
                else if (ch.target_path == "scale") out.path = AnimationChannel::Path::Scale, components = 3;
                else if (ch.target_path == "weights") {
                    out.path = AnimationChannel::Path::Weights;
                    components = int(targetsOfNode(ch.target_node));
                    if (components == 0)
                        fail(chElement, "animates the weights of node " + std::to_string(ch.target_node) + ", which has no morph targets");
                } else
                    fail(chElement, "unknown target path \"" + ch.target_path + "\" (expected translation, rotation, scale or weights)");
                if (out.path != AnimationChannel::Path::Weights && anim_.nodes[size_t(ch.target_node)].hasMatrix)
                    fail(chElement, "animates node " + std::to_string(ch.target_node) + ", which has a matrix (glTF allows only TRS nodes to be animated)");
                int& expected = samplerComponents[size_t(ch.sampler)];
                char isWeights = out.path == AnimationChannel::Path::Weights;
                if (expected >= 0 && (expected != components || samplerIsWeights[size_t(ch.sampler)] != isWeights))
                    fail(chElement, "sampler " + std::to_string(ch.sampler) + " is shared by channels of different types");
                expected = components;
                samplerIsWeights[size_t(ch.sampler)] = isWeights;
                a.channels.push_back(out);
            }
            for (size_t si = 0; si < src.samplers.size(); ++si) {
                const tinygltf::AnimationSampler& s = src.samplers[si];
                const std::string sElement = element + " sampler " + std::to_string(si);
                AnimationSampler out;
                out.interpolation = interpolation(s.interpolation, sElement);
                if (samplerComponents[si] < 0) { // no channel uses it
                    a.samplers.push_back(std::move(out));
                    continue;
                }
                out.components = samplerComponents[si];
                CheckedAccessor input = checkTyped(model_, s.input, sElement + " input", "animation input", TINYGLTF_TYPE_SCALAR, false, 0);
                if (input.count > limits::kKeyframes)
                    fail(accessorName(s.input), "animation input: " + std::to_string(input.count) + " keyframes, more than the " +
                                                    std::to_string(limits::kKeyframes) + " a sampler may have");
                out.times.resize(input.count);
                for (size_t i = 0; i < input.count; ++i) {
                    out.times[i] = readComponent(input, i, 0, false);
                    if (!std::isfinite(out.times[i]) || out.times[i] < 0.0f)
                        fail(accessorName(s.input), "keyframe time " + std::to_string(i) + " is negative or not finite");
                    if (i > 0 && out.times[i] < out.times[i - 1])
                        fail(accessorName(s.input), "keyframe times must not decrease (time " + std::to_string(i) + ")");
                }
                const bool cubic = out.interpolation == AnimationSampler::Interpolation::CubicSpline;
                const bool isWeights = samplerIsWeights[si] != 0;
                int type = isWeights ? TINYGLTF_TYPE_SCALAR : out.components == 3 ? TINYGLTF_TYPE_VEC3 : TINYGLTF_TYPE_VEC4;
                CheckedAccessor output = checkTyped(model_, s.output, sElement + " output", "animation output", type, true, 0);
                const size_t perKey = (cubic ? 3 : 1) * size_t(isWeights ? out.components : 1);
                if (output.count != input.count * perKey)
                    fail(accessorName(s.output), "animation output has " + std::to_string(output.count) + " elements, expected " +
                                                     std::to_string(input.count * perKey) + " (" + std::to_string(input.count) +
                                                     " keyframes" + (cubic ? " x 3 for CUBICSPLINE" : "") +
                                                     (isWeights ? " x " + std::to_string(out.components) + " morph targets" : "") + ")");
                const size_t componentsPerElement = isWeights ? 1 : size_t(out.components);
                animationValues_ += output.count * componentsPerElement;
                if (animationValues_ > limits::kAnimationValues)
                    fail(accessorName(s.output), "the animations add up to more than the " + std::to_string(limits::kAnimationValues) +
                                                     " keyframe values a model may have");
                out.values.resize(output.count * componentsPerElement);
                for (size_t i = 0; i < output.count; ++i)
                    for (size_t c = 0; c < componentsPerElement; ++c) {
                        float v = readComponent(output, i, c, output.normalized);
                        if (!std::isfinite(v)) fail(accessorName(s.output), "animation value " + std::to_string(i) + " is not finite");
                        out.values[i * componentsPerElement + c] = v;
                    }
                a.duration = std::max(a.duration, out.times.back());
                a.samplers.push_back(std::move(out));
            }
            anim_.animations.push_back(std::move(a));
        }
    }

    size_t targetsOfNode(int node) const {
        size_t n = 0;
        for (const Target& t : targets_)
            if (t.node == node) n = std::max(n, size_t(t.index) + 1);
        return n;
    }

    // Per welded vertex data from the welded vertex's first render vertex; dense morph deltas.
    void perWeldedVertex() {
        const size_t welded = mesh_.weldedPositions.size(), render = mesh_.positions.size();
        std::vector<uint32_t> first(welded, UINT32_MAX);
        for (size_t v = 0; v < render; ++v)
            if (first[mesh_.weldIndex[v]] == UINT32_MAX) first[mesh_.weldIndex[v]] = uint32_t(v);
        anim_.joints.resize(welded);
        anim_.weights.resize(welded);
        anim_.bindPositions.resize(welded);
        for (size_t i = 0; i < welded; ++i) {
            anim_.joints[i] = renderJoints_[first[i]];
            anim_.weights[i] = renderWeights_[first[i]];
            anim_.bindPositions[i] = bindPositions_[first[i]];
        }
        anim_.morphTargets = int(targets_.size());
        anim_.positionDeltas.assign(targets_.size() * welded, glm::vec3(0.0f));
        anim_.normalDeltas.assign(targets_.size() * render, glm::vec3(0.0f));
        for (size_t k = 0; k < targets_.size(); ++k) {
            const Target& t = targets_[k];
            anim_.morphNode.push_back(std::max(t.node, 0));
            anim_.morphWeight.push_back(t.index);
            for (uint32_t i = 0; i < t.count; ++i) {
                uint32_t v = t.base + i;
                if (!t.positions.empty() && first[mesh_.weldIndex[v]] == v) anim_.positionDeltas[k * welded + mesh_.weldIndex[v]] = t.positions[i];
                if (!t.normals.empty()) anim_.normalDeltas[k * render + v] = t.normals[i];
            }
        }
        if (anim_.nodes.empty()) anim_.nodes.emplace_back(); // for a file without nodes: joint -1 maps here
        for (int& node : anim_.jointNodes)
            if (node < 0) node = int(anim_.nodes.size()) - 1;
        if (missingNormals_) bindNormalsFromFaces();
    }

    // A primitive without normals: area-weighted normals of the bind pose over welded vertices.
    void bindNormalsFromFaces() {
        std::vector<glm::vec3> sum(mesh_.weldedPositions.size(), glm::vec3(0.0f));
        for (size_t t = 0; t + 2 < mesh_.indices.size(); t += 3) {
            uint32_t a = mesh_.indices[t], b = mesh_.indices[t + 1], c = mesh_.indices[t + 2];
            glm::vec3 n = glm::cross(bindPositions_[b] - bindPositions_[a], bindPositions_[c] - bindPositions_[a]);
            for (uint32_t v : {a, b, c}) sum[mesh_.weldIndex[v]] += n;
        }
        for (size_t v = 0; v < mesh_.positions.size(); ++v) {
            glm::vec3 n = sum[mesh_.weldIndex[v]];
            float len = glm::length(n);
            anim_.bindNormals[v] = len > 0.0f ? n / len : glm::vec3(0.0f, 0.0f, 1.0f);
        }
    }

    struct Target {
        uint32_t base, count;
        int node, index;
        std::vector<glm::vec3> positions, normals; // empty when the target lacks the attribute
    };

    const tinygltf::Model& model_;
    const std::vector<PrimitiveRecord>& primitives_;
    Mesh& mesh_;
    MeshAnimation anim_;
    std::vector<glm::uvec4> renderJoints_;
    std::vector<glm::vec4> renderWeights_;
    std::vector<glm::vec3> bindPositions_;
    std::vector<Target> targets_;
    std::map<int, uint32_t> rigidJoints_;
    std::map<int, uint32_t> skinOffsets_;
    bool missingNormals_ = false;
    size_t morphDeltas_ = 0;     // targets x vertices so far (limits::kMorphDeltas)
    size_t animationValues_ = 0; // keyframe values so far (limits::kAnimationValues)
};

} // namespace

bool hasDeformation(const tinygltf::Model& model, const std::vector<PrimitiveRecord>& primitives) {
    if (!model.animations.empty()) return true;
    for (const PrimitiveRecord& r : primitives)
        if (r.skin >= 0 || !r.primitive->targets.empty()) return true;
    return false;
}

std::shared_ptr<MeshAnimation> readAnimation(const tinygltf::Model& model, const std::vector<PrimitiveRecord>& primitives,
                                             Mesh& mesh) {
    std::shared_ptr<MeshAnimation> anim = AnimationReader(model, primitives, mesh).read();
    // The static mesh is the default pose (node transforms, default morph weights), computed by
    // the same arithmetic as the deform pass, so every render vertex sits on its welded vertex.
    reference::DeformedMesh posed = reference::deformAnimated(mesh, *anim, samplePose(*anim, kRestPose, 0.0));
    mesh.weldedPositions = posed.weldedPositions;
    for (size_t v = 0; v < mesh.positions.size(); ++v) mesh.positions[v] = posed.weldedPositions[mesh.weldIndex[v]];
    mesh.normals = posed.normals;
    for (const glm::vec3& p : mesh.weldedPositions)
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
            fail("the default pose (skin and node transforms) puts a vertex at a position that is not finite");
    return anim;
}

} // namespace stepmap::gltf
