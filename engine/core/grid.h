// The voxel grid: one voxel = one step-map cell (the paper's Section 4, step 1).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include <glm/glm.hpp>

#include "core/mesh.h"

namespace stepmap {

// An axis-aligned grid fitted to an object.
// Voxel (x, y, z) covers [origin + (x,y,z) * voxelSize, origin + (x+1,y+1,z+1) * voxelSize); its
// centre is origin + (ijk + 0.5) * voxelSize. Linear index: x + dims.x * (y + dims.y * z).
struct GridSpec {
    glm::ivec3 dims{0};
    glm::vec3 origin{0.0f};
    float voxelSize = 0.0f;

    size_t voxelCount() const { return size_t(dims.x) * size_t(dims.y) * size_t(dims.z); }
    size_t index(int x, int y, int z) const { return size_t(x) + size_t(dims.x) * (size_t(y) + size_t(dims.y) * size_t(z)); }
    bool contains(int x, int y, int z) const {
        return x >= 0 && y >= 0 && z >= 0 && x < dims.x && y < dims.y && z < dims.z;
    }
    // Same float operations as shaders/shared/grid.h: (i + 0.5) * h + origin.
    glm::vec3 center(int x, int y, int z) const {
        return origin + (glm::vec3(float(x), float(y), float(z)) + 0.5f) * voxelSize;
    }
};

// Fit a grid to `b`: N voxels span the longest side of the bounds, the other axes get as many
// voxels as their extent needs (rounded up), and every axis gets one voxel of empty padding on
// each side. So the longest axis has N + 2 voxels. The object is centred in the grid.
// Requires N >= 2 and a bounds with a positive longest side (callers validate).
inline GridSpec fitGrid(const Bounds& b, int N) {
    GridSpec g;
    glm::vec3 e = b.extent();
    float longest = std::fmax(e.x, std::fmax(e.y, e.z));
    g.voxelSize = longest / float(N);
    for (int a = 0; a < 3; ++a) {
        // The 1e-4 keeps an extent of exactly k voxels from rounding up to k + 1.
        int n = int(std::ceil(e[a] / g.voxelSize - 1e-4f));
        if (n < 1) n = 1;
        g.dims[a] = n + 2;
    }
    int longestAxis = (e.x >= e.y && e.x >= e.z) ? 0 : (e.y >= e.z ? 1 : 2);
    g.dims[longestAxis] = N + 2;
    g.origin = b.center() - glm::vec3(g.dims) * (0.5f * g.voxelSize);
    return g;
}

} // namespace stepmap
