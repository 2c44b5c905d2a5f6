#version 450
#extension GL_GOOGLE_include_directive : require
// fluence, step 1: the light's power deposited in the solid voxels (reference/fluence.h:
// fluenceSource), in up to three dispatches by MODE:
// - MODE_SHADOW: one thread per (x, y) column and light marches from each of the column's surface
//   voxels towards the light (surfaceShadow) and, with the unscattered share on, along the light
//   through the object (the chord, fluence_shared.h);
// - MODE_DEPTH (single scattering on): one thread per voxel and light, the light-depth volume at
//   the solid voxels (lightDepth, fluence_shared.h);
// - MODE_SOURCE: one thread per triangle: the triangle split into m x m sub-triangles, each
//   sub-triangle's centroid carrying its share of the power the lights bring through it (eq. 2's
//   s(t) max(0, -L.N) times T), dimmed by the object's own shadow (a march towards each light
//   through the solid voxels), less the share that crosses the object unscattered, and placed one
//   reduced mean free path inside along the inward normal.
// The sums are 64-bit fixed point, so they do not depend on the threads' order.
#extension GL_EXT_shader_atomic_int64 : require
#include "fluence_common.glsl"
#include "geometry.h"

layout(local_size_x = STEPMAP_WG_LINEAR) in;
#define MODE_SOURCE 0
#define MODE_SHADOW 1
#define MODE_DEPTH 2
layout(constant_id = 2) const int MODE = MODE_SOURCE;

vec3 loadCorner(int k) { return imageLoad(positions, int(imageLoad(indices, k).x)).xyz; }

// The density-weighted length of solid voxels from p towards the light (fluenceSource's march).
float shadowLength(vec3 p, vec3 toLight, float distance, float leastExtinction) {
    float h = grid.origin.w;
    float len = 0.0;
        // The solid surface voxels before the march first leaves the object are the staircase around
        // p; an interior voxel among them past the first sample means p is buried.
        bool leftObject = false;
    float staircase = 0.0;
    int maxSteps = grid.dims.x + grid.dims.y + grid.dims.z + 2;
    for (int k = 0; k < maxSteps; ++k) {
        float s = h * float(k + 1);
        if (s >= distance) break;
        ivec3 v = fluenceVoxelOf(fluenceMarchPoint(p, toLight, h, k), grid.origin.xyz, grid.steps.w);
        if (!inGrid(v)) break;
        uint i = voxelIndex(v, grid.dims.xyz);
        if (!isSolid(i)) {
            leftObject = true;
            continue;
        }
        if (!leftObject) {
            staircase += densityAt(i) * h;
            if (isSurface(i) || k == 0) continue;
            leftObject = true; // buried: the staircase's samples count too
            len = staircase;
            continue;
        }
        len += densityAt(i) * h;
        if (leastExtinction * len > STEPMAP_FLUENCE_SHADOW_LIMIT) break;
    }
    return len;
}

// The chord from surface voxel v's centre along the way the light travels (fluence_shared.h).
float chordLength(uint v, vec3 centre, vec3 travel, float leastExtinction) {
    float h = grid.origin.w;
    float len = densityAt(v) * h;
    int gap = 0;
    int maxSteps = grid.dims.x + grid.dims.y + grid.dims.z + 2;
    for (int k = 0; k < maxSteps; ++k) {
        ivec3 q = fluenceVoxelOf(fluenceMarchPoint(centre, travel, h, k), grid.origin.xyz, grid.steps.w);
        if (!inGrid(q)) break;
        uint i = voxelIndex(q, grid.dims.xyz);
        if (!isSolid(i)) {
            if (++gap == 2) break;
            continue;
        }
        gap = 0;
        len += densityAt(i) * h;
        if (leastExtinction * len > STEPMAP_FLUENCE_SHADOW_LIMIT) break;
    }
    return len;
}

