// Point-to-mesh distance with a median-split BVH (surface_distance.h).
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "scene/surface_distance.h"

namespace stepmap {

float pointTriangleDistance(glm::vec3 p, glm::vec3 a, glm::vec3 b, glm::vec3 c) {
    // The closest point by Voronoi regions of the triangle's vertices, edges and face.
    const glm::vec3 ab = b - a, ac = c - a, ap = p - a;
    const glm::vec3 n = glm::cross(ab, ac);
    if (!(glm::dot(n, n) > 0.0f)) { // a degenerate triangle: its three edges
        auto segment = [&](glm::vec3 s, glm::vec3 e) {
            const glm::vec3 d = e - s;
            const float len2 = glm::dot(d, d);
            const float t = len2 > 0.0f ? std::clamp(glm::dot(p - s, d) / len2, 0.0f, 1.0f) : 0.0f;
            return glm::length(p - (s + d * t));
        };
        return std::min({segment(a, b), segment(b, c), segment(c, a)});
    }
    const float d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
    if (d1 <= 0.0f && d2 <= 0.0f) return glm::length(ap);
    const glm::vec3 bp = p - b;
    const float d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
    if (d3 >= 0.0f && d4 <= d3) return glm::length(bp);
    const float vc = d1 * d4 - d3 * d2;
    if (vc <= 0.0f && d1 >= 0.0f && d3 <= 0.0f) return glm::length(p - (a + ab * (d1 / (d1 - d3))));
    const glm::vec3 cp = p - c;
    const float d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
    if (d6 >= 0.0f && d5 <= d6) return glm::length(cp);
    const float vb = d5 * d2 - d1 * d6;
    if (vb <= 0.0f && d2 >= 0.0f && d6 <= 0.0f) return glm::length(p - (a + ac * (d2 / (d2 - d6))));
    const float va = d3 * d6 - d5 * d4;
    if (va <= 0.0f && (d4 - d3) >= 0.0f && (d5 - d6) >= 0.0f)
        return glm::length(p - (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)))));
    const float denom = va + vb + vc;
    if (!(denom > 0.0f))
        return std::min({glm::length(ap), glm::length(bp), glm::length(cp)}); // rounding on a sliver
    const float v = vb / denom, w = vc / denom;
    return glm::length(p - (a + ab * v + ac * w));
}

SurfaceDistance::SurfaceDistance(std::vector<glm::vec3> positions, const std::vector<uint32_t>& indices)
    : positions_(std::move(positions)) {
    triangles_.reserve(indices.size() / 3);
    for (size_t i = 0; i + 2 < indices.size(); i += 3)
        triangles_.push_back({indices[i], indices[i + 1], indices[i + 2]});
    if (triangles_.empty()) return;
    std::vector<glm::vec3> centres(triangles_.size());
    for (size_t t = 0; t < triangles_.size(); ++t)
        centres[t] =
            (positions_[triangles_[t].x] + positions_[triangles_[t].y] + positions_[triangles_[t].z]) / 3.0f;
    nodes_.reserve(2 * triangles_.size() / 4 + 1);
    build(0, uint32_t(triangles_.size()), centres);
}

uint32_t SurfaceDistance::build(uint32_t first, uint32_t count, std::vector<glm::vec3>& centres) {
    const uint32_t index = uint32_t(nodes_.size());
    nodes_.push_back({});
    Node node;
    node.lo = glm::vec3(std::numeric_limits<float>::infinity());
    node.hi = -node.lo;
    glm::vec3 clo = node.lo, chi = node.hi;
    for (uint32_t t = first; t < first + count; ++t) {
        for (int k = 0; k < 3; ++k) {
            const glm::vec3 v = positions_[triangles_[t][k]];
            node.lo = glm::min(node.lo, v);
            node.hi = glm::max(node.hi, v);
        }
        clo = glm::min(clo, centres[t]);
        chi = glm::max(chi, centres[t]);
    }
    if (count <= 4) {
        node.first = first;
        node.count = count;
        nodes_[index] = node;
        return index;
    }
    const glm::vec3 e = chi - clo;
    const int axis = e.x >= e.y && e.x >= e.z ? 0 : (e.y >= e.z ? 1 : 2);
    // Sort this range's triangles (and their centres) by the centre on the widest axis, split at the median.
    std::vector<uint32_t> order(count);
    std::iota(order.begin(), order.end(), first);
    const uint32_t half = count / 2;
    std::nth_element(order.begin(), order.begin() + half, order.end(),
                     [&](uint32_t a, uint32_t b) { return centres[a][axis] < centres[b][axis]; });
    std::vector<glm::uvec3> tris(count);
    std::vector<glm::vec3> cs(count);
    for (uint32_t i = 0; i < count; ++i) {
        tris[i] = triangles_[order[i]];
        cs[i] = centres[order[i]];
    }
    std::copy(tris.begin(), tris.end(), triangles_.begin() + first);
    std::copy(cs.begin(), cs.end(), centres.begin() + first);
    node.left = build(first, half, centres);
    node.right = build(first + half, count - half, centres);
    nodes_[index] = node;
    return index;
}

float SurfaceDistance::distance(glm::vec3 p, float limit, float enough) const {
    float best = limit;
    if (nodes_.empty()) return best;
    auto boxDistance = [&](const Node& n) {
        return glm::length(glm::max(glm::max(n.lo - p, p - n.hi), glm::vec3(0.0f)));
    };
    uint32_t stack[64];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
        const Node& n = nodes_[stack[--top]];
        if (boxDistance(n) >= best) continue;
        if (n.count > 0) {
            for (uint32_t t = n.first; t < n.first + n.count; ++t) {
                const glm::uvec3 tri = triangles_[t];
                best = std::min(
                    best, pointTriangleDistance(p, positions_[tri.x], positions_[tri.y], positions_[tri.z]));
                if (best <= enough) return best;
            }
            continue;
        }
        // The nearer child last, so it is visited first.
        const float dl = boxDistance(nodes_[n.left]), dr = boxDistance(nodes_[n.right]);
        if (top + 2 > 64) continue; // cannot happen: a median split is at most log2(n) + 1 deep
        if (dl < dr) {
            stack[top++] = n.right;
            stack[top++] = n.left;
        } else {
            stack[top++] = n.left;
            stack[top++] = n.right;
        }
    }
    return best;
}

} // namespace stepmap
