#version 450
// shade (eq. 6, normalised): one thread per welded vertex. The radiance of the surface voxels
// around the vertex, weighted by the metaball kernel k = exp(-2 r / (sqrt3 h)). A vertex with no
// surface voxel in its 3x3x3 block looks in the 5x5x5 block; with none there it gets 0 and is
// counted as unshaded. Sums run dz, dy, dx (z outermost), as in reference::shade.
//
// lavapipe runs both sides of every branch, so the 3x3x3 block is unrolled straight-line code
// with clamped indices and a validity flag instead of bounds checks, the colour channels are a
// specialization constant, and the rare 5x5x5 fallback is a loop that no lane enters unless
// some vertex needs it.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "common.glsl"

layout(local_size_x = STEPMAP_WG_LINEAR) in;
layout(constant_id = 0) const bool RGB = false;

layout(std140, binding = 0) uniform GridBlock { GridParams grid; };
layout(std430, binding = 1) readonly buffer Positions { vec4 positions[]; };
// Radiance as a texel buffer (FrameResources radianceTexels): lavapipe gathers a texel load for
// all lanes at once. Its sign bit marks the voxels that are not surface voxels (radiance.comp), so
// one load per voxel tells both.
layout(binding = 2, r32f) uniform readonly imageBuffer radiance;
layout(std430, binding = 3) writeonly buffer VertexRadiance { vec4 vertexRadiance[]; };
layout(std430, binding = 4) buffer Counters { GridCounters counters; };

void gather(ivec3 p, bool inside, vec3 x, float kernelScale, uint count, inout vec3 sum, inout float weight) {
    ivec3 q = clamp(p, ivec3(0), grid.dims.xyz - 1);
    uint v = voxelIndex(q, grid.dims.xyz);
    vec3 L = vec3(imageLoad(radiance, int(v)).x);
    bool surface = inside && (floatBitsToUint(L.x) & STEPMAP_RADIANCE_NOT_SURFACE) == 0u;
    float k = surface ? exp(kernelScale * distance(voxelCentre(q, grid), x)) : 0.0;
    if (RGB) {
        L.y = imageLoad(radiance, int(count + v)).x;
        L.z = imageLoad(radiance, int(2u * count + v)).x;
    }
    if (surface) {
        sum += L * k;
        weight += k;
    }
}

bool insideOnAxis(int i, int n) { return i >= 0 && i < n; }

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
    [[unroll]] for (int dz = -1; dz <= 1; ++dz) {
        bool insideZ = insideOnAxis(home.z + dz, dims.z);
        [[unroll]] for (int dy = -1; dy <= 1; ++dy) {
            bool insideYZ = insideZ && insideOnAxis(home.y + dy, dims.y);
            [[unroll]] for (int dx = -1; dx <= 1; ++dx) {
                gather(home + ivec3(dx, dy, dz), insideYZ && insideOnAxis(home.x + dx, dims.x), x, kernelScale, count,
                       sum, weight);
            }
        }
    }
    // The 5x5x5 block (its inner 27 voxels hold no surface voxel, so they add nothing).
    bool wide = weight == 0.0;
    for (int dz = -2; dz <= 2 && wide; ++dz)
        for (int dy = -2; dy <= 2; ++dy)
            for (int dx = -2; dx <= 2; ++dx) {
                ivec3 p = home + ivec3(dx, dy, dz);
                gather(p, all(greaterThanEqual(p, ivec3(0))) && all(lessThan(p, dims)), x, kernelScale, count, sum, weight);
            }
    if (weight > 0.0) {
        vertexRadiance[i] = vec4(sum / weight, 1.0);
    } else {
        vertexRadiance[i] = vec4(0.0);
        atomicAdd(counters.voxels.w, 1u);
    }
}
