#version 450
// draw, lit per vertex: draw_lighting.glsl's colour at each vertex, interpolated across the
// triangle by draw_vertex_lit.frag (passes/draw.h DrawShading). For triangles of a few pixels
// lavapipe shades a 4x4 block of pixels for each, and interpolates every varying, so one vec3
// varying and no per-pixel lighting take about half the rasterizer's work off the draw.
#extension GL_GOOGLE_include_directive : require
#include "stepmap_shared.h"
#include "draw_shared.h"

layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inNormal;
layout(location = 2) in vec3 inRadiance; // as in draw.vert

layout(std140, binding = 0) uniform DrawBlock { DrawParams draw; };

layout(location = 0) out vec3 outColour;

#include "draw_lighting.glsl"

void main() {
    vec4 world = draw.model * vec4(inPosition, 1.0);
    gl_Position = draw.viewProjection * world;
    outColour = litColour(inRadiance, mat3(draw.normalMatrix) * inNormal, world.xyz);
}
