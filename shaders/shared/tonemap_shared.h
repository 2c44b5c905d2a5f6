// Exposure and tone mapping of the displayed image (the PNG output and the viewer's window), shared
// by the draw's fragment shader and the CPU image writer (engine/render/image_look.h). EXR output
// stays linear and untouched.
#ifndef STEPMAP_TONEMAP_SHARED_H
#define STEPMAP_TONEMAP_SHARED_H

#include "glsl_cpp.h"

#ifdef __cplusplus
namespace stepmap::shader {
using glm::mix;
} // namespace stepmap::shader
#endif

SHADER_NS_BEGIN

#define STEPMAP_TONEMAP_NONE 0
#define STEPMAP_TONEMAP_NEUTRAL 1
#define STEPMAP_TONEMAP_ACES 2

// Khronos PBR Neutral (the Khronos 3D Commerce tone mapper): linear up to 0.76, then a smooth
// shoulder to 1 with a little desaturation of what it compresses.
SHADER_INLINE vec3 tonemapNeutral(vec3 colour) {
    const float startCompression = 0.8f - 0.04f;
    const float desaturation = 0.15f;
    float x = min(colour.x, min(colour.y, colour.z));
    float offset = x < 0.08f ? x - 6.25f * x * x : 0.04f;
    colour = colour - vec3(offset);
    float peak = max(colour.x, max(colour.y, colour.z));
    if (peak < startCompression) return colour;
    const float d = 1.0f - startCompression;
    float newPeak = 1.0f - d * d / (peak + d - startCompression);
    colour = colour * (newPeak / peak);
    float g = 1.0f - 1.0f / (desaturation * (peak - newPeak) + 1.0f);
    return mix(colour, vec3(newPeak), g);
}

// ACES filmic, the curve fitted to the ACES reference rendering and output transforms (Narkowicz
// 2015), applied per channel.
SHADER_INLINE float acesChannel(float x) {
    x = max(x, 0.0f);
    float y = (x * (2.51f * x + 0.03f)) / (x * (2.43f * x + 0.59f) + 0.14f);
    return min(max(y, 0.0f), 1.0f);
}

// The displayed colour: linear colour times 2^EV (`gain`), then the tone map (STEPMAP_TONEMAP_*);
// still linear, the caller encodes sRGB.
SHADER_INLINE vec3 displayColour(vec3 linear, float gain, int tonemap) {
    vec3 c = linear * gain;
    if (tonemap == STEPMAP_TONEMAP_NEUTRAL) return tonemapNeutral(max(c, vec3(0.0f)));
    if (tonemap == STEPMAP_TONEMAP_ACES) return vec3(acesChannel(c.x), acesChannel(c.y), acesChannel(c.z));
    return c;
}

SHADER_NS_END

#endif
