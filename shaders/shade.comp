#version 450
// shade (eq. 6, normalised): one thread per welded vertex. The radiance of the surface voxels
// around the vertex, weighted by the metaball kernel k = exp(-2 r / (sqrt3 h)). A vertex with no
// surface voxel in its 3x3x3 block looks in the 5x5x5 block; with none there it gets 0 and is
// counted as unshaded.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(local_size_x = STEPMAP_WG_LINEAR) in;

layout(std140, binding = 0) uniform GridBlock { GridParams grid; };
layout(std430, binding = 1) readonly buffer Positions { vec4 positions[]; };
layout(std430, binding = 2) readonly buffer Flags { uint flags[]; };
layout(std430, binding = 3) readonly buffer Radiance { float radiance[]; };
layout(std430, binding = 4) writeonly buffer VertexRadiance { vec4 vertexRadiance[]; };
layout(std430, binding = 5) buffer Counters { GridCounters counters; };

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= uint(grid.counts.y)) return;
    vec3 x = positions[i].xyz;
    ivec3 dims = grid.dims.xyz;
    uint count = uint(dims.x * dims.y * dims.z);
    precise vec3 f = (x - grid.origin.xyz) * grid.steps.w;
    ivec3 home = clamp(ivec3(floor(f)), ivec3(0), dims - 1);
    float kernelScale = -2.0 / (1.7320508 * grid.origin.w);
    vec3 sum = vec3(0.0);
    float weight = 0.0;
    for (int reach = 1; reach <= 2 && weight == 0.0; ++reach) {
        for (int dz = -reach; dz <= reach; ++dz)
            for (int dy = -reach; dy <= reach; ++dy)
                for (int dx = -reach; dx <= reach; ++dx) {
                    ivec3 p = home + ivec3(dx, dy, dz);
                    if (any(lessThan(p, ivec3(0))) || any(greaterThanEqual(p, dims))) continue;
                    uint v = voxelIndex(p, dims);
                    if ((flags[v] & STEPMAP_FLAG_SURFACE) == 0u) continue;
                    float k = exp(kernelScale * distance(voxelCentre(p, grid), x));
                    vec3 L = grid.counts.z == 3 ? vec3(radiance[v], radiance[count + v], radiance[2u * count + v])
                                                : vec3(radiance[v]);
                    sum += L * k;
                    weight += k;
                }
    }
    if (weight > 0.0) {
        vertexRadiance[i] = vec4(sum / weight, 1.0);
    } else {
        vertexRadiance[i] = vec4(0.0);
        atomicAdd(counters.voxels.w, 1u);
    }
}
