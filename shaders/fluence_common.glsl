// The bindings every fluence step shares (passes/fluence.h binds them all, in this order), and
// the small helpers they use. fluence_shared.h describes the discrete system.
#extension GL_GOOGLE_include_directive : require
#extension GL_ARB_gpu_shader_int64 : require
#include "common.glsl"
#include "fluence_shared.h"
#include "light_shared.h"

layout(constant_id = 0) const int CHANNELS = 1;
layout(constant_id = 1) const bool HETEROGENEOUS = false;

layout(std140, binding = 0) uniform GridBlock { GridParams grid; };
layout(std140, binding = 1) uniform FluenceBlock { FluenceParams params; };
layout(std430, binding = 2) readonly buffer Flags { uint flags[]; };
// Heterogeneous media: the step cost voxelize wrote, (sigma_s + sigma_a) / (4 pi) * density per
// voxel and channel; the density is channel 0's value over grid.medium.y.
layout(std430, binding = 3) readonly buffer Cost { float cost[]; };
layout(std430, binding = 4) buffer Source { uint64_t source[]; };       // P_i as fixed point, per voxel and channel
layout(std430, binding = 5) buffer Matrix { vec4 matrix[]; };           // all levels: diag, off to +x, +y, +z
layout(std430, binding = 6) buffer Phi { float phi[]; };                // all levels: the unknowns (level 0: the fluence)
layout(std430, binding = 7) buffer Rhs { float rhs[]; };                // all levels: the right-hand sides
layout(std430, binding = 8) buffer Control { FluenceControl control; };
layout(std430, binding = 9) buffer Partials { vec2 partials[]; };       // the norm's per-workgroup sums of r^2 and b^2
layout(std430, binding = 10) buffer Radiance { float radiance[]; };
layout(binding = 11, rgba32f) uniform readonly imageBuffer positions;
layout(binding = 12, r32ui) uniform readonly uimageBuffer indices;
layout(std140, binding = 13) uniform LightBlock { LightList lightList; };
layout(binding = 14, r32ui) uniform readonly uimageBuffer surfaceBitTexels;
layout(std430, binding = 15) buffer SurfaceShadow { float surfaceShadow[]; }; // per light and voxel: the march from a surface voxel's centre
layout(binding = 16, r32ui) uniform readonly uimageBuffer flagTexels;   // the flags again: lavapipe gathers a texel load for all lanes at once
// The multigrid's arrays again, for reading (lavapipe gathers a texel load for all lanes at once;
// an SSBO read is a loop over the lanes). Every step writes through the SSBOs above and reads
// through these only cells no invocation of the same dispatch writes (or its own, before writing).
layout(binding = 17, rgba32f) uniform readonly imageBuffer matrixTexels;
layout(binding = 18, r32f) uniform readonly imageBuffer phiTexels;
layout(binding = 19, r32f) uniform readonly imageBuffer rhsTexels;
// The near-surface terms (fluence_shared.h): the light-depth volume, per light and voxel (written
// at the solid voxels only), and after the lights' self-shadows in SurfaceShadow, STEPMAP_MAX_LIGHTS
// planes on, each surface voxel's chord.
layout(std430, binding = 20) buffer LightDepth { float lightDepth[]; };
layout(push_constant) uniform Push { FluencePush push; };
vec4 matrixAt(uint i) { return imageLoad(matrixTexels, int(i)); }
float phiAt(uint i) { return imageLoad(phiTexels, int(i)).x; }
float rhsAt(uint i) { return imageLoad(rhsTexels, int(i)).x; }

bool isSolid(uint v) { return (imageLoad(flagTexels, int(v)).x & STEPMAP_FLAG_SOLID) != 0u; }
bool isSurface(uint v) { return (imageLoad(flagTexels, int(v)).x & STEPMAP_FLAG_SURFACE) != 0u; }
float densityAt(uint v) { return HETEROGENEOUS ? max(cost[v] / grid.medium.y, STEPMAP_FLUENCE_MIN_DENSITY) : 1.0; }
bool inGrid(ivec3 p) { return all(greaterThanEqual(p, ivec3(0))) && all(lessThan(p, grid.dims.xyz)); }
float diffusionAt(uint v, int c) { return 1.0 / (3.0 * params.reducedExtinction[c] * densityAt(v)); }

// Level l's cell (x, y, z) of channel c in the all-levels arrays.
uint levelIndex(int l, int c, ivec3 p) {
    ivec4 d = params.levelDims[l];
    return params.levelFirst[l].x * uint(CHANNELS) + uint(c) * uint(d.w) + uint(p.x + d.x * (p.y + d.y * p.z));
}
ivec3 cellOf(int l, uint cell) {
    ivec4 d = params.levelDims[l];
    return ivec3(int(cell) % d.x, (int(cell) / d.x) % d.y, int(cell) / (d.x * d.y));
}

// r_i = b_i - (A phi)_i at level l (0 where the cell is not in the system).
float residualAt(int l, int c, ivec3 p) {
    uint i = levelIndex(l, c, p);
    vec4 row = matrixAt(i);
    if (row.x == 0.0) return 0.0;
    ivec3 d = params.levelDims[l].xyz;
    uint sy = uint(d.x), sz = uint(d.x * d.y);
    float r = rhsAt(i) - row.x * phiAt(i);
    if (p.x + 1 < d.x) r -= row.y * phiAt(i + 1u);
    if (p.x > 0) r -= matrixAt(i - 1u).y * phiAt(i - 1u);
    if (p.y + 1 < d.y) r -= row.z * phiAt(i + sy);
    if (p.y > 0) r -= matrixAt(i - sy).z * phiAt(i - sy);
    if (p.z + 1 < d.z) r -= row.w * phiAt(i + sz);
    if (p.z > 0) r -= matrixAt(i - sz).w * phiAt(i - sz);
    return r;
}
