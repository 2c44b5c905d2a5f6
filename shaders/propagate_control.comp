#version 450
// propagate, between rounds: one thread. If the last round changed nothing the step map is final:
// zero the walks' indirect arguments so the remaining recorded rounds cost nothing.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(local_size_x = 1) in;
layout(std430, binding = 0) buffer Control { PropagateControl control; };

void main() {
    if (control.state.z != 0u) return;
    control.state.y += 1u;
    if (control.state.x == 0u) {
        control.state.z = 1u;
        control.argsX = uvec4(0u);
        control.argsY = uvec4(0u);
        control.argsZ = uvec4(0u);
    }
    control.state.x = 0u;
}