// The light-depth volume at solid voxel v (fluence_shared.h).
float lightDepthAt(uint v, vec3 centre, vec3 toLight, float distance, float leastExtinction) {
    float h = grid.origin.w;
    float len = 0.5 * densityAt(v) * h;
    int maxSteps = grid.dims.x + grid.dims.y + grid.dims.z + 2;
    for (int k = 0; k < maxSteps; ++k) {
        if (h * float(k + 1) >= distance) break;
        ivec3 q = fluenceVoxelOf(fluenceMarchPoint(centre, toLight, h, k), grid.origin.xyz, grid.steps.w);
        if (!inGrid(q)) break;
        uint i = voxelIndex(q, grid.dims.xyz);
        if (!isSolid(i)) continue;
        len += densityAt(i) * h;
        if (leastExtinction * len > STEPMAP_FLUENCE_SHADOW_LIMIT) break;
    }
    return len;
}

void depthVolume(float leastExtinction) {
    uint voxels = uint(grid.dims.x * grid.dims.y * grid.dims.z);
    uint item = gl_GlobalInvocationID.x;
    if (item >= voxels * uint(lightList.count.x)) return;
    uint v = item % voxels;
    if (!isSolid(v)) return;
    int l = int(item / voxels);
    ivec3 p = ivec3(int(v) % grid.dims.x, (int(v) / grid.dims.x) % grid.dims.y, int(v) / (grid.dims.x * grid.dims.y));
    vec3 centre = voxelCentre(p, grid);
    float distance;
    vec3 toLight = fluenceTowardLight(lightList.lights[l].place, centre, distance);
    lightDepth[item] = lightDepthAt(v, centre, toLight, distance, leastExtinction);
}

// The shadow voxel of sample p (fluenceSource): the first surface voxel among the voxels of p,
// p - N h / 2 and p - N h; -1 if none.
int shadowVoxel(vec3 p, vec3 unitNormal) {
    for (int k = 0; k < 3; ++k) {
        ivec3 v = fluenceVoxelOf(fluenceShadowPoint(p, unitNormal, grid.origin.w, k), grid.origin.xyz, grid.steps.w);
        if (inGrid(v) && isSurface(voxelIndex(v, grid.dims.xyz))) return int(voxelIndex(v, grid.dims.xyz));
    }
    return -1;
}

void marchFromSurface(float leastExtinction) {
    uint slice = uint(grid.dims.x * grid.dims.y);
    uint item = gl_GlobalInvocationID.x;
    if (item >= slice * uint(lightList.count.x)) return;
    uint column = item % slice;
    int l = int(item / slice);
    uint voxels = slice * uint(grid.dims.z);
    uint words = uint(grid.dims.w);
    ivec3 xy = ivec3(int(column) % grid.dims.x, int(column) / grid.dims.x, 0);
    for (uint word = 0u; word < words; ++word) {
        uint bits = imageLoad(surfaceBitTexels, int(column * words + word)).x;
        while (bits != 0u) {
            int z = int(word) * 32 + findLSB(bits);
            bits &= bits - 1u;
            vec3 centre = voxelCentre(ivec3(xy.x, xy.y, z), grid);
            float distance;
            vec3 toLight = fluenceTowardLight(lightList.lights[l].place, centre, distance);
            uint v = column + slice * uint(z);
            surfaceShadow[uint(l) * voxels + v] = shadowLength(centre, toLight, distance, leastExtinction);
            if (params.terms.x != 0)
                surfaceShadow[uint(STEPMAP_MAX_LIGHTS + l) * voxels + v] = chordLength(v, centre, -toLight, leastExtinction);
        }
    }
}

