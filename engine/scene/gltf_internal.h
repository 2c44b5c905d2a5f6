// Shared by the glTF loader's two halves: gltf.cpp (meshes) and gltf_animation.cpp (skins, morph
// targets, animations). Not part of the engine's interface.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <tiny_gltf.h>

#include "core/mesh.h"
#include "scene/animation.h"

namespace stepmap::gltf {

// Thrown inside the loader, turned into an Error at loadGltf's boundary.
struct Failure {
    std::string message;
};

[[noreturn]] inline void fail(const std::string& problem) { throw Failure{problem}; }
[[noreturn]] inline void fail(const std::string& element, const std::string& problem) {
    throw Failure{element + ": " + problem};
}

size_t componentSize(int componentType);
size_t componentCount(int type);

// An accessor whose every byte has been checked to lie inside its buffer.
struct CheckedAccessor {
    const unsigned char* data = nullptr;
    size_t stride = 0;
    size_t count = 0;
    int componentType = 0;
    bool normalized = false;
};

// Checks accessor `index` (used by `user`, named in the error when the index is invalid): its
// buffer view and buffer exist and every element lies inside them.
CheckedAccessor checkAccessor(const tinygltf::Model& model, int index, const std::string& user);
glm::vec3 readVec3(const CheckedAccessor& a, size_t i);

// One triangle primitive as the mesh reader placed it: its render vertices are
// [base, base + count) of the Mesh.
struct PrimitiveRecord {
    int node = -1;
    int mesh = -1;
    int skin = -1;
    const tinygltf::Primitive* primitive = nullptr;
    uint32_t base = 0;
    uint32_t count = 0;
    std::string element; // "mesh M primitive P"
};

// Whether the file has anything that moves: skins in use, morph targets or animations.
bool hasDeformation(const tinygltf::Model& model, const std::vector<PrimitiveRecord>& primitives);

// Reads the skins, morph targets and animations of `primitives` into a MeshAnimation for `mesh`
// (finalized: weldIndex filled), checking every index and accessor (errors through fail()). Then
// poses `mesh` (positions, welded positions, normals) in the nodes' default transforms.
std::shared_ptr<MeshAnimation> readAnimation(const tinygltf::Model& model, const std::vector<PrimitiveRecord>& primitives,
                                             Mesh& mesh);

} // namespace stepmap::gltf
