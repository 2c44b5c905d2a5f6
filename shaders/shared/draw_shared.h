// Uniforms of the draw pass, shared by draw.vert/draw.frag and passes/draw.cpp.
#ifndef STEPMAP_DRAW_SHARED_H
#define STEPMAP_DRAW_SHARED_H

#include "glsl_cpp.h"
#include "light_shared.h"

SHADER_NS_BEGIN

// Specialisation constants of draw_lighting.glsl (in draw.frag, or draw_vertex_lit.vert when the
// draw lights the vertices): the lights it is compiled for (passes/draw.h DrawLights).
// LIGHT_COUNT -1 is the general shader, which loops over DrawParams.lightCount lights of any type.
#define STEPMAP_DRAW_SPEC_LIGHT_COUNT 0
// 2 bits per light, light l in bits 2l and 2l + 1: its STEPMAP_LIGHT_* type.
#define STEPMAP_DRAW_SPEC_LIGHT_TYPES 1
// The material's shininess when it is a whole number from 1 to STEPMAP_DRAW_MAX_SPEC_SHININESS:
// the highlight's power is then a few multiplications (lavapipe's pow is an exp2(log2) pair per
// pixel); 0 reads DrawParams.material.w and calls pow.
#define STEPMAP_DRAW_SPEC_SHININESS 2
#define STEPMAP_DRAW_MAX_SPEC_SHININESS 511
// The screen-space technique (passes/screen_space.h): 1 makes draw.frag write the linear colour
// without the display look and, in alpha, the fragment's distance from the eye (world units); the
// draw then clears alpha to 0, so the blur tells the object's pixels from the background's.
#define STEPMAP_DRAW_SPEC_DEPTH_ALPHA 3

struct DrawParams {
    mat4 model;
    mat4 normalMatrix;     // inverse transpose of model (upper 3x3 used)
    mat4 viewProjection;
    vec4 eye;              // camera position, world
    ivec4 lightCount;      // x = lights for the specular reflection (0 to STEPMAP_MAX_LIGHTS)
    vec4 lightColour;      // rgb = what the subsurface radiance is lit by: sum of irradiance x colour (render/light_list.h)
    vec4 albedo;           // rgb = material colour, w = specular strength
    vec4 material;         // x = display gain (2^EV), y = STEPMAP_TONEMAP_* (Renderer::setDisplayLook), z unused, w = shininess
    // Per light, world space: xyz = the way a directional light travels (unit) or a point/spot
    // light's position, w = STEPMAP_LIGHT_* type.
    vec4 lightPlace[STEPMAP_MAX_LIGHTS];
    vec4 lightAxis[STEPMAP_MAX_LIGHTS];     // spot: xyz = axis (unit), w = cos(cone half-angle)
    vec4 lightRadiance[STEPMAP_MAX_LIGHTS]; // rgb = colour x intensity, w = spot: cos(half-angle - soft edge)
};

SHADER_NS_END

#ifdef __cplusplus
static_assert(sizeof(stepmap::shader::DrawParams) == 3 * 64 + 5 * 16 + 3 * 16 * STEPMAP_MAX_LIGHTS);
#endif

#endif
