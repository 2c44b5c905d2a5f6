#version 450
// screen-space, the separable blur (Jimenez et al. 2015): one thread per pixel. The horizontal
// pass reads the draw's colour (linear, the eye distance in alpha, 0 on the background) and writes
// the blurred row into `horizontal`; the vertical pass reads that and writes the colour image, with
// the display look applied and alpha 1. Each tap sits at a fixed world offset from the pixel,
// turned into pixels by the pixel's distance from the eye, and is weighted by the diffusion
// profile's marginal (ScreenSpaceParams); screenSpaceTap keeps it from crossing silhouettes.
// As reference::screenSpaceBlur.
#extension GL_GOOGLE_include_directive : require
#include "screen_space_shared.h"
#include "tonemap_shared.h"

layout(local_size_x = STEPMAP_SS_WG, local_size_y = STEPMAP_SS_WG) in;
layout(constant_id = STEPMAP_SS_SPEC_VERTICAL) const bool VERTICAL = false;

layout(std140, binding = 0) uniform Params { ScreenSpaceParams params; };
layout(binding = 1, rgba16f) uniform image2D colour;
layout(std430, binding = 2) buffer Horizontal { vec4 horizontal[]; };

vec4 fetch(ivec2 p) {
    if (VERTICAL) return horizontal[p.y * params.size.x + p.x];
    return imageLoad(colour, p);
}

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (p.x >= params.size.x || p.y >= params.size.y) return;
    vec4 centre = fetch(p);
    vec3 sum = centre.rgb;
    if (centre.a > 0.0) {
        sum = vec3(0.0);
        float pixelsPerUnit = params.projection.x / centre.a;
        for (int i = 0; i < params.size.z; ++i) {
            vec4 tap = params.taps[i];
            int offset = int(floor(tap.w * pixelsPerUnit + 0.5));
            ivec2 q = VERTICAL ? ivec2(p.x, p.y + offset) : ivec2(p.x + offset, p.y);
            vec4 s = vec4(0.0);
            if (q.x >= 0 && q.y >= 0 && q.x < params.size.x && q.y < params.size.y) s = fetch(q);
            sum += tap.xyz * screenSpaceTap(s.rgb, s.a, centre.rgb, centre.a, params.projection.y);
        }
    }
    if (VERTICAL) {
        vec3 shown = centre.a > 0.0 ? displayColour(sum, params.projection.z, int(params.projection.w)) : sum;
        imageStore(colour, p, vec4(shown, 1.0));
    } else {
        horizontal[p.y * params.size.x + p.x] = vec4(sum, centre.a);
    }
}
