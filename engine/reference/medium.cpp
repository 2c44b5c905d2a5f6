// The medium: density sampling and the per-voxel step cost of eq. (3) (reference.h: cost).
#include <cmath>
#include <limits>

#include "reference/reference.h"

namespace stepmap::reference {
namespace {

// Continuous sample coordinate of p along one axis, clamped to [0, samples - 1], split into the
// lower sample index and the fraction towards the next one.
void sampleCoordinate(float p, float boxMin, float boxMax, int samples, int& index, float& fraction) {
    index = 0;
    fraction = 0.0f;
    if (samples < 2 || !(boxMax > boxMin)) return;
    float t = (p - boxMin) / (boxMax - boxMin) * float(samples - 1);
    if (!(t > 0.0f)) return; // also catches NaN
    if (t >= float(samples - 1)) {
        index = samples - 2;
        fraction = 1.0f;
        return;
    }
    index = int(t);
    fraction = t - float(index);
}

float lerp(float lo, float hi, float f) {
    return lo * (1.0f - f) + hi * f;
}

} // namespace

float sampleDensity(const DensityField& field, glm::vec3 p) {
    if (field.empty()) return 1.0f;
    glm::ivec3 i0(0);
    glm::vec3 f(0.0f);
    for (int axis = 0; axis < 3; ++axis)
        sampleCoordinate(p[axis], field.boxMin[axis], field.boxMax[axis], field.dims[axis], i0[axis],
                         f[axis]);
    glm::ivec3 i1 = glm::min(i0 + 1, field.dims - 1);
    auto at = [&](int x, int y, int z) {
        return field
            .values[size_t(x) + size_t(field.dims.x) * (size_t(y) + size_t(field.dims.y) * size_t(z))];
    };
    // x first, then y, then z.
    float c00 = lerp(at(i0.x, i0.y, i0.z), at(i1.x, i0.y, i0.z), f.x);
    float c10 = lerp(at(i0.x, i1.y, i0.z), at(i1.x, i1.y, i0.z), f.x);
    float c01 = lerp(at(i0.x, i0.y, i1.z), at(i1.x, i0.y, i1.z), f.x);
    float c11 = lerp(at(i0.x, i1.y, i1.z), at(i1.x, i1.y, i1.z), f.x);
    float c0 = lerp(c00, c10, f.y);
    float c1 = lerp(c01, c11, f.y);
    return lerp(c0, c1, f.z);
}

namespace {

template <class ToField> void costWith(const Material& material, VoxelGrid& grid, ToField&& toField) {
    const GridSpec& spec = grid.spec;
    const size_t count = spec.voxelCount();
    // A grey material needs one channel; any colour in sigma needs three.
    grid.channels = material.isGrey() ? 1 : 3;
    grid.cost.assign(size_t(grid.channels) * count, 0.0f);
    grid.w.assign(size_t(grid.channels) * count, std::numeric_limits<float>::infinity());
    grid.radiance.assign(size_t(grid.channels) * count, 0.0f);

    for (int z = 0; z < spec.dims.z; ++z)
        for (int y = 0; y < spec.dims.y; ++y)
            for (int x = 0; x < spec.dims.x; ++x) {
                size_t v = spec.index(x, y, z);
                if (!grid.solid[v]) continue;
                float density = 1.0f;
                if (material.isHeterogeneous()) density = sampleDensity(material.density, toField(spec.center(x, y, z)));
                // eq. (3) without R: (sigma_s + sigma_a) * p(theta) * density.
                for (int c = 0; c < grid.channels; ++c)
                    grid.cost[size_t(c) * count + v] = stepCostPerUnit(material, c, density);
            }
}

} // namespace

void cost(const Material& material, const glm::mat4& objectFromGrid, VoxelGrid& grid) {
    costWith(material, grid, [&](glm::vec3 p) { return glm::vec3(objectFromGrid * glm::vec4(p, 1.0f)); });
}

void cost(const Material& material, const shader::DensityWarp& warp, VoxelGrid& grid) {
    costWith(material, grid, [&](glm::vec3 p) { return shader::densityRestPosition(p, warp); });
}

} // namespace stepmap::reference
