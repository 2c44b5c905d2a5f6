#version 450
// propagate (eq. 3): the step map as row walks. One thread owns one row of voxels along an axis and
// walks it forwards, then backwards, relaxing each voxel from the 9 voxels of the previous slice:
// w(v) = min(w(v), w(u) + cost(v) * R(u, v)). Three walks (x, y, z) cover all 26 neighbours; a
// round of them repeats until nothing changes, which is the exact multi-source shortest path.
// Values only decrease, so reading a neighbour another thread is updating is harmless.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(local_size_x = STEPMAP_WG_ROWS_X, local_size_y = STEPMAP_WG_ROWS_Y) in;
layout(constant_id = 0) const bool HETEROGENEOUS = false;

layout(std140, binding = 0) uniform GridBlock { GridParams grid; };
layout(std430, binding = 1) readonly buffer Flags { uint flags[]; };
layout(std430, binding = 2) readonly buffer Cost { float cost[]; };
layout(std430, binding = 3) coherent buffer StepMap { float w[]; };
layout(std430, binding = 4) buffer Control { PropagateControl control; };
layout(push_constant) uniform Push { ChannelPush push; };

// The walk's axis comes as a push constant (push.value.z): Mesa 22's lavapipe mis-evaluates
// vector-valued specialization-constant selects.
int walkAxis() { return int(push.value.z); }
ivec3 axisU() { return walkAxis() == 0 ? ivec3(0, 1, 0) : ivec3(1, 0, 0); }
ivec3 axisV() { return walkAxis() == 2 ? ivec3(0, 1, 0) : ivec3(0, 0, 1); }
ivec3 axisW() { return walkAxis() == 0 ? ivec3(1, 0, 0) : (walkAxis() == 1 ? ivec3(0, 1, 0) : ivec3(0, 0, 1)); }

int idot(ivec3 a, ivec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

uint base;

float homogeneousCost() {
    uint c = push.value.x;
    return c == 0u ? grid.medium.y : (c == 1u ? grid.medium.z : grid.medium.w);
}
float cutoff;

// w of voxel p if it may spread light (below the cutoff), else +inf. Out-of-grid: +inf.
float source(ivec3 p) {
    if (any(lessThan(p, ivec3(0))) || any(greaterThanEqual(p, grid.dims.xyz))) return uintBitsToFloat(0x7f800000u);
    float value = w[base + voxelIndex(p, grid.dims.xyz)];
    return value < cutoff ? value : uintBitsToFloat(0x7f800000u);
}

// Relax voxel p from the slice at p - step * axis. `prev` is the same-row neighbour's value.
bool relax(ivec3 p, int step, float prev, inout float current, uint index) {
    ivec3 du = axisU(), dv = axisV();
    ivec3 q = p - step * axisW();
    float c = HETEROGENEOUS ? cost[base + index] : homogeneousCost();
    precise float face = c * grid.steps.x;
    precise float edge = c * grid.steps.y;
    precise float corner = c * grid.steps.z;
    float best = current;
    float p0 = prev < cutoff ? prev : uintBitsToFloat(0x7f800000u);
    precise float cand = p0 + face;
    best = min(best, cand);
    float e0 = source(q + du), e1 = source(q - du), e2 = source(q + dv), e3 = source(q - dv);
    precise float ce0 = e0 + edge;
    precise float ce1 = e1 + edge;
    precise float ce2 = e2 + edge;
    precise float ce3 = e3 + edge;
    best = min(best, min(min(ce0, ce1), min(ce2, ce3)));
    float k0 = source(q + du + dv), k1 = source(q + du - dv), k2 = source(q - du + dv), k3 = source(q - du - dv);
    precise float ck0 = k0 + corner;
    precise float ck1 = k1 + corner;
    precise float ck2 = k2 + corner;
    precise float ck3 = k3 + corner;
    best = min(best, min(min(ck0, ck1), min(ck2, ck3)));
    if (best < current) {
        current = best;
        w[base + index] = best;
        return true;
    }
    return false;
}

void main() {
    ivec3 dims = grid.dims.xyz;
    ivec3 du = axisU(), dv = axisV(), dw = axisW();
    int nu = idot(dims, du), nv = idot(dims, dv), nw = idot(dims, dw);
    int u = int(gl_GlobalInvocationID.x), v = int(gl_GlobalInvocationID.y);
    if (u >= nu || v >= nv) return;
    base = push.value.x * push.value.y;
    cutoff = grid.medium.x;
    ivec3 rowStart = u * du + v * dv;
    bool changed = false;
    // Forward walk.
    float prev = w[base + voxelIndex(rowStart, dims)];
    for (int i = 1; i < nw; ++i) {
        ivec3 p = rowStart + i * dw;
        uint index = voxelIndex(p, dims);
        float current = w[base + index];
        if ((flags[index] & STEPMAP_FLAG_SOLID) != 0u) changed = relax(p, 1, prev, current, index) || changed;
        prev = current;
    }
    // Backward walk.
    prev = w[base + voxelIndex(rowStart + (nw - 1) * dw, dims)];
    for (int i = nw - 2; i >= 0; --i) {
        ivec3 p = rowStart + i * dw;
        uint index = voxelIndex(p, dims);
        float current = w[base + index];
        if ((flags[index] & STEPMAP_FLAG_SOLID) != 0u) changed = relax(p, -1, prev, current, index) || changed;
        prev = current;
    }
    if (changed) atomicOr(control.state.x, 1u);
}
