#version 450
// draw: subsurface radiance x material colour x light, plus a plain specular reflection of
// every light so a front-lit object does not look flat. Output is linear; the tools encode sRGB for PNG.
#extension GL_GOOGLE_include_directive : require
#include "stepmap_shared.h"
#include "draw_shared.h"

layout(std140, binding = 0) uniform DrawBlock { DrawParams draw; };

layout(location = 0) in vec3 inRadiance;
layout(location = 1) in vec3 inNormal;
layout(location = 2) in vec3 inWorld;
layout(location = 0) out vec4 outColour;

void main() {
    vec3 n = normalize(inNormal);
    vec3 toEye = normalize(draw.eye.xyz - inWorld);
    if (dot(n, toEye) < 0.0) n = -n;
    // Schlick Fresnel for an index of about 1.5 (F0 = 0.04) keeps the highlight plausible.
    float fresnel = 0.04 + 0.96 * pow(1.0 - max(dot(n, toEye), 0.0), 5.0);
    vec3 reflected = vec3(0.0);
    for (int l = 0; l < draw.lightCount.x; ++l) {
        vec4 place = draw.lightPlace[l];
        vec3 radiance = draw.lightRadiance[l].rgb;
        vec3 toLight;
        if (int(place.w) == STEPMAP_LIGHT_DIRECTIONAL) {
            toLight = -place.xyz;
        } else {
            vec3 offset = place.xyz - inWorld;
            float d2 = max(dot(offset, offset), 1e-6);
            toLight = offset * inversesqrt(d2);
            radiance /= d2; // inverse-square falloff
            if (int(place.w) == STEPMAP_LIGHT_SPOT)
                radiance *= spotCone(dot(-toLight, draw.lightAxis[l].xyz), draw.lightAxis[l].w, draw.lightRadiance[l].w);
        }
        vec3 halfway = normalize(toLight + toEye);
        float nl = max(dot(n, toLight), 0.0);
        float spec = nl > 0.0 ? pow(max(dot(n, halfway), 0.0), draw.material.w) : 0.0;
        reflected += spec * radiance;
    }
    vec3 subsurface = inRadiance * draw.albedo.rgb * draw.lightColour.rgb;
    vec3 reflection = draw.albedo.w * fresnel * reflected * 8.0;
    outColour = vec4(subsurface + reflection, 1.0);
}
