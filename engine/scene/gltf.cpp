// glTF 2.0 loading through tinygltf (whose implementation lives in Debian's libtinygltf.so).
// tinygltf parses; everything that points into a buffer is checked here before it is read.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <string>
#include <system_error>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <tiny_gltf.h>

#include "scene/animation.h"
#include "scene/gltf_internal.h"
#include "scene/file_access.h"
#include "scene/limits.h"
#include "scene/mesh_io.h"

namespace stepmap {

namespace {

using gltf::CheckedAccessor;
using gltf::fail;

const char* modeName(int mode) {
    switch (mode) {
    case TINYGLTF_MODE_POINTS:
        return "POINTS";
    case TINYGLTF_MODE_LINE:
        return "LINES";
    case TINYGLTF_MODE_LINE_LOOP:
        return "LINE_LOOP";
    case TINYGLTF_MODE_LINE_STRIP:
        return "LINE_STRIP";
    case TINYGLTF_MODE_TRIANGLES:
        return "TRIANGLES";
    case TINYGLTF_MODE_TRIANGLE_STRIP:
        return "TRIANGLE_STRIP";
    case TINYGLTF_MODE_TRIANGLE_FAN:
        return "TRIANGLE_FAN";
    default:
        return "unknown-mode";
    }
}

// Images are not used; accepting them unread keeps textured files (CesiumMan) loading fast.
bool skipImage(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int,
               void*) {
    return true;
}

std::string trimmed(std::string s) {
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back())))
        s.pop_back();
    size_t start = 0;
    while (start < s.size() && std::isspace(static_cast<unsigned char>(s[start])))
        ++start;
    return s.substr(start);
}

class GltfReader {
  public:
    explicit GltfReader(const tinygltf::Model& model) : model_(model) {}

    Mesh read() {
        if (model_.meshes.empty()) fail("no meshes");
        if (model_.scenes.empty()) {
            for (size_t m = 0; m < model_.meshes.size(); ++m)
                addMesh(int(m), glm::dmat4(1.0), -1, -1);
        } else {
            int sceneIndex = model_.defaultScene >= 0 ? model_.defaultScene : 0;
            if (size_t(sceneIndex) >= model_.scenes.size())
                fail("scene " + std::to_string(sceneIndex), "does not exist (the default scene)");
            addScene(model_.scenes[size_t(sceneIndex)].nodes, "scene " + std::to_string(sceneIndex));
        }
        if (trianglePrimitives_ == 0) {
            std::string found;
            for (const auto& [mode, count] : skipped_)
                found += (found.empty() ? "" : ", ") + std::to_string(count) + " " + mode +
                         (count == 1 ? " primitive" : " primitives");
            fail("no triangle primitives (found: " + (found.empty() ? std::string("none") : found) + ")");
        }
        if (!allHaveNormals_) mesh_.normals.clear(); // finalizeMesh computes them for every vertex
        return std::move(mesh_);
    }

  private:
    static glm::dmat4 localMatrix(const tinygltf::Node& node, const std::string& element) {
        if (!node.matrix.empty()) {
            if (node.matrix.size() != 16) fail(element, "matrix must have 16 numbers");
            return glm::make_mat4(node.matrix.data()); // glTF matrices are column-major, like glm
        }
        glm::dmat4 m(1.0);
        if (!node.translation.empty()) {
            if (node.translation.size() != 3) fail(element, "translation must have 3 numbers");
            m = glm::translate(m, glm::dvec3(node.translation[0], node.translation[1], node.translation[2]));
        }
        if (!node.rotation.empty()) {
            if (node.rotation.size() != 4) fail(element, "rotation must have 4 numbers (a quaternion)");
            glm::dquat q(node.rotation[3], node.rotation[0], node.rotation[1],
                         node.rotation[2]); // w, x, y, z
            double len = glm::length(q);
            if (!(len > 0.0) || !std::isfinite(len)) fail(element, "rotation is not a valid quaternion");
            m = m * glm::mat4_cast(q / len);
        }
        if (!node.scale.empty()) {
            if (node.scale.size() != 3) fail(element, "scale must have 3 numbers");
            m = glm::scale(m, glm::dvec3(node.scale[0], node.scale[1], node.scale[2]));
        }
        return m;
    }

