// Helpers shared by the compute shaders.
#extension GL_GOOGLE_include_directive : require

#include "stepmap_shared.h"

uint voxelIndex(ivec3 p, ivec3 dims) { return uint(p.x + dims.x * (p.y + dims.y * p.z)); }

// Same float operations as GridSpec::center: origin + (i + 0.5) * h.
vec3 voxelCentre(ivec3 p, GridParams g) {
    precise vec3 c = g.origin.xyz + (vec3(p) + 0.5) * g.origin.w;
    return c;
}
