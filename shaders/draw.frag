#version 450
// draw, lit per pixel: draw_lighting.glsl's colour from the interpolated radiance, normal and
// world position (passes/draw.h DrawShading).
#extension GL_GOOGLE_include_directive : require
#include "stepmap_shared.h"
#include "draw_shared.h"
#include "tonemap_shared.h"

layout(std140, binding = 0) uniform DrawBlock { DrawParams draw; };

layout(location = 0) in vec3 inRadiance;
layout(location = 1) in vec3 inNormal;
layout(location = 2) in vec3 inWorld;
layout(location = 0) out vec4 outColour;

#include "draw_lighting.glsl"

layout(constant_id = STEPMAP_DRAW_SPEC_DEPTH_ALPHA) const bool kDepthInAlpha = false;

void main() {
    vec3 c = litColour(inRadiance, inNormal, inWorld);
    if (kDepthInAlpha)
        outColour = vec4(c, length(inWorld - draw.eye.xyz));
    else
        outColour = vec4(displayColour(c, draw.material.x, int(draw.material.y)), 1.0);
}
