// Procedural meshes: closed, outward-facing, counter-clockwise (cross(b - a, c - a) points out).
// Each shares its vertices (no seams) except the box, whose faces have their own flat normals;
// every mesh goes through finalizeMesh, so weldIndex and weldedPositions are filled.
#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>

#include "scene/mesh_io.h"

namespace stepmap {

namespace {

Mesh finalized(Mesh mesh) {
    Expected<Mesh> checked = finalizeMesh(mesh);
    // Only non-positive sizes can fail here; callers are documented to pass positive sizes.
    assert(checked.ok());
    return checked.ok() ? std::move(checked).value() : mesh;
}

// Two triangles for the quad a-b-c-d, given counter-clockwise as seen from outside.
void addQuad(std::vector<uint32_t>& indices, uint32_t a, uint32_t b, uint32_t c, uint32_t d) {
    indices.insert(indices.end(), {a, b, c, a, c, d});
}

// A box with every face split into a grid of roughly `spacing`-sized cells, so per-vertex
// shading has vertices to interpolate between. Each face has its own vertices (flat normals);
// the edge vertices of neighbouring faces have bit-identical positions and weld together.
Mesh makeSubdividedBox(glm::vec3 half, float spacing, std::string name) {
    glm::ivec3 cells(1);
    std::vector<float> coords[3]; // coords[a][i]: the i-th grid coordinate along axis a
    for (int a = 0; a < 3; ++a) {
        cells[a] = std::max(1, int(std::ceil(2.0f * half[a] / spacing - 1e-3f)));
        coords[a].resize(size_t(cells[a]) + 1);
        for (int i = 0; i <= cells[a]; ++i)
            coords[a][size_t(i)] = i == 0          ? -half[a]
                                   : i == cells[a] ? half[a]
                                                   : -half[a] + 2.0f * half[a] * float(i) / float(cells[a]);
    }
    Mesh mesh;
    mesh.name = std::move(name);
    for (int axis = 0; axis < 3; ++axis)
        for (int sign : {1, -1}) {
            // (u, v) chosen so that cross(u, v) is the outward normal.
            int u = (axis + 1) % 3, v = (axis + 2) % 3;
            if (sign < 0) std::swap(u, v);
            glm::vec3 normal(0.0f);
            normal[axis] = float(sign);
            const float fixed = sign > 0 ? coords[axis].back() : coords[axis].front();
            const uint32_t base = uint32_t(mesh.positions.size());
            const uint32_t rowLength = uint32_t(cells[u]) + 1;
            for (int j = 0; j <= cells[v]; ++j)
                for (int i = 0; i <= cells[u]; ++i) {
                    glm::vec3 p(0.0f);
                    p[axis] = fixed;
                    p[u] = coords[u][size_t(i)];
                    p[v] = coords[v][size_t(j)];
                    mesh.positions.push_back(p);
                    mesh.normals.push_back(normal);
                }
            for (uint32_t j = 0; j < uint32_t(cells[v]); ++j)
                for (uint32_t i = 0; i < uint32_t(cells[u]); ++i) {
                    uint32_t a = base + j * rowLength + i;
                    addQuad(mesh.indices, a, a + 1, a + 1 + rowLength, a + rowLength);
                }
        }
    return finalized(std::move(mesh));
}

} // namespace

Mesh makeSphere(float radius, int segments, int rings) {
    segments = std::max(segments, 3);
    rings = std::max(rings, 2);
    const float pi = std::numbers::pi_v<float>;
    Mesh mesh;
    mesh.name = "sphere";
    // Vertex 0 is the top pole (+y), then rings 1 .. rings-1 of `segments` vertices, then the
    // bottom pole. Longitude wraps by index, so there is no seam.
    mesh.positions.push_back({0.0f, radius, 0.0f});
    mesh.normals.push_back({0.0f, 1.0f, 0.0f});
    for (int k = 1; k < rings; ++k) {
        float theta = pi * float(k) / float(rings);
        for (int j = 0; j < segments; ++j) {
            float phi = 2.0f * pi * float(j) / float(segments);
            glm::vec3 n(std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi));
            mesh.positions.push_back(radius * n);
            mesh.normals.push_back(n);
        }
    }
    const uint32_t bottom = uint32_t(mesh.positions.size());
    mesh.positions.push_back({0.0f, -radius, 0.0f});
    mesh.normals.push_back({0.0f, -1.0f, 0.0f});

