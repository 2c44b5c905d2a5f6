// The screen-space technique (docs/method.md, "Baseline techniques"; Jimenez et al. 2015, separable
// subsurface scattering): the thickness technique's light depth maps as shadow maps
// (passes/thickness.h, lightdepth), its shading pass with the transmittance left out as the
// irradiance pass (each render vertex's lit-face reflectance, unless technique.transmittance adds
// it back), the draw with the eye distance in alpha (DrawLights::depthInAlpha), then this pass:
// - ssblur (screen_space_blur.comp), steps horizontal and vertical: the drawn colour blurred along
//   rows into screenSpaceRows, then along columns back into the colour image, with the taps of
//   Burley's normalized diffusion profile (reference::screenSpaceKernel), each tap at a world offset
//   scaled by the pixel's distance, pulled back to the centre's colour across depth
//   discontinuities; the display look is applied at the end.
//   Reads: screenSpaceParams (and view, look). Writes: screenSpaceRows, colour (storage image).
// The CPU reference is reference/screen_space.h.
#pragma once

#include "core/error.h"
#include "gpu/pipeline.h"
#include "passes/frame_resources.h"
#include "passes/pass_graph.h"

namespace stepmap::passes {

struct ScreenSpacePass {
    gpu::ComputePipeline horizontal; // screen_space_blur.comp, VERTICAL = false
    gpu::ComputePipeline vertical;   // VERTICAL = true
    struct {
        graph::StepId horizontal, vertical;
    } steps; // addScreenSpaceBlurPass
};

Expected<ScreenSpacePass> createScreenSpacePass(const gpu::Context& ctx);
void destroyScreenSpacePass(const gpu::Context& ctx, ScreenSpacePass& pass);

// Declares the blur (steps: horizontal, vertical) and records it with `pass`'s pipelines.
graph::PassId addScreenSpaceBlurPass(PassGraph& graph, ScreenSpacePass& pass);

} // namespace stepmap::passes