    // The scene's root nodes and everything below them, parents before children and children in
    // their listed order (a depth-first walk with its own stack: any depth is fine).
    void addScene(const std::vector<int>& roots, const std::string& sceneElement) {
        const std::vector<int> parents = gltf::nodeParents(model_);
        std::vector<char> listed(model_.nodes.size(), 0);
        for (int root : roots) {
            const std::string element = "node " + std::to_string(root);
            if (root < 0 || size_t(root) >= model_.nodes.size()) fail(element, "does not exist (a root of " + sceneElement + ")");
            if (parents[size_t(root)] >= 0)
                fail(element, "is a root of " + sceneElement + " but also a child of node " + std::to_string(parents[size_t(root)]));
            if (listed[size_t(root)]) fail(sceneElement, "lists node " + std::to_string(root) + " twice");
            listed[size_t(root)] = 1;
        }
        std::vector<glm::dmat4> world(model_.nodes.size());
        std::vector<int> stack(roots.rbegin(), roots.rend());
        while (!stack.empty()) {
            const int nodeIndex = stack.back();
            stack.pop_back();
            const std::string element = "node " + std::to_string(nodeIndex);
            const tinygltf::Node& node = model_.nodes[size_t(nodeIndex)];
            const int parent = parents[size_t(nodeIndex)];
            world[size_t(nodeIndex)] = (parent >= 0 ? world[size_t(parent)] : glm::dmat4(1.0)) * localMatrix(node, element);
            if (node.mesh >= 0) {
                if (size_t(node.mesh) >= model_.meshes.size())
                    fail(element, "mesh " + std::to_string(node.mesh) + " does not exist");
                addMesh(node.mesh, world[size_t(nodeIndex)], nodeIndex, node.skin);
            }
            stack.insert(stack.end(), node.children.rbegin(), node.children.rend());
        }
    }

    CheckedAccessor checkAccessor(int index, const std::string& user) const {
        return gltf::checkAccessor(model_, index, user);
    }

    CheckedAccessor checkFloatVec3(int index, const std::string& user, const char* semantic) const {
        CheckedAccessor a = checkAccessor(index, user);
        const tinygltf::Accessor& acc = model_.accessors[size_t(index)];
        if (acc.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT || acc.type != TINYGLTF_TYPE_VEC3)
            fail("accessor " + std::to_string(index), std::string(semantic) + " must be float VEC3");
        return a;
    }

    static glm::vec3 readVec3(const CheckedAccessor& a, size_t i) { return gltf::readVec3(a, i); }

