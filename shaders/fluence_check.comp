#version 450
#extension GL_GOOGLE_include_directive : require
// fluence, convergence test, part 2 (one workgroup): the relative residual |r| / |b| from the norm's
// partial sums. push.value.z is 1 after a V-cycle (counted) and 0 before the first. Once the
// residual is at most the tolerance, or the cycles reach the hard cap, every indirect dispatch of
// the solve is set to no workgroups, so the cycles recorded after it do nothing.
#include "fluence_common.glsl"

layout(local_size_x = STEPMAP_FLUENCE_WG_CHECK) in;

shared vec2 sums[STEPMAP_FLUENCE_WG_CHECK];

void main() {
    uint lane = gl_LocalInvocationID.x;
    vec2 mine = vec2(0.0);
    for (uint k = lane; k < uint(params.levels.z); k += STEPMAP_FLUENCE_WG_CHECK) mine += partials[k];
    sums[lane] = mine;
    barrier();
    for (uint stride = STEPMAP_FLUENCE_WG_CHECK / 2; stride > 0u; stride /= 2u) {
        if (lane < stride) sums[lane] += sums[lane + stride];
        barrier();
    }
    if (lane != 0u) return;
    vec2 total = sums[0];
    float relative = total.y > 0.0 ? sqrt(total.x / total.y) : 0.0;
    if (push.value.z != 0u) control.state.x += 1u;
    else control.residual.w = relative;
    control.residual.xyz = vec3(relative, total.y, total.x);
    bool converged = relative <= params.extinction.w;
    bool capped = control.state.x >= uint(params.levels.y);
    if (converged || capped) {
        control.state.y = 1u;
        control.state.z = converged ? 0u : 1u;
        for (int s = 0; s < STEPMAP_FLUENCE_SLOTS; ++s) control.args[s] = uvec4(0u, 1u, 1u, 0u);
    }
}