    auto ringVertex = [&](int k, int j) { return uint32_t(1 + (k - 1) * segments + j % segments); };
    // cross(dP/dphi, dP/dtheta) points outward, so longitude first, then colatitude, is
    // counter-clockwise seen from outside; the caps are the same quads with one side collapsed.
    for (int j = 0; j < segments; ++j) {
        mesh.indices.insert(mesh.indices.end(), {0u, ringVertex(1, j + 1), ringVertex(1, j)});
        for (int k = 1; k + 1 < rings; ++k)
            addQuad(mesh.indices, ringVertex(k, j), ringVertex(k, j + 1), ringVertex(k + 1, j + 1),
                    ringVertex(k + 1, j));
        mesh.indices.insert(mesh.indices.end(),
                            {ringVertex(rings - 1, j), ringVertex(rings - 1, j + 1), bottom});
    }
    return finalized(std::move(mesh));
}

Mesh makeHoledSphere(float radius, float holeDegrees) {
    Mesh sphere = makeSphere(radius);
    Mesh mesh;
    mesh.name = "holed sphere";
    mesh.positions = sphere.positions; // all kept, so the bounds are the closed sphere's
    mesh.normals = sphere.normals;
    const float cosHole = std::cos(holeDegrees * std::numbers::pi_v<float> / 180.0f);
    const glm::vec3 holes[3] = {{1.0f, 0.0f, 0.0f}, {0.0f, -1.0f, 0.0f}, {0.0f, 0.0f, 1.0f}};
    for (size_t t = 0; t < sphere.indices.size(); t += 3) {
        glm::vec3 centroid = (sphere.positions[sphere.indices[t]] + sphere.positions[sphere.indices[t + 1]] +
                              sphere.positions[sphere.indices[t + 2]]) / 3.0f;
        glm::vec3 d = glm::normalize(centroid);
        bool inHole = false;
        for (const glm::vec3& h : holes) inHole |= glm::dot(d, h) > cosHole;
        if (!inHole) mesh.indices.insert(mesh.indices.end(), sphere.indices.begin() + t, sphere.indices.begin() + t + 3);
    }
    return finalized(mesh);
}

Mesh makeTorus(float majorRadius, float minorRadius, int segments, int sides) {
    segments = std::max(segments, 3);
    sides = std::max(sides, 3);
    const float pi = std::numbers::pi_v<float>;
    Mesh mesh;
    mesh.name = "torus";
    // The ring lies in the xy plane around the z axis, so a camera on +z sees it face-on.
    for (int i = 0; i < segments; ++i) {
        float u = 2.0f * pi * float(i) / float(segments);
        for (int j = 0; j < sides; ++j) {
            float v = 2.0f * pi * float(j) / float(sides);
            glm::vec3 n(std::cos(v) * std::cos(u), std::cos(v) * std::sin(u), std::sin(v));
            glm::vec3 centre(majorRadius * std::cos(u), majorRadius * std::sin(u), 0.0f);
            mesh.positions.push_back(centre + minorRadius * n);
            mesh.normals.push_back(n);
        }
    }
    auto vertex = [&](int i, int j) { return uint32_t((i % segments) * sides + j % sides); };
    // cross(dP/du, dP/dv) is the outward normal, so (u, v) order is counter-clockwise from outside.
    for (int i = 0; i < segments; ++i)
        for (int j = 0; j < sides; ++j)
            addQuad(mesh.indices, vertex(i, j), vertex(i + 1, j), vertex(i + 1, j + 1), vertex(i, j + 1));
    return finalized(std::move(mesh));
}

Mesh makeBox(glm::vec3 halfExtent) {
    const float longest = 2.0f * std::fmax(halfExtent.x, std::fmax(halfExtent.y, halfExtent.z));
    return makeSubdividedBox(halfExtent, longest / 8.0f, "box");
}

Mesh makePlate(float width, float height, float thickness) {
    const float longest = std::fmax(width, std::fmax(height, thickness));
    return makeSubdividedBox(0.5f * glm::vec3(width, height, thickness), longest / 16.0f, "plate");
}

} // namespace stepmap
