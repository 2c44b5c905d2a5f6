#version 450
#extension GL_GOOGLE_include_directive : require
// fluence, multigrid prolongation: every cell of level push.value.x in the system adds its coarse
// parent's correction (P piecewise constant). One thread per cell and channel.
#include "fluence_common.glsl"

layout(local_size_x = STEPMAP_WG_LINEAR) in;

void main() {
    int fine = int(push.value.x);
    ivec4 fd = params.levelDims[fine];
    uint item = gl_GlobalInvocationID.x;
    if (item >= uint(fd.w * CHANNELS)) return;
    int c = int(item / uint(fd.w));
    ivec3 p = cellOf(fine, item % uint(fd.w));
    uint i = levelIndex(fine, c, p);
    if (matrixAt(i).x == 0.0) return;
    phi[i] = phiAt(i) + phiAt(levelIndex(fine + 1, c, p / 2));
}
