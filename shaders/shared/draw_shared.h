// Uniforms of the draw pass, shared by draw.vert/draw.frag and passes/draw.cpp.
#ifndef STEPMAP_DRAW_SHARED_H
#define STEPMAP_DRAW_SHARED_H

#include "glsl_cpp.h"

SHADER_NS_BEGIN

struct DrawParams {
    mat4 model;
    mat4 normalMatrix;     // inverse transpose of model (upper 3x3 used)
    mat4 viewProjection;
    vec4 eye;              // camera position, world
    vec4 lightDirection;   // xyz = the way the light travels, world, unit
    vec4 lightColour;      // rgb = colour * intensity
    vec4 albedo;           // rgb = material colour, w = specular strength
    vec4 material;         // x unused, y unused, z unused, w = shininess
};

SHADER_NS_END

#ifdef __cplusplus
static_assert(sizeof(stepmap::shader::DrawParams) == 3 * 64 + 5 * 16);
#endif

#endif
