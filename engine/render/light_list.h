// From a scene's lights (world space) to the light pass's list (object frame) and the colour the
// draw multiplies the subsurface radiance by.
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include "core/error.h"
#include "core/material.h"
#include "light_shared.h"

namespace stepmap {

// A falloff weight (d_centre / d)^2 is held at this: a point light 8 times closer to a triangle
// than to the object's centre counts as 8 times closer. It keeps eq. (2)'s fixed-point sums in range.
inline constexpr float kMaxLightFalloff = 64.0f;

struct LightFrame {
    shader::LightList list{}; // object frame, shares summing to 1
    glm::vec3 colour{0.0f};   // sum of each light's irradiance at the object's centre x its colour
};

// Each light's irradiance at the object's centre `worldCentre` is E_i = intensity (directional) or
// intensity / d_i^2 (point, spot; d_i = distance to the centre, world units, at least 1e-3). The
// light pass weights light i by share_i = E_i / sum E (1 / count when every E_i is 0), so a single
// directional light is exactly the paper's eq. (2); the draw multiplies exp(-w) by
// sum_i E_i colour_i. Lights of different colours thus share one step map with their mixed colour
// (propagation "multi" keeps them apart: one step map per light). `objectToWorld` is the object's transform (the grid's frame is
// the object's). At most STEPMAP_MAX_LIGHTS lights; none is an error.
Expected<LightFrame> makeLightFrame(const std::vector<Light>& lights, const glm::mat4& objectToWorld,
                                    glm::vec3 worldCentre);

// Irradiance of one light at `worldCentre` (E_i above).
float lightIrradianceAt(const Light& light, glm::vec3 worldCentre);

} // namespace stepmap
