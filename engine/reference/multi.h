// Several step maps, the method variant of issue 6 (shaders/shared/multi_shared.h says what the
// estimator means): the sources of each map and the maps' weights, on the CPU.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "core/material.h"
#include "light_shared.h"
#include "reference/reference.h"

namespace stepmap::reference {

// How many step maps a scene gets: one per light when it has several lights, else
// settings.clusters clusters of its one light's sources.
struct StepMapPlan {
    int maps = 1;
    bool perLight = false;
};
StepMapPlan planStepMaps(const PropagationSettings& settings, int lightCount);

// The cluster frame of light 0 of `lights` (grid frame): tangent and bitangent across its axis,
// the way it travels (directional), or from it to `gridCentre` (point, spot; +z if they coincide).
void clusterFrame(const shader::LightList& lights, glm::vec3 gridCentre, glm::vec3& tangent,
                  glm::vec3& bitangent);

// After light() on `grid` with the same lights: fills grid.maps, grid.mapSources and
// grid.mapWeights for the plan. Per light: map k's sources are light()'s a for light k alone (its
// share as in `lights`), weight 1. Clusters: map k holds a where sourceCluster (multi_shared.h)
// puts the voxel in cluster k, +inf elsewhere; weight_k = S_k / sum S, S_k = the sum over cluster
// k's sources of the fixed-point exp(-a) (MultiShares), converted to float as radiance.comp does
// (1 when there is no source). Then propagate() and radiance() compute the maps and their sum.
void multiSources(const std::vector<glm::vec3>& positions, const std::vector<uint32_t>& indices,
                  const shader::LightList& lights, float transmittance, const PropagationSettings& settings,
                  VoxelGrid& grid);

} // namespace stepmap::reference
