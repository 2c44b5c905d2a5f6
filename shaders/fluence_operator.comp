#version 450
#extension GL_GOOGLE_include_directive : require
// fluence, step 2: the finest level's system (fluence_shared.h), one thread per voxel and channel:
// the row (diag, off to +x, +y, +z) and b = P / h from the deposited power. Voxels that are not
// solid get an empty row (diag 0), which every later step skips.
#include "fluence_common.glsl"

layout(local_size_x = STEPMAP_WG_LINEAR) in;

void main() {
    uint voxels = uint(grid.dims.x * grid.dims.y * grid.dims.z);
    uint item = gl_GlobalInvocationID.x;
    if (item >= voxels * uint(CHANNELS)) return;
    int c = int(item / voxels);
    uint v = item % voxels;
    vec4 row = vec4(0.0);
    float b = 0.0;
    if (isSolid(v)) {
        float h = grid.origin.w;
        float density = densityAt(v);
        float diffusion = diffusionAt(v, c);
        float open = fluenceOpenConductance(h, diffusion, params.reducedExtinction.w);
        float diag = params.absorption[c] * density * h * h;
        ivec3 p = cellOf(0, v);
        for (int axis = 0; axis < 3; ++axis)
            for (int side = -1; side <= 1; side += 2) {
                ivec3 q = p;
                q[axis] += side;
                uint j = voxelIndex(q, grid.dims.xyz);
                if (inGrid(q) && isSolid(j)) {
                    float other = diffusionAt(j, c);
                    float face = 2.0 * diffusion * other / (diffusion + other);
                    diag += face;
                    if (side > 0) row[1 + axis] = -face;
                } else {
                    diag += open;
                }
            }
        row.x = diag;
        b = float(source[item]) * (h / STEPMAP_FLUENCE_FIXED_SCALE);
    }
    matrix[item] = row;
    rhs[item] = b;
}
