#version 450
#extension GL_GOOGLE_include_directive : require
// fluence, last step: the exitance L = J / pi of the surface voxels (fluence_shared.h:
// fluenceExitance) into the radiance grid that shade reads, per unit irradiance. As radiance.comp:
// SURFACE_ONLY (every frame) walks each (x, y) column's surface bits over a buffer filled with
// STEPMAP_RADIANCE_NOT_SURFACE; else (Renderer::readGrid) one thread per voxel and channel, the
// sign bit set where the voxel is not on the surface.
#include "fluence_common.glsl"

layout(local_size_x = STEPMAP_WG_LINEAR) in;
layout(constant_id = 2) const bool SURFACE_ONLY = true;

float exitanceAt(uint v, int c, uint voxels) {
    if (!isSolid(v)) return 0.0;
    return max(fluenceExitance(phi[uint(c) * voxels + v], grid.origin.w, diffusionAt(v, c), params.reducedExtinction.w), 0.0);
}

void main() {
    uint voxels = uint(grid.dims.x * grid.dims.y * grid.dims.z);
    if (SURFACE_ONLY) {
        uint slice = uint(grid.dims.x * grid.dims.y);
        uint item = gl_GlobalInvocationID.x;
        if (item >= slice * uint(CHANNELS)) return;
        uint column = item % slice;
        int c = int(item / slice);
        uint words = uint(grid.dims.w);
        for (uint word = 0u; word < words; ++word) {
            uint bits = imageLoad(surfaceBitTexels, int(column * words + word)).x;
            while (bits != 0u) {
                uint z = word * 32u + uint(findLSB(bits));
                bits &= bits - 1u;
                uint v = column + slice * z;
                radiance[uint(c) * voxels + v] = exitanceAt(v, c, voxels);
            }
        }
        return;
    }
    uint item = gl_GlobalInvocationID.x;
    if (item >= voxels * uint(CHANNELS)) return;
    uint v = item % voxels;
    uint notSurface = (flags[v] & STEPMAP_FLAG_SURFACE) != 0u ? 0u : STEPMAP_RADIANCE_NOT_SURFACE;
    radiance[item] = uintBitsToFloat(floatBitsToUint(exitanceAt(v, int(item / voxels), voxels)) | notSurface);
}
