// The step map, eq. (3), by Dijkstra; and the voxel radiance of eq. (5) (reference.h: propagate).
#include <cmath>
#include <functional>
#include <queue>
#include <utility>

#include "reference/index_math.h"
#include "reference/reference.h"

namespace stepmap::reference {

using detail::kInfinity;

glm::vec3 stepLengths(float voxelSize) {
    return glm::vec3(voxelSize, voxelSize * 1.41421356f, voxelSize * 1.73205081f);
}

void propagate(const PropagationSettings& settings, VoxelGrid& grid) {
    const GridSpec& spec = grid.spec;
    const size_t count = spec.voxelCount();
    const float cutoffDepth = settings.cutoffDepth();
    const glm::vec3 lengths = stepLengths(spec.voxelSize);
    const bool several = !grid.mapSources.empty();
    const int maps = several ? grid.maps : 1;
    grid.w.assign(size_t(maps) * size_t(grid.channels) * count, kInfinity);

    using Entry = std::pair<float, size_t>; // (w, voxel index); ties pop the lower index first
    for (int plane = 0; plane < maps * grid.channels; ++plane) {
        const int c = plane % grid.channels;
        const float* a = several ? grid.mapSources.data() + size_t(plane / grid.channels) * count : grid.a.data();
        float* w = grid.w.data() + size_t(plane) * count;
        const float* stepCost = grid.cost.data() + size_t(c) * count;
        std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> frontier;
        for (size_t v = 0; v < count; ++v) {
            if (a[v] < kInfinity) {
                w[v] = a[v];
                frontier.push({w[v], v});
            }
        }
        while (!frontier.empty()) {
            auto [depth, u] = frontier.top();
            frontier.pop();
            if (depth > w[u]) continue;         // stale: u was improved after this push
            if (depth >= cutoffDepth) continue; // reached the cutoff: not expanded
            int ux = int(u % size_t(spec.dims.x));
            int uy = int(u / size_t(spec.dims.x) % size_t(spec.dims.y));
            int uz = int(u / (size_t(spec.dims.x) * size_t(spec.dims.y)));
            for (int dz = -1; dz <= 1; ++dz)
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) {
                        int axesMoved = (dx != 0) + (dy != 0) + (dz != 0);
                        if (axesMoved == 0 || !spec.contains(ux + dx, uy + dy, uz + dz)) continue;
                        size_t v = spec.index(ux + dx, uy + dy, uz + dz);
                        if (!grid.solid[v]) continue;
                        // eq. (3): w(v) = fl(w(u) + fl(cost(v) * R)), two separate roundings.
                        float step = stepCost[v] * lengths[axesMoved - 1];
                        float candidate = depth + step;
                        if (candidate < w[v]) {
                            w[v] = candidate;
                            frontier.push({candidate, v});
                        }
                    }
        }
    }
}

void radiance(const PropagationSettings& settings, VoxelGrid& grid) {
    const float cutoffDepth = settings.cutoffDepth();
    if (grid.mapSources.empty()) {
        grid.radiance.resize(grid.w.size());
        for (size_t i = 0; i < grid.w.size(); ++i)
            grid.radiance[i] = grid.w[i] < cutoffDepth ? std::exp(-grid.w[i]) : 0.0f; // eq. (5)
        return;
    }
    // Several step maps (multi_shared.h): sum_k weight_k exp(-w_k), as radiance.comp adds them.
    const size_t planeSize = size_t(grid.channels) * grid.spec.voxelCount();
    grid.radiance.assign(planeSize, 0.0f);
    for (int k = 0; k < grid.maps; ++k) {
        const float* w = grid.w.data() + size_t(k) * planeSize;
        const float weight = grid.mapWeights[size_t(k)];
        for (size_t i = 0; i < planeSize; ++i) {
            float term = w[i] < cutoffDepth ? std::exp(-w[i]) : 0.0f;
            grid.radiance[i] += weight * term;
        }
    }
}

} // namespace stepmap::reference
