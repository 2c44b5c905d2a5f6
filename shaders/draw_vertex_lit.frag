#version 450
// draw, lit per vertex: the colour draw_vertex_lit.vert computed, interpolated.
layout(location = 0) in vec3 inColour;
layout(location = 0) out vec4 outColour;

void main() { outColour = vec4(inColour, 1.0); }
