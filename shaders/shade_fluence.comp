#version 450
// shade for the fluence method with its near-surface terms (fluence_shared.h; CPU:
// reference::fluenceShade): one thread per welded vertex. The diffusion's exitance at the vertex
// by the metaball gather of shade.comp (shade_gather.glsl), times the directional exit
// (2 + 3 cos_o) / 4, plus the single scattering marched along the view ray below the vertex:
//   L1 = T a sum_l w_l p_l (1/K) sum_k exp(-sigma_t lightDepth_l(y_k)),
// y_k = x - omega_o s_k (fluenceSingleDistance), counted while the sample's voxel is solid or it
// lies less than a voxel below the surface (s_k cos_o < h); lightDepth_l(y) trilinear over the
// solid voxels among the 8 around y (a sample with none adds 0). The vertex's normal is the sum of
// its render vertices' normals; cos_o <= 0 (the vertex faces away) adds no single scattering.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "fluence_common.glsl"

layout(local_size_x = STEPMAP_WG_LINEAR) in;

layout(std430, binding = 21) readonly buffer WeldedPositions { vec4 weldedPositions[]; };
layout(std430, binding = 22) writeonly buffer VertexRadiance { vec4 vertexRadiance[]; };
layout(std430, binding = 23) readonly buffer DrawNormals { float drawNormals[]; };
// Welded vertex w's render vertices: normalRefs[W + 1 + k] for k from normalRefs[w] to
// normalRefs[w + 1] (W the welded vertices).
layout(std430, binding = 24) readonly buffer NormalRefs { uint normalRefs[]; };
layout(std430, binding = 25) buffer Counters { GridCounters counters; };
layout(binding = 26, r32f) uniform readonly imageBuffer radianceTexels;

#define SHADE_RADIANCE radianceTexels
#define SHADE_RGB (CHANNELS == 3)
#include "shade_gather.glsl"

// Light l's depth at y: trilinear over the solid voxels among the 8 centres around y; false if
// none of them is solid.
bool depthAt(int l, vec3 y, uint voxels, out float depth) {
    vec3 f = (y - grid.origin.xyz) * grid.steps.w - 0.5;
    ivec3 base = ivec3(floor(f));
    vec3 t = f - vec3(base);
    float sum = 0.0, weight = 0.0;
    [[unroll]] for (int corner = 0; corner < 8; ++corner) {
        ivec3 o = ivec3(corner & 1, (corner >> 1) & 1, corner >> 2);
        ivec3 q = base + o;
        if (!inGrid(q)) continue;
        uint v = voxelIndex(q, grid.dims.xyz);
        if (!isSolid(v)) continue;
        vec3 w3 = mix(vec3(1.0) - t, t, vec3(o));
        float w = w3.x * w3.y * w3.z;
        sum += w * lightDepth[uint(l) * voxels + v];
        weight += w;
    }
    depth = weight > 0.0 ? sum / weight : 0.0;
    return weight > 0.0;
}

vec3 singleScattering(vec3 x, vec3 toEye, float cosO) {
    vec3 result = vec3(0.0);
    if (!(cosO > 0.0)) return result;
    float h = grid.origin.w;
    uint voxels = uint(grid.dims.x * grid.dims.y * grid.dims.z);
    ivec3 home = fluenceVoxelOf(x, grid.origin.xyz, grid.steps.w);
    float density = inGrid(home) && isSolid(voxelIndex(home, grid.dims.xyz)) ? densityAt(voxelIndex(home, grid.dims.xyz)) : 1.0;
    for (int l = 0; l < lightList.count.x; ++l) {
        vec3 travel;
        float weight = fluenceLightWeight(lightList.lights[l], x, travel);
        if (!(weight > 0.0)) continue;
        float phase = fluencePhase(params.phase.x, dot(travel, toEye));
        for (int c = 0; c < CHANNELS; ++c) {
            float sigmaT = params.extinction[c] * density;
            float sum = 0.0;
            for (int k = 0; k < STEPMAP_FLUENCE_SINGLE_SAMPLES; ++k) {
                float s = fluenceSingleDistance(k, sigmaT);
                vec3 y = x - toEye * s;
                ivec3 q = fluenceVoxelOf(y, grid.origin.xyz, grid.steps.w);
                bool solid = inGrid(q) && isSolid(voxelIndex(q, grid.dims.xyz));
                if (!solid && s * cosO >= h) break;
                float depth;
                if (depthAt(l, y, voxels, depth)) sum += exp(-params.extinction[c] * depth);
            }
            result[c] += weight * phase * sum / float(STEPMAP_FLUENCE_SINGLE_SAMPLES);
        }
    }
    vec3 albedo = (params.extinction.xyz - params.absorption.xyz) / params.extinction.xyz;
    return result * albedo * params.absorption.w;
}

void main() {
    uint i = gl_GlobalInvocationID.x;
    uint welded = uint(grid.counts.y);
    if (i >= welded) return;
    vec3 x = weldedPositions[i].xyz;
    vec3 diffuse;
    if (!shadeGather(x, diffuse)) {
        vertexRadiance[i] = vec4(0.0);
        atomicAdd(counters.voxels.w, 1u);
        return;
    }
    vec3 n = vec3(0.0);
    for (uint k = normalRefs[i]; k < normalRefs[i + 1u]; ++k) {
        uint r = normalRefs[welded + 1u + k];
        n += vec3(drawNormals[3u * r], drawNormals[3u * r + 1u], drawNormals[3u * r + 2u]);
    }
    vec3 toEye = normalize(push.eye.xyz - x);
    float nLength = length(n);
    float cosO = nLength > 0.0 ? dot(n / nLength, toEye) : 1.0;
    vec3 radiance = params.terms.z != 0 ? diffuse * fluenceExitFactor(cosO) : diffuse;
    if (params.terms.y != 0) radiance += singleScattering(x, toEye, cosO);
    if (CHANNELS == 1) radiance = radiance.xxx;
    vertexRadiance[i] = vec4(radiance, 1.0);
}