    static uint32_t readIndex(const CheckedAccessor& a, size_t i) {
        const unsigned char* p = a.data + i * a.stride;
        switch (a.componentType) {
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
            return *p;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
            uint16_t v;
            std::memcpy(&v, p, sizeof v);
            return v;
        }
        default: {
            uint32_t v;
            std::memcpy(&v, p, sizeof v);
            return v;
        }
        }
    }

    void addMesh(int meshIndex, const glm::dmat4& world, int nodeIndex, int skin) {
        const tinygltf::Mesh& gltfMesh = model_.meshes[size_t(meshIndex)];
        if (mesh_.name.empty()) mesh_.name = gltfMesh.name;
        for (size_t p = 0; p < gltfMesh.primitives.size(); ++p) {
            const std::string element =
                "mesh " + std::to_string(meshIndex) + " primitive " + std::to_string(p);
            const uint32_t before = uint32_t(mesh_.positions.size());
            const size_t primitivesBefore = trianglePrimitives_;
            addPrimitive(gltfMesh.primitives[p], world, element);
            if (trianglePrimitives_ != primitivesBefore)
                primitives_.push_back({nodeIndex, meshIndex, skin, &gltfMesh.primitives[p], before,
                                       uint32_t(mesh_.positions.size()) - before, element});
        }
    }

    void addPrimitive(const tinygltf::Primitive& prim, const glm::dmat4& world, const std::string& element) {
        const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode; // absent means TRIANGLES
        if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
            mode != TINYGLTF_MODE_TRIANGLE_FAN) {
            ++skipped_[modeName(mode)];
            return;
        }
        auto position = prim.attributes.find("POSITION");
        if (position == prim.attributes.end()) fail(element, "has no POSITION attribute");
        const CheckedAccessor positions = checkFloatVec3(position->second, element + " POSITION", "POSITION");
        CheckedAccessor normals;
        auto normal = prim.attributes.find("NORMAL");
        if (normal != prim.attributes.end()) {
            normals = checkFloatVec3(normal->second, element + " NORMAL", "NORMAL");
            if (normals.count != positions.count)
                fail("accessor " + std::to_string(normal->second),
                     "NORMAL has " + std::to_string(normals.count) + " elements but POSITION has " +
                         std::to_string(positions.count));
        } else {
            allHaveNormals_ = false;
        }

        // Every instance of a primitive adds its vertices and triangles: the limits hold for the sum.
        if (positions.count > limits::kVertices - std::min(limits::kVertices, mesh_.positions.size()))
            fail(element + " POSITION", "the model would have more than the " + std::to_string(limits::kVertices) +
                                            " vertices a model may have (" + std::to_string(mesh_.positions.size()) + " before this primitive, " +
                                            std::to_string(positions.count) + " in it)");
        const size_t cornerCount = prim.indices >= 0 && size_t(prim.indices) < model_.accessors.size()
                                       ? model_.accessors[size_t(prim.indices)].count
                                       : positions.count;
        const size_t newTriangles = mode == TINYGLTF_MODE_TRIANGLES ? cornerCount / 3 : (cornerCount > 2 ? cornerCount - 2 : 0);
        if (newTriangles > limits::kTriangles - std::min(limits::kTriangles, mesh_.indices.size() / 3))
            fail(element, "the model would have more than the " + std::to_string(limits::kTriangles) +
                              " triangles a model may have (" + std::to_string(mesh_.indices.size() / 3) + " before this primitive, " +
                              std::to_string(newTriangles) + " in it)");

        // Corner list of this primitive, as indices into its own vertices.
        std::vector<uint32_t> corners;
        if (prim.indices >= 0) {
            const CheckedAccessor indices = checkAccessor(prim.indices, element + " indices");
            const tinygltf::Accessor& acc = model_.accessors[size_t(prim.indices)];
            if (acc.type != TINYGLTF_TYPE_SCALAR ||
                (acc.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
                 acc.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
                 acc.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT))
                fail("accessor " + std::to_string(prim.indices),
                     "indices must be unsigned byte, short or int SCALAR");
            corners.resize(indices.count);
            for (size_t i = 0; i < indices.count; ++i) {
                corners[i] = readIndex(indices, i);
                if (corners[i] >= positions.count)
                    fail(element, "index " + std::to_string(i) + " is " + std::to_string(corners[i]) +
                                      ", but POSITION has only " + std::to_string(positions.count) +
                                      " vertices");
            }
        } else {
            corners.resize(positions.count);
            for (size_t i = 0; i < positions.count; ++i)
                corners[i] = uint32_t(i);
        }

        std::vector<uint32_t> triangles;
        if (mode == TINYGLTF_MODE_TRIANGLES) {
            if (corners.size() % 3 != 0)
                fail(element, std::to_string(corners.size()) + " indices is not a multiple of 3");
            triangles = std::move(corners);
        } else {
            for (size_t i = 0; i + 2 < corners.size(); ++i) {
                if (mode == TINYGLTF_MODE_TRIANGLE_FAN)
                    triangles.insert(triangles.end(), {corners[0], corners[i + 1], corners[i + 2]});
                else if (i % 2 == 0) // strips alternate their winding
                    triangles.insert(triangles.end(), {corners[i], corners[i + 1], corners[i + 2]});
                else
                    triangles.insert(triangles.end(), {corners[i + 1], corners[i], corners[i + 2]});
            }
        }

        const glm::dmat3 linear(world);
        const glm::dmat3 normalMatrix = glm::transpose(glm::inverse(linear));
        const bool mirrored = glm::determinant(linear) < 0.0; // a mirror flips the winding back
        const uint32_t base = uint32_t(mesh_.positions.size());
        // Check the file's own values before the node transform smears one NaN over every component.
        auto finite = [](glm::vec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); };
        auto text = [](glm::vec3 v) {
            char buf[96];
            std::snprintf(buf, sizeof buf, "(%g, %g, %g)", double(v.x), double(v.y), double(v.z));
            return std::string(buf);
        };
        for (size_t i = 0; i < positions.count; ++i) {
            if (!finite(readVec3(positions, i)))
                fail(element + " POSITION", "vertex " + std::to_string(i) + " is not finite " + text(readVec3(positions, i)));
            if (normals.data && !finite(readVec3(normals, i)))
                fail(element + " NORMAL", "vertex " + std::to_string(i) + " is not finite " + text(readVec3(normals, i)));
        }
        for (size_t i = 0; i < positions.count; ++i) {
            glm::dvec4 p = world * glm::dvec4(glm::dvec3(readVec3(positions, i)), 1.0);
            mesh_.positions.push_back(glm::vec3(p));
            if (normals.data) {
                glm::dvec3 n = normalMatrix * glm::dvec3(readVec3(normals, i));
                double len = glm::length(n);
                mesh_.normals.push_back(glm::vec3(len > 0.0 ? n / len : n));
            }
        }
        for (size_t t = 0; t + 2 < triangles.size(); t += 3) {
            uint32_t a = triangles[t], b = triangles[t + 1], c = triangles[t + 2];
            if (mirrored) std::swap(b, c);
            mesh_.indices.insert(mesh_.indices.end(), {base + a, base + b, base + c});
        }
        ++trianglePrimitives_;
    }

    const tinygltf::Model& model_;
    Mesh mesh_;
    std::map<std::string, int> skipped_; // mode name -> primitives skipped
    size_t trianglePrimitives_ = 0;
    std::vector<gltf::PrimitiveRecord> primitives_;

  public:
    const std::vector<gltf::PrimitiveRecord>& primitives() const { return primitives_; }
    bool allHaveNormals_ = true;
};

