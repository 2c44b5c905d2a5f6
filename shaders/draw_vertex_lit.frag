#version 450
// draw, lit per vertex: the colour draw_vertex_lit.vert computed, interpolated, then the display
// look (Renderer::setDisplayLook) per pixel.
#extension GL_GOOGLE_include_directive : require
#include "stepmap_shared.h"
#include "draw_shared.h"
#include "tonemap_shared.h"

layout(std140, binding = 0) uniform DrawBlock { DrawParams draw; };

layout(location = 0) in vec3 inColour;
layout(location = 0) out vec4 outColour;

void main() { outColour = vec4(displayColour(inColour, draw.material.x, int(draw.material.y)), 1.0); }
