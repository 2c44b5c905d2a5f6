#version 450
// voxelize, step 2: one thread per voxel. Solid from the parity bits; surface = solid with fewer
// than 6 solid face neighbours. Heterogeneous media also get their per-voxel step cost here.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(local_size_x = STEPMAP_WG_LINEAR) in;
layout(constant_id = 0) const bool HETEROGENEOUS = false;

layout(std140, binding = 0) uniform GridBlock { GridParams grid; };
layout(std430, binding = 1) readonly buffer ColumnBits { uint columnBits[]; };
layout(std430, binding = 2) writeonly buffer Flags { uint flags[]; };
layout(std430, binding = 3) buffer Counters { GridCounters counters; };
layout(std430, binding = 4) readonly buffer Density { float density[]; };
layout(std430, binding = 5) writeonly buffer Cost { float cost[]; };

bool solidAt(ivec3 p) {
    if (any(lessThan(p, ivec3(0))) || any(greaterThanEqual(p, grid.dims.xyz))) return false;
    uint word = columnBits[uint(p.x + grid.dims.x * p.y) * uint(grid.dims.w) + (uint(p.z) >> 5u)];
    return ((word >> (uint(p.z) & 31u)) & 1u) != 0u;
}

float densityAt(vec3 p) {
    // Trilinear, clamped to the box edges: same operations as reference::sampleDensity.
    ivec3 n = grid.densityDims.xyz;
    vec3 size = grid.densityMax.xyz - grid.densityMin.xyz;
    vec3 f = clamp((p - grid.densityMin.xyz) / size, 0.0, 1.0) * vec3(n - 1);
    ivec3 i0 = min(ivec3(floor(f)), n - 2);
    i0 = max(i0, ivec3(0));
    vec3 t = f - vec3(i0);
    ivec3 i1 = min(i0 + 1, n - 1);
    float c000 = density[i0.x + n.x * (i0.y + n.y * i0.z)], c100 = density[i1.x + n.x * (i0.y + n.y * i0.z)];
    float c010 = density[i0.x + n.x * (i1.y + n.y * i0.z)], c110 = density[i1.x + n.x * (i1.y + n.y * i0.z)];
    float c001 = density[i0.x + n.x * (i0.y + n.y * i1.z)], c101 = density[i1.x + n.x * (i0.y + n.y * i1.z)];
    float c011 = density[i0.x + n.x * (i1.y + n.y * i1.z)], c111 = density[i1.x + n.x * (i1.y + n.y * i1.z)];
    float c00 = mix(c000, c100, t.x), c10 = mix(c010, c110, t.x), c01 = mix(c001, c101, t.x), c11 = mix(c011, c111, t.x);
    return mix(mix(c00, c10, t.y), mix(c01, c11, t.y), t.z);
}

void main() {
    uint v = gl_GlobalInvocationID.x;
    ivec3 dims = grid.dims.xyz;
    uint count = uint(dims.x * dims.y * dims.z);
    if (v >= count) return;
    ivec3 p = ivec3(int(v) % dims.x, (int(v) / dims.x) % dims.y, int(v) / (dims.x * dims.y));
    bool solid = solidAt(p);
    bool surface = solid && !(solidAt(p + ivec3(1, 0, 0)) && solidAt(p - ivec3(1, 0, 0)) && solidAt(p + ivec3(0, 1, 0)) &&
                              solidAt(p - ivec3(0, 1, 0)) && solidAt(p + ivec3(0, 0, 1)) && solidAt(p - ivec3(0, 0, 1)));
    flags[v] = (solid ? STEPMAP_FLAG_SOLID : 0u) | (surface ? STEPMAP_FLAG_SURFACE : 0u);
    if (solid) atomicAdd(counters.voxels.x, 1u);
    if (surface) atomicAdd(counters.voxels.y, 1u);
    if (HETEROGENEOUS) {
        float d = solid ? densityAt(voxelCentre(p, grid)) : 0.0;
        for (int c = 0; c < grid.counts.z; ++c) cost[uint(c) * count + v] = grid.medium[1 + c] * d;
    }
}
