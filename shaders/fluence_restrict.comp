#version 450
#extension GL_GOOGLE_include_directive : require
// fluence, multigrid restriction: the residual of level push.value.x summed over each 2x2x2 block
// (P^T r) becomes the right-hand side of the next coarser level, whose unknowns start at 0. One
// thread per coarse cell and channel.
#include "fluence_common.glsl"

layout(local_size_x = STEPMAP_WG_LINEAR) in;

void main() {
    int fine = int(push.value.x), coarse = fine + 1;
    ivec4 cd = params.levelDims[coarse];
    uint item = gl_GlobalInvocationID.x;
    if (item >= uint(cd.w * CHANNELS)) return;
    int c = int(item / uint(cd.w));
    ivec3 P = cellOf(coarse, item % uint(cd.w));
    ivec3 fd = params.levelDims[fine].xyz;
    float r = 0.0;
    for (int dz = 0; dz < 2; ++dz)
        for (int dy = 0; dy < 2; ++dy)
            for (int dx = 0; dx < 2; ++dx) {
                ivec3 child = 2 * P + ivec3(dx, dy, dz);
                if (any(greaterThanEqual(child, fd))) continue;
                r += residualAt(fine, c, child);
            }
    uint i = levelIndex(coarse, c, P);
    rhs[i] = r;
    phi[i] = 0.0;
}
