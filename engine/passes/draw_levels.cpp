#include "passes/draw_levels.h"

#include <algorithm>

#include <meshoptimizer.h>

#include "passes/draw.h"
#include "scene/surface_distance.h"

namespace stepmap::passes {

namespace {

void appendLevel(DrawLevels& out, const std::vector<uint32_t>& indices, size_t vertexCount, float medianEdge, float error) {
    const std::vector<uint32_t> ordered = drawOrder(indices, vertexCount);
    out.levels.push_back({uint32_t(out.indices.size()), uint32_t(ordered.size()), medianEdge, error});
    out.indices.insert(out.indices.end(), ordered.begin(), ordered.end());
}

// The two-sided distance between the mesh's surface and a simplified copy (`indices`, over the
// welded vertices): at the mesh's welded vertices that its triangles use (`surfaceVertices`), from
// the copy, and at the copy's centroids and edge midpoints, from the mesh (`original`); or `limit`
// once it reaches that.
float levelDistance(const Mesh& mesh, const SurfaceDistance& original, const std::vector<uint32_t>& surfaceVertices,
                    const std::vector<uint32_t>& indices, float limit) {
    const SurfaceDistance copy(mesh.weldedPositions, indices);
    std::vector<bool> kept(mesh.weldedPositions.size(), false);
    for (uint32_t v : indices) kept[v] = true;
    float worst = 0.0f;
    // Only whether a point lies farther than the worst so far matters: each query stops at the
    // first triangle within that. The copy's own vertices lie on both surfaces.
    for (uint32_t v : surfaceVertices) {
        if (kept[v]) continue;
        worst = std::max(worst, copy.distance(mesh.weldedPositions[v], limit, worst));
        if (!(worst < limit)) return limit;
    }
    for (size_t t = 0; t + 2 < indices.size(); t += 3) {
        const glm::vec3 a = mesh.weldedPositions[indices[t]], b = mesh.weldedPositions[indices[t + 1]],
                        c = mesh.weldedPositions[indices[t + 2]];
        for (glm::vec3 q : {(a + b + c) / 3.0f, (a + b) * 0.5f, (b + c) * 0.5f, (c + a) * 0.5f})
            worst = std::max(worst, original.distance(q, limit, worst));
        if (!(worst < limit)) return limit;
    }
    return worst;
}

// The render vertex of welded vertex `w` that a simplified triangle with face normal `face` should
// draw: the one whose normal is nearest the face's, so a hard edge (render vertices split by their
// normals) keeps each side's normal. The draw reads only positions, normals and the welded
// vertex's radiance, so render vertices with the same normal are interchangeable.
uint32_t renderVertexFor(const Mesh& mesh, const std::vector<uint32_t>& start, const std::vector<uint32_t>& render,
                         uint32_t w, glm::vec3 face) {
    uint32_t best = render[start[w]];
    float bestCos = -2.0f;
    for (uint32_t i = start[w]; i < start[w + 1]; ++i) {
        const float c = glm::dot(mesh.normals[render[i]], face);
        if (c > bestCos) {
            bestCos = c;
            best = render[i];
        }
    }
    return best;
}

} // namespace

DrawLevels makeDrawLevels(const Mesh& mesh, bool simplify) {
    DrawLevels out;
    if (mesh.indices.empty()) return out;
    const size_t vertexCount = mesh.positions.size();
    appendLevel(out, mesh.indices, vertexCount, 0.0f, 0.0f);
    if (!simplify) return out;
    // Simplified over the welded vertices, so render vertices split along seams (glTF's UV or
    // normal seams, a procedural mesh's wrap-around) do not look like borders or get collapsed
    // apart: meshoptimizer 0.18 flipped triangles along such seams.
    // Triangles with two corners on one welded vertex (a procedural sphere's pole rows) are left
    // out: they cover nothing, and they gave meshoptimizer edges of more than two triangles.
    std::vector<uint32_t> welded;
    welded.reserve(mesh.indices.size());
    for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
        const uint32_t a = mesh.weldIndex[mesh.indices[t]], b = mesh.weldIndex[mesh.indices[t + 1]],
                       c = mesh.weldIndex[mesh.indices[t + 2]];
        if (a != b && b != c && c != a) welded.insert(welded.end(), {a, b, c});
    }
    std::vector<uint32_t> surfaceVertices(welded); // the welded vertices those triangles use, once each
    std::sort(surfaceVertices.begin(), surfaceVertices.end());
    surfaceVertices.erase(std::unique(surfaceVertices.begin(), surfaceVertices.end()), surfaceVertices.end());
    const size_t weldedCount = mesh.weldedPositions.size();
    const float* positions = &mesh.weldedPositions[0].x;
    // meshopt_simplify's errors are relative to the mesh's extent (meshopt_simplifyScale).
    const float scale = meshopt_simplifyScale(positions, weldedCount, sizeof(glm::vec3));
    if (!(scale > 0.0f)) return out;
    // Every welded vertex's render vertices (compressed rows).
    std::vector<uint32_t> start(weldedCount + 1, 0), render(vertexCount);
    for (uint32_t v = 0; v < vertexCount; ++v) ++start[mesh.weldIndex[v] + 1];
    for (size_t w = 0; w < weldedCount; ++w) start[w + 1] += start[w];
    std::vector<uint32_t> fill(start.begin(), start.end() - 1);
    for (uint32_t v = 0; v < vertexCount; ++v) render[fill[mesh.weldIndex[v]]++] = v;
    // Each level is simplified from the one before (the cost halves with each step); its error is
    // measured against the whole mesh, so nothing adds up along the chain.
    std::vector<uint32_t> previous = welded, next(welded.size()), level;
    float previousError = 0.0f;
    const float limit = kDrawLevelMaxError * scale; // object units
    const SurfaceDistance original(mesh.weldedPositions, welded);
    while (previous.size() / 3 > kDrawLevelMinTriangles) {
        const size_t target = std::max(size_t(double(previous.size() / 3) * kDrawLevelStep), kDrawLevelMinTriangles) * 3;
        // An open mesh's borders stay where they are, so its holes keep their shape.
        const size_t count = meshopt_simplify(next.data(), previous.data(), previous.size(), positions, weldedCount,
                                              sizeof(glm::vec3), target, kDrawLevelMaxError, meshopt_SimplifyLockBorder, nullptr);
        if (count == 0 || 4 * count > 3 * previous.size()) break; // less than a quarter removed
        next.resize(count);
        // meshoptimizer's own error estimate measures how far the kept vertices lie from the planes
        // of the triangles they replace, not how far the new, larger triangles' interiors lie from
        // the surface: on a finely divided torus the interiors strayed eight times as far, on the
        // scanned meshes two to thirteen times. So the level's distance from the mesh is measured, both
        // ways.
        const float measured = levelDistance(mesh, original, surfaceVertices, next, limit);
        if (!(measured < limit)) break; // too coarse for any view worth simplifying for
        const float error = std::max(measured, previousError); // never closer than a finer level
        level.clear();
        std::vector<float> longest;
        for (size_t t = 0; t < count; t += 3) {
            const glm::vec3 a = mesh.weldedPositions[next[t]], b = mesh.weldedPositions[next[t + 1]],
                            c = mesh.weldedPositions[next[t + 2]];
            const glm::vec3 n = glm::cross(b - a, c - a);
            const float length = glm::length(n);
            if (!(length > 0.0f)) continue; // collinear corners (a flat face's): nothing to draw
            longest.push_back(std::max({glm::length(b - a), glm::length(c - b), glm::length(a - c)}));
            for (size_t k = 0; k < 3; ++k) level.push_back(renderVertexFor(mesh, start, render, next[t + k], n / length));
        }
        if (longest.empty()) break;
        std::nth_element(longest.begin(), longest.begin() + longest.size() / 2, longest.end());
        appendLevel(out, level, vertexCount, longest[longest.size() / 2], error);
        previous.swap(next);
        next.resize(previous.size());
        previousError = error;
    }
    return out;
}

size_t chooseDrawLevel(const DrawLevels& levels, const glm::mat4& model, const Bounds& bounds, glm::vec3 eye,
                       float fovYDegrees, int imageHeight) {
    if (levels.levels.size() < 2) return 0;
    const float pixel = pixelSizeAtBounds(model, bounds, eye, fovYDegrees, imageHeight);
    if (!(pixel > 0.0f)) return 0;
    const float allowed = kDrawLevelMaxPixels * pixel / maxScaleOf(model); // object units
    size_t chosen = 0;
    for (size_t k = 1; k < levels.levels.size() && levels.levels[k].error <= allowed; ++k) chosen = k;
    return chosen;
}

} // namespace stepmap::passes
