// Density fields: a dense core, marble veins from fractal value noise, a shell by depth below the
// surface, and .npy volumes.
#include <algorithm>
#include <cmath>
#include <numbers>

#include "reference/reference.h"
#include "scene/density.h"
#include "scene/surface_distance.h"

namespace stepmap {

namespace {

template <class Function> DensityField bake(const Bounds& box, int samples, Function&& density) {
    DensityField field;
    field.dims = glm::ivec3(samples);
    field.boxMin = box.min;
    field.boxMax = box.max;
    field.values.resize(size_t(samples) * size_t(samples) * size_t(samples));
    const glm::vec3 step = box.extent() / float(samples - 1);
    size_t i = 0;
    for (int z = 0; z < samples; ++z)
        for (int y = 0; y < samples; ++y)
            for (int x = 0; x < samples; ++x)
                field.values[i++] = std::fmax(0.0f, density(box.min + glm::vec3(x, y, z) * step));
    return field;
}

// Integer lattice hash (a 32-bit avalanche mix) to [-1, 1].
float latticeValue(int x, int y, int z, uint32_t seed) {
    uint32_t h = uint32_t(x) * 0x8da6b343u ^ uint32_t(y) * 0xd8163841u ^ uint32_t(z) * 0xcb1ab31fu ^
                 seed * 0x9e3779b9u;
    h ^= h >> 16;
    h *= 0x7feb352du;
    h ^= h >> 15;
    h *= 0x846ca68bu;
    h ^= h >> 16;
    return float(h) * (2.0f / 4294967295.0f) - 1.0f;
}

// Value noise: the lattice values interpolated with a smoothstep fade, in [-1, 1].
float valueNoise(glm::vec3 p, uint32_t seed) {
    const glm::vec3 cell = glm::floor(p);
    const glm::vec3 f = p - cell;
    const glm::vec3 w = f * f * (3.0f - 2.0f * f);
    const int x = int(cell.x), y = int(cell.y), z = int(cell.z);
    float corner[2][2][2];
    for (int dz = 0; dz < 2; ++dz)
        for (int dy = 0; dy < 2; ++dy)
            for (int dx = 0; dx < 2; ++dx)
                corner[dz][dy][dx] = latticeValue(x + dx, y + dy, z + dz, seed);
    auto lerp = [](float a, float b, float t) { return a + (b - a) * t; };
    float zy[2][2];
    for (int dz = 0; dz < 2; ++dz)
        for (int dy = 0; dy < 2; ++dy)
            zy[dz][dy] = lerp(corner[dz][dy][0], corner[dz][dy][1], w.x);
    return lerp(lerp(zy[0][0], zy[0][1], w.y), lerp(zy[1][0], zy[1][1], w.y), w.z);
}

// Four octaves of value noise, normalised back to about [-1, 1].
float fbm(glm::vec3 p, uint32_t seed) {
    float sum = 0.0f, amplitude = 1.0f, total = 0.0f;
    for (int octave = 0; octave < 4; ++octave) {
        sum += amplitude * valueNoise(p, seed + uint32_t(octave));
        total += amplitude;
        amplitude *= 0.5f;
        p *= 2.0f;
    }
    return sum / total;
}

} // namespace

DensityField bakeCoreDensity(const Bounds& box, int samples, const CoreDensity& core) {
    const glm::vec3 centre = box.center();
    return bake(box, samples, [&](glm::vec3 p) {
        return glm::length(p - centre) <= core.innerRadius ? core.innerDensity : core.outerDensity;
    });
}

DensityField bakeVeinDensity(const Bounds& box, int samples, const VeinDensity& veins) {
    const glm::vec3 e = box.extent();
    const float longest = std::fmax(e.x, std::fmax(e.y, e.z));
    const float pi = std::numbers::pi_v<float>;
    return bake(box, samples, [&](glm::vec3 p) {
        // Object coordinates in units of the longest side, so the pattern does not depend on size.
        const glm::vec3 u = longest > 0.0f ? (p - box.min) / longest : glm::vec3(0.0f);
        // Sheets are the zeros of sin(pi * f * s): f of them across the object, s bent by noise.
        const float s = u.x + 0.6f * u.y + 0.35f * fbm(3.0f * u, veins.seed);
        const float vein = std::pow(1.0f - std::fabs(std::sin(pi * veins.frequency * s)), 6.0f);
        return 1.0f + veins.contrast * vein;
    });
}

float shellDensityAtDepth(const ShellDensity& shell, float depth) {
    float t;
    if (shell.transition > 0.0f) {
        const float lo = shell.thickness - 0.5f * shell.transition;
        const float x = std::clamp((depth - lo) / shell.transition, 0.0f, 1.0f);
        t = x * x * (3.0f - 2.0f * x);
    } else {
        t = depth < shell.thickness ? 0.0f : 1.0f;
    }
    return shell.outerDensity + (shell.innerDensity - shell.outerDensity) * t;
}

DensityField bakeShellDensity(const Mesh& mesh, int samples, const ShellDensity& shell) {
    const Bounds bounds = mesh.bounds();
    const glm::vec3 e = bounds.extent();
    const float h = std::fmax(e.x, std::fmax(e.y, e.z)) / float(samples - 1);
    DensityField field;
    for (int a = 0; a < 3; ++a) // the 1e-4 keeps an extent of exactly k steps from rounding up
        field.dims[a] = std::max(2, int(std::ceil(e[a] / h - 1e-4f)) + 1);
    const glm::vec3 half = glm::vec3(field.dims - 1) * (0.5f * h);
    field.boxMin = bounds.center() - half;
    field.boxMax = bounds.center() + half;

    // The samples are the voxel centres of this grid: inside = solid.
    GridSpec spec;
    spec.dims = field.dims;
    spec.voxelSize = h;
    spec.origin = field.boxMin - 0.5f * h;
    std::vector<uint32_t> welded(mesh.indices.size());
    for (size_t i = 0; i < welded.size(); ++i) welded[i] = mesh.weldIndex[mesh.indices[i]];
    const reference::VoxelGrid solid = reference::voxelize(mesh.weldedPositions, welded, spec, mesh.boundaryEdges > 0);
    const SurfaceDistance surface(mesh.weldedPositions, welded);
    // Deeper than this, the density is innerDensity whatever the exact depth.
    const float limit = shell.thickness + 0.5f * shell.transition;

    field.values.resize(spec.voxelCount());
    for (int z = 0; z < spec.dims.z; ++z)
        for (int y = 0; y < spec.dims.y; ++y)
            for (int x = 0; x < spec.dims.x; ++x) {
                const size_t v = spec.index(x, y, z);
                float density = shell.outerDensity;
                if (solid.solid[v]) density = shellDensityAtDepth(shell, surface.distance(spec.center(x, y, z), limit));
                field.values[v] = std::fmax(0.0f, density);
            }
    return field;
}

DensityField densityFromVolume(const Bounds& box, NpyVolume volume, float scale) {
    DensityField field;
    field.dims = volume.dims;
    field.boxMin = box.min;
    field.boxMax = box.max;
    field.values = std::move(volume.values);
    if (scale != 1.0f)
        for (float& v : field.values) v *= scale;
    return field;
}

} // namespace stepmap
