#version 450
#extension GL_GOOGLE_include_directive : require
// fluence, convergence test, part 1: per workgroup the sums of r^2 and b^2 over the finest level's
// cells and channels, into partials[workgroup] (subgroupAdd, then the subgroups summed in order:
// one barrier instead of a shared-memory tree of seven, each a coroutine switch on lavapipe).
#extension GL_KHR_shader_subgroup_arithmetic : require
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
        float b = rhsAt(levelIndex(0, c, p));
        mine = vec2(r * r, b * b);
    }
    // One barrier: each subgroup's sum (subgroupAdd), then the first invocation adds the subgroups'.
    vec2 part = subgroupAdd(mine);
    if (subgroupElect()) sums[gl_SubgroupID] = part;
    barrier();
    if (gl_LocalInvocationIndex == 0u) {
        vec2 total = vec2(0.0);
        for (uint s = 0u; s < gl_NumSubgroups; ++s) total += sums[s];
        partials[gl_WorkGroupID.x] = total;
    }
}
