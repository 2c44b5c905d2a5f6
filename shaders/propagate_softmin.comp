#version 450
// Soft-min propagation (softmin_shared.h), run after the exact step map. Mode "sweep": one thread
// per voxel and channel recomputes s(v) from its forward neighbours' current s, in place, and
// flags the sweep if it lowered s(v) (s only decreases from w*, towards the DAG's one solution).
// Mode "control", one thread: after a sweep that lowered nothing, empties the next sweeps' dispatch.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "softmin_shared.h"

layout(local_size_x = STEPMAP_WG_LINEAR) in;
layout(constant_id = 0) const bool HETEROGENEOUS = false;

layout(std140, binding = 0) uniform GridBlock { GridParams grid; };
layout(std430, binding = 1) readonly buffer Cost { float cost[]; };
layout(std430, binding = 2) readonly buffer SourceDepth { float a[]; };
layout(std430, binding = 3) readonly buffer StepMap { float hard[]; }; // w*, the exact step map
layout(std430, binding = 4) buffer SoftMap { float soft[]; };
layout(std430, binding = 5) buffer Control { SoftminControl control; };
layout(push_constant) uniform Push { SoftminPush push; };

void main() {
    if (push.value.x == STEPMAP_SOFTMIN_CONTROL) {
        if (gl_GlobalInvocationID.x != 0u) return;
        if (control.dispatch.w == 0u) {
            control.dispatch.x = 0u;
        } else {
            control.dispatch.w = 0u;
            control.state.x += 1u;
        }
        return;
    }
    uint count = push.value.y;
    uint i = gl_GlobalInvocationID.x;
    if (i >= count * push.value.z) return;
    float own = hard[i];
    if (!(own < grid.medium.x)) return; // at or past the cutoff: keeps w*
    uint channel = i / count;
    uint v = i - channel * count;
    uint base = channel * count;
    float costPerUnit = HETEROGENEOUS ? cost[i] : (channel == 0u ? grid.medium.y : (channel == 1u ? grid.medium.z : grid.medium.w));
    float faceStep = costPerUnit * grid.steps.x;   // eq. (3) rounding: fl(cost(v) * R)
    float edgeStep = costPerUnit * grid.steps.y;
    float cornerStep = costPerUnit * grid.steps.z;
    // Forward: w*(u) at least half a face step below w*(v). The shortest path's predecessor is a
    // whole step below; the margin keeps exact ties (voxels along a lit face) out of the comparison.
    float forwardBelow = own - 0.5 * faceStep;
    float invTau = push.params.x;
    ivec3 dims = grid.dims.xyz;
    int x = int(v % uint(dims.x));
    int y = int((v / uint(dims.x)) % uint(dims.y));
    int z = int(v / uint(dims.x * dims.y));
    float m = uintBitsToFloat(0x7f800000u), sum = 0.0;
    float source = a[v];
    if (source < m) softminAdd(m, sum, source, invTau);
    for (int dz = -1; dz <= 1; ++dz) {
        if (z + dz < 0 || z + dz >= dims.z) continue;
        for (int dy = -1; dy <= 1; ++dy) {
            if (y + dy < 0 || y + dy >= dims.y) continue;
            for (int dx = -1; dx <= 1; ++dx) {
                if (x + dx < 0 || x + dx >= dims.x) continue;
                int moved = abs(dx) + abs(dy) + abs(dz);
                if (moved == 0) continue;
                uint u = base + uint(x + dx + dims.x * (y + dy + dims.y * (z + dz)));
                if (!(hard[u] < forwardBelow)) continue; // not a forward neighbour
                float step = moved == 1 ? faceStep : (moved == 2 ? edgeStep : cornerStep);
                softminAdd(m, sum, soft[u] + step, invTau);
            }
        }
    }
    float result = min(softminResult(m, sum, push.params.y), own);
    if (result < soft[i]) {
        soft[i] = result;
        control.dispatch.w = 1u;
    }
}