// The voxel that takes a sample's power for channel c, or -1 (fluenceSource's deposit rule).
int depositVoxel(vec3 p, vec3 unitNormal, int c) {
    float h = grid.origin.w;
    ivec3 vp = fluenceVoxelOf(p, grid.origin.xyz, grid.steps.w);
    bool pSolid = inGrid(vp) && isSolid(voxelIndex(vp, grid.dims.xyz));
    float depth = 1.0 / (params.reducedExtinction[c] * (pSolid ? densityAt(voxelIndex(vp, grid.dims.xyz)) : 1.0));
    for (int candidate = 0; candidate < 3; ++candidate) {
        ivec3 v = fluenceVoxelOf(fluenceDepositPoint(p, unitNormal, depth, h, candidate), grid.origin.xyz, grid.steps.w);
        if (inGrid(v) && isSolid(voxelIndex(v, grid.dims.xyz))) return int(voxelIndex(v, grid.dims.xyz));
    }
    int best = -1;
    float bestDistance = 0.0;
    for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
                ivec3 v = vp + ivec3(dx, dy, dz);
                if (!inGrid(v) || !isSolid(voxelIndex(v, grid.dims.xyz))) continue;
                vec3 d = voxelCentre(v, grid) - p;
                float d2 = dot(d, d);
                if (best < 0 || d2 < bestDistance) {
                    best = int(voxelIndex(v, grid.dims.xyz));
                    bestDistance = d2;
                }
            }
    return best;
}

void main() {
    vec3 extinction = params.extinction.xyz;
    float leastExtinction = CHANNELS == 1 ? extinction.x : min(extinction.x, min(extinction.y, extinction.z));
    if (MODE == MODE_SHADOW) {
        marchFromSurface(leastExtinction);
        return;
    }
    if (MODE == MODE_DEPTH) {
        depthVolume(leastExtinction);
        return;
    }
    uint t = gl_GlobalInvocationID.x;
    if (t >= uint(grid.counts.x)) return;
    vec3 a = loadCorner(int(3u * t)), b = loadCorner(int(3u * t + 1u)), c = loadCorner(int(3u * t + 2u));
    vec3 n = crossPrecise(b - a, c - a);
    float nLength = length(n);
    if (!(nLength > 0.0)) return;
    float facing[STEPMAP_MAX_LIGHTS];
    bool lit = false;
    for (int l = 0; l < lightList.count.x; ++l) {
        facing[l] = litFacing(lightList.lights[l], a, b, c, n) * 0.5;
        lit = lit || facing[l] > 0.0;
    }
    if (!lit) return;
    vec3 unitNormal = n / nLength;
    float h = grid.origin.w;
    int m = fluenceSubdivisions(a, b, c, h);
    float share = params.absorption.w / float(m * m); // T / m^2
    uint voxels = uint(grid.dims.x * grid.dims.y * grid.dims.z);
    float fixedScale = STEPMAP_FLUENCE_FIXED_SCALE * grid.steps.w * grid.steps.w;
    for (int i = 0; i < m; ++i)
        for (int j = 0; i + j < m; ++j)
            for (int half_ = 0; half_ < 2; ++half_) {
                bool up = half_ == 0;
                if (!up && i + j > m - 2) continue;
                vec3 p = fluenceSamplePoint(a, b, c, m, i, j, up);
                vec3 power = vec3(0.0);
                int sv = shadowVoxel(p, unitNormal);
                for (int l = 0; l < lightList.count.x; ++l) {
                    if (!(facing[l] > 0.0)) continue;
                    float len;
                    if (sv >= 0) {
                        len = surfaceShadow[uint(l) * voxels + uint(sv)];
                    } else {
                        float distance;
                        vec3 toLight = fluenceTowardLight(lightList.lights[l].place, p, distance);
                        len = shadowLength(p, toLight, distance, leastExtinction);
                    }
                    vec3 share = exp(-extinction * len);
                    // The unscattered share crosses the object without feeding the diffusion.
                    if (params.terms.x != 0 && sv >= 0)
                        share *= vec3(1.0) - exp(-extinction * surfaceShadow[uint(STEPMAP_MAX_LIGHTS + l) * voxels + uint(sv)]);
                    power += facing[l] * share;
                }
                power *= share;
                for (int ch = 0; ch < CHANNELS; ++ch) {
                    if (!(power[ch] > 0.0)) continue;
                    int v = depositVoxel(p, unitNormal, ch);
                    if (v < 0) {
                        atomicAdd(control.state.w, 1u);
                        continue;
                    }
                    atomicAdd(source[uint(ch) * voxels + uint(v)], uint64_t(floor(power[ch] * fixedScale + 0.5)));
                }
            }
}
