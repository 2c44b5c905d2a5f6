// Mesh checks and preparation: validation, degenerate removal, normals, welding, boundary edges.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <unordered_map>

#include "scene/animation.h"
#include "scene/mesh_io.h"

namespace stepmap {

Bounds Mesh::bounds() const {
    Bounds b;
    if (positions.empty()) return b;
    b.min = b.max = positions[0];
    for (const glm::vec3& p : positions) {
        b.min = glm::min(b.min, p);
        b.max = glm::max(b.max, p);
    }
    return b;
}

namespace {

bool isFinite(glm::vec3 v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

std::string str(glm::vec3 v) {
    return "(" + std::to_string(v.x) + ", " + std::to_string(v.y) + ", " + std::to_string(v.z) + ")";
}

// Exact position as a hashable key. -0 and +0 are the same position, so the sign of zero is
// dropped (adding +0.0f turns -0.0f into +0.0f and leaves everything else alone).
struct PositionKey {
    uint32_t bits[3];
    explicit PositionKey(glm::vec3 p) {
        for (int a = 0; a < 3; ++a) {
            float f = p[a] + 0.0f;
            std::memcpy(&bits[a], &f, sizeof f);
        }
    }
    bool operator==(const PositionKey& o) const {
        return bits[0] == o.bits[0] && bits[1] == o.bits[1] && bits[2] == o.bits[2];
    }
};

struct PositionKeyHash {
    size_t operator()(const PositionKey& k) const {
        uint64_t h = 1469598103934665603ull;
        for (uint32_t b : k.bits)
            h = (h ^ b) * 1099511628211ull;
        return size_t(h ^ (h >> 29));
    }
};

} // namespace

Expected<Mesh> finalizeMesh(Mesh mesh) {
    const std::string what = mesh.name.empty() ? std::string("mesh") : "mesh \"" + mesh.name + "\"";
    const size_t vertexCount = mesh.positions.size();
    if (vertexCount == 0) return makeError(what + ": no vertices");
    if (vertexCount > size_t(UINT32_MAX)) return makeError(what + ": too many vertices");

    for (size_t i = 0; i < vertexCount; ++i)
        if (!isFinite(mesh.positions[i]))
            return makeError(what + ": vertex " + std::to_string(i) + ": position is not finite " +
                             str(mesh.positions[i]));
    const bool haveNormals = mesh.normals.size() == vertexCount;
    if (haveNormals)
        for (size_t i = 0; i < vertexCount; ++i)
            if (!isFinite(mesh.normals[i]))
                return makeError(what + ": vertex " + std::to_string(i) + ": normal is not finite " +
                                 str(mesh.normals[i]));

    if (mesh.indices.size() % 3 != 0)
        return makeError(what + ": index count " + std::to_string(mesh.indices.size()) +
                         " is not a multiple of 3");
    if (mesh.indices.empty()) return makeError(what + ": no triangles");
    for (size_t i = 0; i < mesh.indices.size(); ++i)
        if (mesh.indices[i] >= vertexCount)
            return makeError(what + ": index " + std::to_string(i) + " (triangle " + std::to_string(i / 3) +
                             ") is " + std::to_string(mesh.indices[i]) + ", but there are only " +
                             std::to_string(vertexCount) + " vertices");

    const Bounds b = mesh.bounds();
    const glm::vec3 e = b.extent();
    if (std::fmax(e.x, std::fmax(e.y, e.z)) <= 0.0f)
        return makeError(what + ": all vertices are at one point " + str(b.min));

    // Drop zero-area triangles: repeated indices, or a cross product that is exactly zero.
    const size_t triangleCountIn = mesh.indices.size() / 3;
    size_t kept = 0;
    for (size_t t = 0; t < triangleCountIn; ++t) {
        uint32_t i0 = mesh.indices[3 * t], i1 = mesh.indices[3 * t + 1], i2 = mesh.indices[3 * t + 2];
        glm::vec3 a = mesh.positions[i0], bb = mesh.positions[i1], c = mesh.positions[i2];
        glm::vec3 n = glm::cross(bb - a, c - a);
        if (i0 == i1 || i1 == i2 || i0 == i2 || (n.x == 0.0f && n.y == 0.0f && n.z == 0.0f)) continue;
        mesh.indices[3 * kept] = i0;
        mesh.indices[3 * kept + 1] = i1;
        mesh.indices[3 * kept + 2] = i2;
        ++kept;
    }
    mesh.degenerateTriangles = uint32_t(triangleCountIn - kept);
    mesh.indices.resize(3 * kept);
    if (kept == 0)
        return makeError(what + ": no triangles (all " + std::to_string(triangleCountIn) +
                         " have zero area)");

    // Weld by exact position: one hash-map lookup per vertex.
    mesh.weldIndex.assign(vertexCount, 0);
    mesh.weldedPositions.clear();
    {
        std::unordered_map<PositionKey, uint32_t, PositionKeyHash> welded;
        welded.reserve(vertexCount);
        for (size_t i = 0; i < vertexCount; ++i) {
            auto [it, inserted] =
                welded.try_emplace(PositionKey(mesh.positions[i]), uint32_t(mesh.weldedPositions.size()));
            if (inserted) mesh.weldedPositions.push_back(mesh.positions[i]);
            mesh.weldIndex[i] = it->second;
        }
    }

    // Missing normals: area-weighted (unnormalised cross products summed) on the welded vertices,
    // so that the split vertices along a UV seam get the same normal.
    if (!haveNormals) {
        std::vector<glm::vec3> weldedNormals(mesh.weldedPositions.size(), glm::vec3(0.0f));
        for (size_t t = 0; t < kept; ++t) {
            uint32_t i0 = mesh.indices[3 * t], i1 = mesh.indices[3 * t + 1], i2 = mesh.indices[3 * t + 2];
            glm::vec3 n =
                glm::cross(mesh.positions[i1] - mesh.positions[i0], mesh.positions[i2] - mesh.positions[i0]);
            weldedNormals[mesh.weldIndex[i0]] += n;
            weldedNormals[mesh.weldIndex[i1]] += n;
            weldedNormals[mesh.weldIndex[i2]] += n;
        }
        mesh.normals.resize(vertexCount);
        for (size_t i = 0; i < vertexCount; ++i) {
            glm::vec3 n = weldedNormals[mesh.weldIndex[i]];
            float len = glm::length(n);
            // A vertex used by no triangle (or by faces that cancel) gets an arbitrary unit normal.
            mesh.normals[i] = (len > 0.0f && std::isfinite(len)) ? n / len : glm::vec3(0.0f, 0.0f, 1.0f);
        }
    }

    // Boundary edges: welded edges used by exactly one triangle.
    {
        std::unordered_map<uint64_t, uint32_t> edgeUse;
        edgeUse.reserve(kept * 2);
        for (size_t t = 0; t < kept; ++t)
            for (int k = 0; k < 3; ++k) {
                uint64_t a = mesh.weldIndex[mesh.indices[3 * t + k]];
                uint64_t c = mesh.weldIndex[mesh.indices[3 * t + (k + 1) % 3]];
                if (a > c) std::swap(a, c);
                ++edgeUse[(a << 32) | c];
            }
        uint32_t boundary = 0;
        for (const auto& [edge, uses] : edgeUse)
            if (uses == 1) ++boundary;
        mesh.boundaryEdges = boundary;
    }
    return mesh;
}

void normaliseMesh(Mesh& mesh) {
    const Bounds b = mesh.bounds();
    const glm::vec3 e = b.extent();
    const float longest = std::fmax(e.x, std::fmax(e.y, e.z));
    if (!(longest > 0.0f) || !std::isfinite(longest)) return;
    const glm::vec3 centre = b.center();
    const float scale = 1.0f / longest;
    for (glm::vec3& p : mesh.positions)
        p = (p - centre) * scale;
    // Same arithmetic on the welded copy keeps it bit-identical to the render positions.
    for (glm::vec3& p : mesh.weldedPositions)
        p = (p - centre) * scale;
    // A deforming mesh is normalised after its deformation: the same map, last.
    if (mesh.animation) {
        auto animation = std::make_shared<MeshAnimation>(*mesh.animation);
        glm::mat4 normalise(scale);
        normalise[3] = glm::vec4(-centre * scale, 1.0f);
        animation->post = normalise * animation->post;
        mesh.animation = std::move(animation);
    }
}

} // namespace stepmap
