// Shared by the glTF loader's two halves: gltf.cpp (meshes) and gltf_animation.cpp (skins, morph
// targets, animations). Not part of the engine's interface.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>
#include <tiny_gltf.h>

#include "core/error.h"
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

// The external files tinygltf may read for one model: canonical path -> its byteLength.
struct ExternalFiles {
    std::map<std::string, uint64_t> allowed;
};

// Checks every buffer uri of the glTF JSON `json` before tinygltf sees it (gltf_files.cpp): a
// file uri must, once percent-decoded and resolved (`..`, symlinks), name a regular file inside
// `folder` whose size is the buffer's byteLength; a data uri must hold byteLength bytes; the
// node count and the byteLengths stay within limits.h. Images are never read. The error names
// the buffer and quotes the uri's start. JSON that does not parse is left to tinygltf.
Expected<ExternalFiles> checkExternalFiles(std::string_view json, const std::filesystem::path& folder);

// tinygltf file-system callbacks that read only the files of `files` (kept alive by the caller),
// with the checks of readRegularFile, and expand nothing in a path.
tinygltf::FsCallbacks fsCallbacks(const ExternalFiles& files);

// Each node's parent (-1 for a root), after checking the hierarchy: every child exists, no node
// is the child of two nodes (or listed twice), and there is no cycle. Linear in the node and
// child counts; errors through fail().
std::vector<int> nodeParents(const tinygltf::Model& model);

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
