#version 450
// Several step maps (multi_shared.h): the sources of each map, before propagation. One thread per
// voxel. Mode "clusters": the light pass's sources a go to the map of their cluster
// (sourceCluster), +inf to the others, and each source adds its fixed-point exp(-a) to its
// cluster's share sum. Mode "light": this light's own eq. (2) sums (light_accumulate.comp run
// with this light alone) become a = -ln(e T) as in light_sources.comp, written to its map.
// Every map is written in all colour channels.
#extension GL_GOOGLE_include_directive : require
#extension GL_ARB_gpu_shader_int64 : require
#extension GL_EXT_shader_atomic_int64 : require
#include "common.glsl"
#include "multi_shared.h"

layout(local_size_x = STEPMAP_WG_LINEAR) in;

layout(std140, binding = 0) uniform GridBlock { GridParams grid; };
layout(std430, binding = 1) readonly buffer Flags { uint flags[]; };
layout(std430, binding = 2) readonly buffer SourceDepth { float a[]; };
layout(std430, binding = 3) readonly buffer Accum { uvec4 accum[]; }; // light mode: this light's sums
layout(std430, binding = 4) writeonly buffer StepMap { float w[]; };
layout(std430, binding = 5) buffer Shares { uint64_t shareSums[]; };
layout(std430, binding = 6) writeonly buffer MapSources { float mapSources[]; }; // a per map and voxel (readGrid)
layout(push_constant) uniform Push { MultiPush push; };

float fixedToFloat(uint lo, uint hi) { return float(hi) * 4294967296.0 + float(lo); }

void main() {
    uint v = gl_GlobalInvocationID.x;
    ivec3 dims = grid.dims.xyz;
    uint count = uint(dims.x * dims.y * dims.z);
    if (v >= count) return;
    const float inf = uintBitsToFloat(0x7f800000u);
    uint maps = push.mode.z, channels = push.mode.w;
    if (push.mode.x == STEPMAP_MULTI_LIGHT) {
        float depth = inf;
        if ((flags[v] & STEPMAP_FLAG_SURFACE) != 0u) {
            uvec4 s = accum[v];
            float area = fixedToFloat(s.z, s.w);
            float lambert = fixedToFloat(s.x, s.y);
            float eT = area > 0.0 ? (lambert / area) * grid.light.w : 0.0;
            if (eT > 0.0) depth = -log(eT);
        }
        uint map = push.mode.y;
        mapSources[map * count + v] = depth;
        for (uint c = 0u; c < channels; ++c) w[(map * channels + c) * count + v] = depth;
        return;
    }
    float depth = a[v];
    int cluster = -1;
    if (depth < inf) {
        ivec3 p = ivec3(int(v % uint(dims.x)), int((v / uint(dims.x)) % uint(dims.y)), int(v / uint(dims.x * dims.y)));
        cluster = sourceCluster(p, dims, push.tangent.xyz, push.bitangent.xyz, int(maps));
        precise float scaled = exp(-depth) * float(STEPMAP_MULTI_FIXED_SCALE);
        atomicAdd(shareSums[cluster], uint64_t(floor(scaled + 0.5)));
    }
    for (uint k = 0u; k < maps; ++k) {
        float value = int(k) == cluster ? depth : inf;
        mapSources[k * count + v] = value;
        for (uint c = 0u; c < channels; ++c) w[(k * channels + c) * count + v] = value;
    }
}
