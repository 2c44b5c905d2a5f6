// CPU reference of the screen-space technique's blur (passes/screen_space.h; docs/method.md
// "Baseline techniques"): the separable kernel of Burley's normalized diffusion profile for a
// medium, and the two blur passes over an image. tests/screen_space_test.cpp checks the kernel and
// compares the GPU's blur with screenSpaceBlur on the same drawn image.
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include "core/material.h"
#include "screen_space_shared.h"

namespace stepmap::reference {

// Burley's normalized diffusion (Christensen and Burley 2015) for a medium of `worldMaterial`'s
// coefficients (per world unit): R(r) = (exp(-r / d) + exp(-r / (3 d))) / (8 pi d r), which
// integrates to 1 over the plane, with d = l / s, l = 1 / sigma_t' the mean free path and s = 1.85
// - A + 7 |A - 0.8|^3 their fit for a lit surface, A the medium's diffuse reflectance
// (slabReflectance, as the thickness technique's lit face). Per colour channel.
glm::vec3 burleyDistance(const Material& worldMaterial);

// The separable kernel: `taps` (odd, STEPMAP_SS_MIN_TAPS .. STEPMAP_SS_MAX_TAPS) offsets over
// [-radius, radius], radius = 12 d of the widest channel (the profile's marginal beyond it holds
// under 1 %), denser near the centre (offset = radius t |t|, t evenly spaced in [-1, 1]); each tap
// weighs the profile's marginal p(x) = (K0(|x| / d) + K0(|x| / (3 d))) / (4 pi d) over the
// interval between its neighbours' midpoints, and each channel's weights are scaled to sum to 1.
// Fills params.taps, size.z and projection.y.
void screenSpaceKernel(const Material& worldMaterial, int taps, shader::ScreenSpaceParams& params);

// Both blur passes over `image` (params.size.x * .y pixels, top row first; rgb linear, alpha the
// eye distance, 0 for the background), as screen_space_blur.comp: returns the displayed image, alpha
// 1 (background pixels keep their colour).
std::vector<glm::vec4> screenSpaceBlur(const std::vector<glm::vec4>& image, const shader::ScreenSpaceParams& params);

} // namespace stepmap::reference
