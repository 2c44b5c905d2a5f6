// Soft-min propagation, the method variant of issue 6 (reference.h: softminPropagate).
#include <algorithm>
#include <numeric>

#include "reference/index_math.h"
#include "reference/reference.h"
#include "softmin_shared.h"

namespace stepmap::reference {

void softminPropagate(float temperature, const PropagationSettings& settings, VoxelGrid& grid) {
    if (!(temperature > 0.0f)) return; // tau = 0: the exact step map is the answer
    const GridSpec& spec = grid.spec;
    const size_t count = spec.voxelCount();
    const float cutoffDepth = settings.cutoffDepth();
    const glm::vec3 lengths = stepLengths(spec.voxelSize);
    const float invTau = 1.0f / temperature;
    std::vector<float> soft = grid.w;
    std::vector<size_t> order(count);
    for (int c = 0; c < grid.channels; ++c) {
        const float* hard = grid.w.data() + size_t(c) * count;
        const float* stepCost = grid.cost.data() + size_t(c) * count;
        float* s = soft.data() + size_t(c) * count;
        // Increasing w*: every forward neighbour (smaller w*) is final before the voxel it leads to.
        std::iota(order.begin(), order.end(), size_t(0));
        std::stable_sort(order.begin(), order.end(), [&](size_t p, size_t q) { return hard[p] < hard[q]; });
        for (size_t v : order) {
            if (!(hard[v] < cutoffDepth)) break; // the rest is at or past the cutoff (or +inf): kept
            const float forwardBelow =
                hard[v] - 0.5f * (stepCost[v] * lengths.x); // as the shader: half a face step
            float m = detail::kInfinity, sum = 0.0f;
            if (grid.a[v] < detail::kInfinity) shader::softminAdd(m, sum, grid.a[v], invTau);
            int x = int(v % size_t(spec.dims.x));
            int y = int(v / size_t(spec.dims.x) % size_t(spec.dims.y));
            int z = int(v / (size_t(spec.dims.x) * size_t(spec.dims.y)));
            for (int dz = -1; dz <= 1; ++dz)
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) {
                        int axesMoved = (dx != 0) + (dy != 0) + (dz != 0);
                        if (axesMoved == 0 || !spec.contains(x + dx, y + dy, z + dz)) continue;
                        size_t u = spec.index(x + dx, y + dy, z + dz);
                        if (!(hard[u] < forwardBelow)) continue;           // not a forward neighbour
                        float step = stepCost[v] * lengths[axesMoved - 1]; // as eq. (3) rounds it
                        shader::softminAdd(m, sum, s[u] + step, invTau);
                    }
            s[v] = std::min(shader::softminResult(m, sum, temperature), hard[v]);
        }
    }
    grid.exactW = std::move(grid.w);
    grid.w = std::move(soft);
}

} // namespace stepmap::reference
