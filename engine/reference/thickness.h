// CPU reference of the thickness technique (passes/thickness.h; docs/method.md "Baseline
// techniques"): each light's depth map of the object's faces nearest to it, and the radiance of
// every render vertex from the thickness those maps give (shaders/shared/thickness_shared.h, which
// the shaders include too). The GPU passes must agree: the maps texel for texel and the radiance to
// 1e-4 (tests/thickness_test.cpp).
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "core/material.h"
#include "core/mesh.h"
#include "thickness_shared.h"

namespace stepmap::reference {

// The maps' frames and the medium for `lights` (object frame; its shares and falloffs are the light
// pass's) around the object-frame `bounds` (for a deforming mesh, every place it reaches), each map
// `mapSize` texels square, with the coefficients of `objectMaterial` (per object unit:
// Renderer's objectMaterial; the density field is not used: the technique has no notion of it).
// `triangles` and `vertices` fill counts.z and .w. Directional lights get an orthographic map
// across the light over the bounds' enclosing sphere; point and spot lights a perspective one from
// the light towards the bounds' centre that holds the sphere (at most 80 degrees off the axis).
shader::ThicknessParams thicknessParams(const Material& objectMaterial, const shader::LightList& lights, const Bounds& bounds,
                                        int mapSize, uint32_t triangles, uint32_t vertices);

// Every light's depth map: counts.x^2 texels per light, row by row, light after light; a texel holds
// the bits of the nearest depth (thicknessMapPoint) of the triangles (`indices` into `positions`)
// whose projection covers its centre (thicknessTexelDepth), or STEPMAP_THICKNESS_EMPTY.
std::vector<uint32_t> thicknessMaps(const std::vector<glm::vec3>& positions, const std::vector<uint32_t>& indices,
                                    const shader::ThicknessParams& params);

// The radiance leaving each render vertex (`positions`, `normals`: one per render vertex, object
// frame), per unit irradiance of the lights together, rgb (grey media: three equal values) and
// w = 1: thicknessRadiance summed over the lights, with each vertex's nearest front face from its
// texel of the map, or the nearest of the 3x3 texels around it when its own holds none.
// `transmit` false: the lit faces' reflectance alone (the screen-space technique's irradiance).
std::vector<glm::vec4> thicknessShade(const std::vector<glm::vec3>& positions, const std::vector<glm::vec3>& normals,
                                      const std::vector<uint32_t>& maps, const shader::ThicknessParams& params,
                                      const shader::LightList& lights, bool transmit = true);

} // namespace stepmap::reference
