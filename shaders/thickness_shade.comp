#version 450
// thickness, step 2: one thread per render vertex (the draw's positions and normals, which the
// deform pass moves): the light depth maps give the object's thickness along each light in front of
// the vertex, and thicknessRadiance the light leaving it: the lit face's diffuse reflectance or
// the slab's transmittance, summed over the lights. As reference::thicknessShade.
#extension GL_GOOGLE_include_directive : require
#include "stepmap_shared.h"
#include "thickness_shared.h"

layout(local_size_x = STEPMAP_WG_LINEAR) in;
// false: the lit face's reflectance alone (the screen-space technique's irradiance pass).
layout(constant_id = 0) const bool TRANSMIT = true;

layout(std140, binding = 0) uniform ThicknessBlock { ThicknessParams params; };
layout(std140, binding = 1) uniform LightBlock { LightList lights; };
layout(std430, binding = 2) readonly buffer Positions { float positions[]; };
layout(std430, binding = 3) readonly buffer Normals { float normals[]; };
layout(std430, binding = 4) readonly buffer Maps { uint maps[]; };
layout(std430, binding = 5) writeonly buffer Radiance { vec4 radiance[]; };

// The map's depth at texel (ix, iy) of light l; -1 outside the map or where no face is.
float mapDepth(int l, int ix, int iy) {
    int size = params.counts.x;
    if (ix < 0 || iy < 0 || ix >= size || iy >= size) return -1.0;
    uint v = maps[uint(l) * uint(size) * uint(size) + uint(iy) * uint(size) + uint(ix)];
    return v == STEPMAP_THICKNESS_EMPTY ? -1.0 : uintBitsToFloat(v);
}

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= uint(params.counts.w)) return;
    vec3 p = vec3(positions[3 * i], positions[3 * i + 1], positions[3 * i + 2]);
    vec3 n = vec3(normals[3 * i], normals[3 * i + 1], normals[3 * i + 2]);
    float len = length(n);
    n = len > 0.0 ? n / len : vec3(0.0);
    float size = float(params.counts.x);
    vec3 sum = vec3(0.0);
    for (int l = 0; l < params.counts.y; ++l) {
        vec4 m = thicknessMapPoint(params.mapOrigin[l], params.mapU[l], params.mapV[l], params.mapW[l], size, p);
        float front = -1.0;
        if (m.w != 0.0) {
            ivec2 texel = ivec2(floor(clamp(m.xy, vec2(-2.0), vec2(size + 2.0))));
            front = mapDepth(l, texel.x, texel.y);
            // A vertex on the silhouette may fall just outside the faces the map holds: the nearest
            // face of the 3x3 texels around it.
            if (front < 0.0)
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) {
                        float f = mapDepth(l, texel.x + dx, texel.y + dy);
                        if (f >= 0.0 && (front < 0.0 || f < front)) front = f;
                    }
        }
        float texelSize = thicknessTexelSize(params.mapOrigin[l], params.mapU[l], params.mapW[l], size, p);
        sum += thicknessRadiance(lights.lights[l], p, n, m.z, front, texelSize, params.absorption.xyz, params.reducedExtinction.xyz,
                                 params.reducedExtinction.w, params.absorption.w, TRANSMIT);
    }
    radiance[i] = vec4(sum, 1.0);
}
