#version 450
#extension GL_GOOGLE_include_directive : require
// fluence, convergence test, part 1: per workgroup the sums of r^2 and b^2 over the finest level's
// cells and channels, into partials[workgroup].
#include "fluence_common.glsl"

layout(local_size_x = STEPMAP_WG_LINEAR) in;

shared vec2 sums[STEPMAP_WG_LINEAR];

void main() {
    ivec4 d = params.levelDims[0];
    uint item = gl_GlobalInvocationID.x;
    vec2 mine = vec2(0.0);
    if (item < uint(d.w * CHANNELS)) {
        int c = int(item / uint(d.w));
        ivec3 p = cellOf(0, item % uint(d.w));
        float r = residualAt(0, c, p);
        float b = rhs[levelIndex(0, c, p)];
        mine = vec2(r * r, b * b);
    }
    uint lane = gl_LocalInvocationID.x;
    sums[lane] = mine;
    barrier();
    for (uint stride = STEPMAP_WG_LINEAR / 2; stride > 0u; stride /= 2u) {
        if (lane < stride) sums[lane] += sums[lane + stride];
        barrier();
    }
    if (lane == 0u) partials[gl_WorkGroupID.x] = sums[0];
}
