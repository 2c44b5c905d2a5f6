// Solid voxelization by ray parity along +z (reference.h: voxelize).
#include "geometry.h"
#include "reference/index_math.h"
#include "reference/reference.h"

namespace stepmap::reference {
namespace {

using detail::clampedFloor;
using detail::kInfinity;

// Flip the parity of every voxel in column (i, j) whose centre lies above the crossing of the
// column with triangle (a, b, c), if the column crosses it at all.
void addColumnCrossing(glm::vec3 a, glm::vec3 b, glm::vec3 c, int i, int j, const GridSpec& spec,
                       std::vector<uint8_t>& parity) {
    glm::vec3 base = spec.center(i, j, 0);
    float num = 0.0f, den = 0.0f;
    if (!shader::columnCrossing(a, b, c, glm::vec2(base.x, base.y), num, den)) return;
    for (int k = 0; k < spec.dims.z; ++k) {
        if (shader::crossingBelow(num, den, spec.center(i, j, k).z)) parity[spec.index(i, j, k)] ^= 1u;
    }
}

bool isSolid(const GridSpec& spec, const std::vector<uint8_t>& solid, int x, int y, int z) {
    return spec.contains(x, y, z) && solid[spec.index(x, y, z)] != 0;
}

} // namespace

VoxelGrid voxelize(const std::vector<glm::vec3>& positions, const std::vector<uint32_t>& indices,
                   const GridSpec& spec) {
    VoxelGrid grid;
    grid.spec = spec;
    const size_t count = spec.voxelCount();
    grid.solid.assign(count, 0);
    grid.surface.assign(count, 0);

    // Parity: every triangle flips the voxels above its crossing with each column. The loop over
    // the triangle's xy bounding box (grown by one column against rounding) is only a filter:
    // whether a column crosses is decided by columnCrossing alone, exactly as on the GPU.
    const float h = spec.voxelSize;
    for (size_t t = 0; t + 2 < indices.size(); t += 3) {
        glm::vec3 a = positions[indices[t]], b = positions[indices[t + 1]], c = positions[indices[t + 2]];
        glm::vec3 lo = glm::min(a, glm::min(b, c)) - spec.origin;
        glm::vec3 hi = glm::max(a, glm::max(b, c)) - spec.origin;
        int i0 = clampedFloor(lo.x / h - 1.0f, 0, spec.dims.x - 1);
        int i1 = clampedFloor(hi.x / h + 1.0f, 0, spec.dims.x - 1);
        int j0 = clampedFloor(lo.y / h - 1.0f, 0, spec.dims.y - 1);
        int j1 = clampedFloor(hi.y / h + 1.0f, 0, spec.dims.y - 1);
        for (int j = j0; j <= j1; ++j)
            for (int i = i0; i <= i1; ++i)
                addColumnCrossing(a, b, c, i, j, spec, grid.solid);
    }

    // Surface: solid with at least one of the 6 face neighbours not solid.
    for (int z = 0; z < spec.dims.z; ++z)
        for (int y = 0; y < spec.dims.y; ++y)
            for (int x = 0; x < spec.dims.x; ++x) {
                if (!grid.solid[spec.index(x, y, z)]) continue;
                bool enclosed =
                    isSolid(spec, grid.solid, x - 1, y, z) && isSolid(spec, grid.solid, x + 1, y, z) &&
                    isSolid(spec, grid.solid, x, y - 1, z) && isSolid(spec, grid.solid, x, y + 1, z) &&
                    isSolid(spec, grid.solid, x, y, z - 1) && isSolid(spec, grid.solid, x, y, z + 1);
                grid.surface[spec.index(x, y, z)] = enclosed ? 0 : 1;
            }

    const size_t channelValues = size_t(grid.channels) * count;
    grid.lambertSum.assign(count, 0.0);
    grid.areaSum.assign(count, 0.0);
    grid.a.assign(count, kInfinity);
    grid.cost.assign(channelValues, 0.0f);
    grid.w.assign(channelValues, kInfinity);
    grid.radiance.assign(channelValues, 0.0f);
    return grid;
}

} // namespace stepmap::reference