uint32_t littleEndian32(const unsigned char* p) {
    return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}

// The .glb container's header and chunk headers against the file's size, before tinygltf reads
// it: tinygltf says only "Invalid glTF binary." for a cut-off file, and it copies a chunk of the
// length its header gives without checking that the file holds that much (a heap overflow found
// by fuzzing). A file that is not a binary glTF at all is left to tinygltf's own message. `json`
// is set to the JSON chunk's bytes when there is one.
Status checkGlbChunks(const std::vector<unsigned char>& bytes, const std::string& file, std::string_view& json) {
    const uint64_t size = bytes.size();
    if (size < 12 || std::memcmp(bytes.data(), "glTF", 4) != 0) return {};
    const uint64_t declared = littleEndian32(bytes.data() + 8);
    if (declared > size)
        return makeError(file + ": truncated: the .glb header says " + std::to_string(declared) + " bytes, the file has " +
                         std::to_string(size));
    // Chunks (length, type, data) follow the header and must end within the declared length.
    uint64_t at = 12;
    for (int chunk = 0; at + 8 <= declared; ++chunk) {
        const unsigned char* chunkHeader = bytes.data() + at;
        const uint64_t length = littleEndian32(chunkHeader);
        std::string type; // "JSON", "BIN"; other bytes shown as '?'
        for (int k = 4; k < 8 && chunkHeader[k] != 0; ++k)
            type += std::isprint(chunkHeader[k]) ? char(chunkHeader[k]) : '?';
        if (at + 8 + length > declared)
            return makeError(file + ": truncated: .glb chunk " + std::to_string(chunk) + " (" + (type.empty() ? "?" : type) +
                             ") of " + std::to_string(length) + " bytes at byte " + std::to_string(at + 8) +
                             " runs past the " + std::to_string(declared) + " bytes the header gives");
        if (chunk == 0 && type == "JSON") json = std::string_view(reinterpret_cast<const char*>(chunkHeader + 8), size_t(length));
        at += 8 + length;
    }
    return {};
}

// tinygltf's error text, trimmed and cut short: it quotes whole uris (a data uri can be 100 MB).
std::string shortened(const std::string& text) {
    const std::string t = trimmed(text);
    return t.size() <= 400 ? t : t.substr(0, 400) + "... (" + std::to_string(t.size()) + " bytes of messages)";
}

} // namespace

