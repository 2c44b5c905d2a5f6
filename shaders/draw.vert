#version 450
// draw: the mesh with its per-vertex subsurface radiance (from shade), in world space.
#extension GL_GOOGLE_include_directive : require
#include "stepmap_shared.h"
#include "draw_shared.h"

layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inNormal;
// The radiance of the vertex's welded vertex, copied per render vertex by shade_draw.comp: a
// vertex attribute costs lavapipe far less than a storage-buffer fetch by weld id.
layout(location = 2) in vec3 inRadiance;

layout(std140, binding = 0) uniform DrawBlock { DrawParams draw; };

layout(location = 0) out vec3 outRadiance;
layout(location = 1) out vec3 outNormal;
layout(location = 2) out vec3 outWorld;

void main() {
    vec4 world = draw.model * vec4(inPosition, 1.0);
    gl_Position = draw.viewProjection * world;
    outWorld = world.xyz;
    outNormal = mat3(draw.normalMatrix) * inNormal;
    outRadiance = inRadiance;
}
