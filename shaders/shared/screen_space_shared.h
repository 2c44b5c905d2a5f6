// The screen-space technique's blur (passes/screen_space.h, docs/method.md "Baseline
// techniques"), shared by screen_space_blur.comp and the CPU reference (reference/screen_space.h).
#ifndef STEPMAP_SCREEN_SPACE_SHARED_H
#define STEPMAP_SCREEN_SPACE_SHARED_H

#include "glsl_cpp.h"

SHADER_NS_BEGIN

#define STEPMAP_SS_MAX_TAPS 63     // taps of the separable kernel, odd
#define STEPMAP_SS_DEFAULT_TAPS 25
#define STEPMAP_SS_MIN_TAPS 3
#define STEPMAP_SS_WG 8            // workgroups of 8 x 8 pixels
// The specialisation constant of screen_space_blur.comp: 0 the horizontal pass, 1 the vertical one.
#define STEPMAP_SS_SPEC_VERTICAL 0

struct ScreenSpaceParams {
    ivec4 size;       // x = width, y = height (pixels), z = taps, w unused
    vec4 projection;  // x = pixels per world unit at distance 1 from the eye (height / (2 tan(fov_y / 2))), y = the kernel's radius (world units), z = display gain, w = STEPMAP_TONEMAP_*
    vec4 taps[STEPMAP_SS_MAX_TAPS]; // xyz = the tap's weight per channel (each channel's weights sum to 1), w = its offset (world units)
};

// What a tap at eye distance `sampleDepth` (0: background) contributes to a pixel at `centreDepth`
// of colour `centre`: its own colour `tapColour`, pulled towards the centre's as the two depths part
// (fully at a difference of the kernel's radius, and for the background), so no light bleeds
// across a silhouette.
SHADER_INLINE vec3 screenSpaceTap(vec3 tapColour, float sampleDepth, vec3 centre, float centreDepth, float radius) {
    if (!(sampleDepth > 0.0f)) return centre;
    float t = min(abs(sampleDepth - centreDepth) / radius, 1.0f);
    return tapColour + (centre - tapColour) * t;
}

SHADER_NS_END

#ifdef __cplusplus
static_assert(sizeof(stepmap::shader::ScreenSpaceParams) == 32 + 16 * STEPMAP_SS_MAX_TAPS);
#endif

#endif
