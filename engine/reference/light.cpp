// Light initialisation, eq. (1)-(2) (reference.h: light).
#include <algorithm>
#include <cmath>

#include "geometry.h"
#include "light_shared.h"
#include "reference/index_math.h"
#include "reference/reference.h"

namespace stepmap::reference {

using detail::clampedFloor;
using detail::kInfinity;

shader::LightList singleDirectionalLight(glm::vec3 lightDir) {
    shader::LightList list{};
    list.count = glm::ivec4(1, 0, 0, 0);
    list.lights[0].place = glm::vec4(lightDir, float(STEPMAP_LIGHT_DIRECTIONAL));
    list.lights[0].weights = glm::vec4(1.0f, 0.0f, 0.0f, 0.0f);
    return list;
}

void light(const std::vector<glm::vec3>& positions, const std::vector<uint32_t>& indices, glm::vec3 lightDir,
           float transmittance, VoxelGrid& grid) {
    light(positions, indices, singleDirectionalLight(lightDir), transmittance, grid);
}

void light(const std::vector<glm::vec3>& positions, const std::vector<uint32_t>& indices, const shader::LightList& lights,
           float transmittance, VoxelGrid& grid) {
    const GridSpec& spec = grid.spec;
    const size_t count = spec.voxelCount();
    grid.lambertSum.assign(count, 0.0);
    grid.areaSum.assign(count, 0.0);
    grid.a.assign(count, kInfinity);

    const float h = spec.voxelSize;
    const glm::vec3 halfSize(h); // the voxel's box grown to twice its edge
    for (size_t t = 0; t + 2 < indices.size(); t += 3) {
        glm::vec3 a = positions[indices[t]], b = positions[indices[t + 1]], c = positions[indices[t + 2]];
        // n and the lights' weighted -L.n are computed in float exactly as the shaders do (a float
        // dot product cancels where L is nearly perpendicular to n, so it must round the same on
        // both sides); the per-triangle terms are then summed in double, the exact value the GPU's
        // sums approximate.
        glm::vec3 n = shader::crossPrecise(b - a, c - a);
        double nx = n.x, ny = n.y, nz = n.z;
        float weighted = 0.0f;
        for (int l = 0; l < lights.count.x; ++l) weighted += shader::litFacing(lights.lights[l], a, b, c, n);
        double lambert = double(weighted) / 2.0;
        double area = std::sqrt(nx * nx + ny * ny + nz * nz) / 2.0;

        // Voxels whose grown box can touch the triangle's bounding box, plus one voxel of slack;
        // the triangle's slabs (geometry.h) alone decide.
        glm::vec3 lo = glm::min(a, glm::min(b, c)) - spec.origin;
        glm::vec3 hi = glm::max(a, glm::max(b, c)) - spec.origin;
        glm::ivec3 first(0), last(0);
        for (int axis = 0; axis < 3; ++axis) {
            first[axis] = clampedFloor(lo[axis] / h - 2.0f, 0, spec.dims[axis] - 1);
            last[axis] = clampedFloor(hi[axis] / h + 2.0f, 0, spec.dims[axis] - 1);
        }
        const shader::TriangleSlabs slabs = shader::setupTriangleSlabs(a, b, c, halfSize);
        for (int z = first.z; z <= last.z; ++z)
            for (int y = first.y; y <= last.y; ++y)
                for (int x = first.x; x <= last.x; ++x) {
                    size_t v = spec.index(x, y, z);
                    if (!grid.surface[v]) continue;
                    if (!shader::slabsContain(slabs, spec.center(x, y, z))) continue;
                    grid.lambertSum[v] += lambert;
                    grid.areaSum[v] += area;
                }
    }

    // eq. (2) then eq. (1), in double; only the result is rounded to float.
    for (size_t v = 0; v < count; ++v) {
        if (!(grid.areaSum[v] > 0.0)) continue;
        double e = grid.lambertSum[v] / grid.areaSum[v];
        double entering = e * double(transmittance);
        if (entering > 0.0) grid.a[v] = float(-std::log(entering));
    }
}

} // namespace stepmap::reference
