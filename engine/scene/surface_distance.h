// Distance from points to a triangle mesh's surface, for density fields defined by depth below
// the surface (density.h: ShellDensity). CPU only; used once, when a scene is loaded.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

namespace stepmap {

// A bounding volume hierarchy over a triangle list, answering "how far is the nearest point of
// any triangle, if nearer than r". Built in O(n log n); a query visits only the nodes whose boxes
// lie within the current best distance.
class SurfaceDistance {
  public:
    SurfaceDistance(std::vector<glm::vec3> positions, const std::vector<uint32_t>& indices);

    // The unsigned distance from p to the nearest triangle, or `limit` if every triangle is at
    // least `limit` away (pass +inf for the exact distance everywhere). With `enough` > 0 it
    // stops at the first triangle found within `enough` and returns that triangle's distance
    // (for a running maximum of distances, which no point nearer than it can raise).
    float distance(glm::vec3 p, float limit, float enough = 0.0f) const;

  private:
    struct Node {
        glm::vec3 lo, hi;
        uint32_t first = 0, count = 0; // leaf: triangles [first, first + count); inner: count = 0
        uint32_t left = 0, right = 0;  // inner: children
    };
    uint32_t build(uint32_t first, uint32_t count, std::vector<glm::vec3>& centres);
    std::vector<glm::vec3> positions_;
    std::vector<glm::uvec3> triangles_;
    std::vector<Node> nodes_;
};

// The distance from p to the triangle (a, b, c) (Ericson, Real-Time Collision Detection 5.1.5).
float pointTriangleDistance(glm::vec3 p, glm::vec3 a, glm::vec3 b, glm::vec3 c);

} // namespace stepmap