// loadGltf without its net for exceptions.
static Expected<Mesh> loadGltfFile(const std::filesystem::path& path) {
    const std::string file = path.native().size() <= 256 ? path.string() : excerpt(path.string(), 256);
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    // stat first: a folder, FIFO or device is refused before it is opened, an empty file or an
    // unknown extension before it is read.
    Expected<uint64_t> size = regularFileSize(path);
    if (!size) {
        std::error_code ec;
        if (std::filesystem::is_directory(path, ec)) return makeError(file + ": is a folder, not a glTF file");
        return size.error();
    }
    if (*size == 0) return makeError(file + ": file is empty");
    if (ext != ".glb" && ext != ".gltf")
        return makeError(file + ": unknown extension " + excerpt(path.extension().string()) + " (expected .glb or .gltf)");
    Expected<std::vector<unsigned char>> bytes = readRegularFile(path, limits::kModelFileBytes, "model file");
    if (!bytes) return bytes.error();

    std::string_view json;
    if (ext == ".glb") {
        if (Status s = checkGlbChunks(*bytes, file, json); !s) return s.error();
    } else {
        json = std::string_view(reinterpret_cast<const char*>(bytes->data()), bytes->size());
    }
    if (Status s = checkJsonNesting(json, limits::kJsonDepth); !s) return makeError(file + ": " + s.error().message);
    const std::filesystem::path folder = path.parent_path().empty() ? std::filesystem::path(".") : path.parent_path();
    Expected<gltf::ExternalFiles> external = gltf::checkExternalFiles(json, folder);
    if (!external) return makeError(file + ": " + external.error().message);

    tinygltf::Model model;
    tinygltf::TinyGLTF gltf;
    gltf.SetImageLoader(&skipImage, nullptr);
    gltf.SetFsCallbacks(gltf::fsCallbacks(*external));
    std::string err, warn;
    const bool loaded =
        ext == ".glb" ? gltf.LoadBinaryFromMemory(&model, &err, &warn, bytes->data(), unsigned(bytes->size()), folder.string())
                      : gltf.LoadASCIIFromString(&model, &err, &warn, reinterpret_cast<const char*>(bytes->data()),
                                                 unsigned(bytes->size()), folder.string());
    if (!loaded) {
        std::string problem = err.empty() ? std::string("tinygltf could not load it") : shortened(err);
        // tinygltf passes nlohmann's parse errors through: "[json.exception.parse_error.101] parse error at
        // ...".
        if (problem.rfind("[json.exception", 0) == 0 && problem.find("] ") != std::string::npos)
            problem = "not valid JSON: " + problem.substr(problem.find("] ") + 2);
        std::string message = file + ": " + problem;
        if (!trimmed(warn).empty()) message += " (warnings: " + shortened(warn) + ")";
        return makeError(message);
    }
    bytes = std::vector<unsigned char>(); // the model holds its own copy of every buffer

    Mesh mesh;
    GltfReader reader(model);
    try {
        mesh = reader.read();
    } catch (const gltf::Failure& failure) {
        return makeError(file + ": " + failure.message);
    }
    if (mesh.name.empty()) mesh.name = path.stem().string();
    Expected<Mesh> finalized = finalizeMesh(std::move(mesh));
    if (!finalized) return makeError(file + ": " + finalized.error().message);
    if (gltf::hasDeformation(model, reader.primitives())) {
        try {
            finalized->animation = gltf::readAnimation(model, reader.primitives(), *finalized);
        } catch (const gltf::Failure& failure) {
            return makeError(file + ": " + failure.message);
        }
    }
    return finalized;
}

Expected<Mesh> loadGltf(const std::filesystem::path& path) {
    try {
        return loadGltfFile(path);
    } catch (const std::bad_alloc&) {
        return makeError(excerpt(path.string(), 256) + ": out of memory while loading the model");
    } catch (const std::exception& e) { // tinygltf's JSON library, or a std:: container's length error
        return makeError(excerpt(path.string(), 256) + ": cannot be loaded: " + excerpt(e.what(), 200));
    }
}

} // namespace stepmap
