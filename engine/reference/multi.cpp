// Several step maps: their sources and weights (reference/multi.h).
#include "reference/multi.h"

#include <cmath>

#include "multi_shared.h"
#include "reference/index_math.h"

namespace stepmap::reference {

StepMapPlan planStepMaps(const PropagationSettings& settings, int lightCount) {
    if (settings.method != PropagationMethod::Multi) return {};
    if (lightCount > 1) return {lightCount, true};
    return {std::max(settings.clusters, 1), false};
}

void clusterFrame(const shader::LightList& lights, glm::vec3 gridCentre, glm::vec3& tangent,
                  glm::vec3& bitangent) {
    const shader::LightParams& l = lights.lights[0];
    glm::vec3 axis =
        int(l.place.w) == STEPMAP_LIGHT_DIRECTIONAL ? glm::vec3(l.place) : gridCentre - glm::vec3(l.place);
    float length = glm::length(axis);
    axis = length > 0.0f ? axis / length : glm::vec3(0.0f, 0.0f, 1.0f);
    glm::vec3 helper = std::fabs(axis.x) < 0.9f ? glm::vec3(1.0f, 0.0f, 0.0f) : glm::vec3(0.0f, 1.0f, 0.0f);
    tangent = glm::normalize(glm::cross(helper, axis));
    bitangent = glm::cross(axis, tangent);
}

void multiSources(const std::vector<glm::vec3>& positions, const std::vector<uint32_t>& indices,
                  const shader::LightList& lights, float transmittance, const PropagationSettings& settings,
                  VoxelGrid& grid) {
    const StepMapPlan plan = planStepMaps(settings, lights.count.x);
    const GridSpec& spec = grid.spec;
    const size_t count = spec.voxelCount();
    grid.maps = plan.maps;
    grid.mapSources.assign(size_t(plan.maps) * count, detail::kInfinity);
    grid.mapWeights.assign(size_t(plan.maps), 1.0f);
    if (plan.perLight) {
        VoxelGrid scratch;
        scratch.spec = spec;
        scratch.solid = grid.solid;
        scratch.surface = grid.surface;
        for (int k = 0; k < plan.maps; ++k) {
            shader::LightList one{};
            one.count = glm::ivec4(1, 0, 0, 0);
            one.lights[0] = lights.lights[k];
            light(positions, indices, one, transmittance, scratch);
            std::copy(scratch.a.begin(), scratch.a.end(),
                      grid.mapSources.begin() + std::ptrdiff_t(size_t(k) * count));
        }
        return;
    }
    glm::vec3 tangent, bitangent;
    const glm::vec3 centre = spec.origin + glm::vec3(spec.dims) * (spec.voxelSize * 0.5f);
    clusterFrame(lights, centre, tangent, bitangent);
    std::vector<uint64_t> sums(size_t(plan.maps), 0);
    for (int z = 0; z < spec.dims.z; ++z)
        for (int y = 0; y < spec.dims.y; ++y)
            for (int x = 0; x < spec.dims.x; ++x) {
                size_t v = spec.index(x, y, z);
                if (!(grid.a[v] < detail::kInfinity)) continue;
                int k = shader::sourceCluster(glm::ivec3(x, y, z), spec.dims, tangent, bitangent, plan.maps);
                grid.mapSources[size_t(k) * count + v] = grid.a[v];
                float scaled = std::exp(-grid.a[v]) * float(STEPMAP_MULTI_FIXED_SCALE);
                sums[size_t(k)] += uint64_t(std::floor(scaled + 0.5f));
            }
    uint64_t total = 0;
    for (uint64_t s : sums)
        total += s;
    auto toFloat = [](uint64_t s) { return float(uint32_t(s >> 32)) * 4294967296.0f + float(uint32_t(s)); };
    for (int k = 0; k < plan.maps; ++k)
        grid.mapWeights[size_t(k)] = total > 0 ? toFloat(sums[size_t(k)]) / toFloat(total) : 1.0f;
}

} // namespace stepmap::reference
