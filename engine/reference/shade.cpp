// Per-vertex shading by the normalised metaball kernel of eq. (6) (reference.h: shade).
#include <cmath>

#include "reference/index_math.h"
#include "reference/reference.h"

namespace stepmap::reference {
namespace {

// The voxel containing x: floor((x - origin) * (1 / voxelSize)) in float, clamped into the grid.
glm::ivec3 containingVoxel(const GridSpec& spec, glm::vec3 x) {
    const float invVoxelSize = 1.0f / spec.voxelSize;
    glm::vec3 scaled = (x - spec.origin) * invVoxelSize;
    glm::ivec3 ijk(0);
    for (int axis = 0; axis < 3; ++axis)
        ijk[axis] = detail::clampedFloor(scaled[axis], 0, spec.dims[axis] - 1);
    return ijk;
}

// Accumulate the kernel-weighted radiance of the surface voxels within `radius` voxels of ijk
// (a (2 radius + 1)^3 block). All in float, summed in the order dz, dy, dx (z outermost), each
// from -radius to +radius, as the shade shader does. Returns the kernel sum (0: no surface voxel).
float gather(const VoxelGrid& grid, glm::vec3 x, glm::ivec3 ijk, int radius, float* weighted) {
    const GridSpec& spec = grid.spec;
    const size_t count = spec.voxelCount();
    // k = exp(-2 r / (sqrt(3) h)) = exp(-(r * kernelRate)).
    const float kernelRate = 2.0f / (1.73205081f * spec.voxelSize);
    float kernelSum = 0.0f;
    for (int c = 0; c < grid.channels; ++c)
        weighted[c] = 0.0f;
    for (int dz = -radius; dz <= radius; ++dz)
        for (int dy = -radius; dy <= radius; ++dy)
            for (int dx = -radius; dx <= radius; ++dx) {
                glm::ivec3 u = ijk + glm::ivec3(dx, dy, dz);
                if (!spec.contains(u.x, u.y, u.z)) continue;
                size_t v = spec.index(u.x, u.y, u.z);
                if (!grid.surface[v]) continue;
                glm::vec3 d = spec.center(u.x, u.y, u.z) - x;
                float r = std::sqrt((d.x * d.x + d.y * d.y) + d.z * d.z);
                float k = std::exp(-(r * kernelRate));
                kernelSum += k;
                for (int c = 0; c < grid.channels; ++c)
                    weighted[c] += grid.radiance[size_t(c) * count + v] * k;
            }
    return kernelSum;
}

} // namespace

std::vector<float> shade(const std::vector<glm::vec3>& vertices, const VoxelGrid& grid, uint32_t* unshaded,
                         std::vector<uint8_t>* shadedMask) {
    const int channels = grid.channels;
    std::vector<float> result(vertices.size() * size_t(channels), 0.0f);
    if (shadedMask) shadedMask->assign(vertices.size(), 0);
    uint32_t missing = 0;
    std::vector<float> weighted(size_t(channels), 0.0f);
    for (size_t i = 0; i < vertices.size(); ++i) {
        glm::ivec3 ijk = containingVoxel(grid.spec, vertices[i]);
        float kernelSum = gather(grid, vertices[i], ijk, 1, weighted.data());
        if (kernelSum == 0.0f) kernelSum = gather(grid, vertices[i], ijk, 2, weighted.data());
        if (kernelSum == 0.0f) {
            // No surface voxel nearby (or, for a vertex far outside the grid, every kernel underflowed).
            ++missing;
            continue;
        }
        for (int c = 0; c < channels; ++c)
            result[i * size_t(channels) + size_t(c)] = weighted[c] / kernelSum;
        if (shadedMask) (*shadedMask)[i] = 1;
    }
    if (unshaded) *unshaded = missing;
    return result;
}

} // namespace stepmap::reference
