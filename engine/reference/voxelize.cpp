// Solid voxelization by ray parity along +z (reference.h: voxelize).
#include "geometry.h"
#include "reference/index_math.h"
#include "reference/reference.h"

namespace stepmap::reference {
namespace {

using detail::clampedFloor;
using detail::kInfinity;

// Coordinates with the ray axis last, as the voxelize_columns shader permutes them: rays along x
// see (y, z, x), along y (z, x, y), along z (x, y, z).
glm::vec3 alongAxis(glm::vec3 p, int axis) {
    return axis == 0 ? glm::vec3(p.y, p.z, p.x) : axis == 1 ? glm::vec3(p.z, p.x, p.y) : p;
}
glm::ivec3 alongAxis(glm::ivec3 p, int axis) {
    return axis == 0 ? glm::ivec3(p.y, p.z, p.x) : axis == 1 ? glm::ivec3(p.z, p.x, p.y) : p;
}
// The inverse: grid (x, y, z) from (u, v, w) along `axis`.
glm::ivec3 fromAxis(glm::ivec3 q, int axis) {
    return axis == 0 ? glm::ivec3(q.z, q.x, q.y) : axis == 1 ? glm::ivec3(q.y, q.z, q.x) : q;
}

// Ray parity along `axis`: flip the voxels of each ray (u, v) whose centre lies beyond the ray's
// crossing with each triangle. The loop over the triangle's (u, v) bounding box, grown by one ray
// against rounding, is only a filter: columnCrossing alone decides, exactly as on the GPU.
void parityAlong(int axis, const std::vector<glm::vec3>& positions, const std::vector<uint32_t>& indices,
                 const GridSpec& spec, std::vector<uint8_t>& parity) {
    const float h = spec.voxelSize;
    const glm::ivec3 dims = alongAxis(spec.dims, axis);
    const glm::vec3 origin = alongAxis(spec.origin, axis);
    for (size_t t = 0; t + 2 < indices.size(); t += 3) {
        glm::vec3 a = alongAxis(positions[indices[t]], axis), b = alongAxis(positions[indices[t + 1]], axis),
                  c = alongAxis(positions[indices[t + 2]], axis);
        glm::vec3 lo = glm::min(a, glm::min(b, c)) - origin;
        glm::vec3 hi = glm::max(a, glm::max(b, c)) - origin;
        int i0 = clampedFloor(lo.x / h - 1.0f, 0, dims.x - 1);
        int i1 = clampedFloor(hi.x / h + 1.0f, 0, dims.x - 1);
        int j0 = clampedFloor(lo.y / h - 1.0f, 0, dims.y - 1);
        int j1 = clampedFloor(hi.y / h + 1.0f, 0, dims.y - 1);
        for (int j = j0; j <= j1; ++j)
            for (int i = i0; i <= i1; ++i) {
                glm::ivec3 g0 = fromAxis({i, j, 0}, axis);
                glm::vec3 base = alongAxis(spec.center(g0.x, g0.y, g0.z), axis);
                float num = 0.0f, den = 0.0f;
                if (!shader::columnCrossing(a, b, c, glm::vec2(base.x, base.y), num, den)) continue;
                for (int k = 0; k < dims.z; ++k) {
                    glm::ivec3 g = fromAxis({i, j, k}, axis);
                    if (shader::crossingBelow(num, den, alongAxis(spec.center(g.x, g.y, g.z), axis).z))
                        parity[spec.index(g.x, g.y, g.z)] ^= 1u;
                }
            }
    }
}

bool isSolid(const GridSpec& spec, const std::vector<uint8_t>& solid, int x, int y, int z) {
    return spec.contains(x, y, z) && solid[spec.index(x, y, z)] != 0;
}

} // namespace

VoxelGrid voxelize(const std::vector<glm::vec3>& positions, const std::vector<uint32_t>& indices,
                   const GridSpec& spec, bool robust) {
    VoxelGrid grid;
    grid.spec = spec;
    const size_t count = spec.voxelCount();
    grid.solid.assign(count, 0);
    grid.surface.assign(count, 0);

    parityAlong(2, positions, indices, spec, grid.solid);
    if (robust) {
        // An open mesh: a ray through a hole misses a crossing and inverts the rest of its ray.
        // Vote over the three ray directions (geometry.h: voteSolid).
        std::vector<uint8_t> alongX(count, 0), alongY(count, 0);
        parityAlong(0, positions, indices, spec, alongX);
        parityAlong(1, positions, indices, spec, alongY);
        // A ray's last voxel is padding, beyond every crossing: its parity is the ray's total.
        const glm::ivec3 last = spec.dims - 1;
        std::vector<uint8_t> alongZ = grid.solid;
        for (int z = 0; z < spec.dims.z; ++z)
            for (int y = 0; y < spec.dims.y; ++y)
                for (int x = 0; x < spec.dims.x; ++x) {
                    const size_t v = spec.index(x, y, z);
                    uint32_t reliableZ = alongZ[spec.index(x, y, last.z)] ? 0u : 1u;
                    uint32_t reliableX = alongX[spec.index(last.x, y, z)] ? 0u : 1u;
                    uint32_t reliableY = alongY[spec.index(x, last.y, z)] ? 0u : 1u;
                    grid.solid[v] = uint8_t(shader::voteSolid(alongZ[v], alongX[v], alongY[v], reliableZ, reliableX, reliableY) & 1u);
                }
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
