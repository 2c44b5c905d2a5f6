// Triangle meshes as the engine sees them: flat arrays, ready to upload.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace stepmap {

struct MeshAnimation; // scene/animation.h

struct Bounds {
    glm::vec3 min{0.0f};
    glm::vec3 max{0.0f};
    glm::vec3 extent() const { return max - min; }
    glm::vec3 center() const { return (min + max) * 0.5f; }
};

// A renderable triangle mesh.
// - positions/normals: one entry per render vertex (glTF splits vertices along UV/normal seams).
// - indices: three per triangle, into positions.
// - weldIndex: for every render vertex, the index of its welded vertex (vertices that share a
//   position exactly are one welded vertex). Voxelization and shading work on welded vertices so
//   that seams do not show in the shading.
// - weldedPositions: one position per welded vertex.
struct Mesh {
    std::string name;
    std::vector<glm::vec3> positions;
    std::vector<glm::vec3> normals;
    std::vector<uint32_t> indices;
    std::vector<uint32_t> weldIndex;
    std::vector<glm::vec3> weldedPositions;

    // What the loader found wrong but could live with; reported as warnings and in --stats.
    uint32_t degenerateTriangles = 0; // zero-area triangles removed from `indices`
    uint32_t boundaryEdges = 0;       // welded edges used by exactly one triangle (holes)

    // glTF skins, morph targets and animations (scene/animation.h); null for a mesh that only
    // procedural deformers can move. positions/normals above hold its default pose.
    std::shared_ptr<const MeshAnimation> animation;

    size_t triangleCount() const { return indices.size() / 3; }
    size_t vertexCount() const { return positions.size(); }
    Bounds bounds() const;
};

} // namespace stepmap
