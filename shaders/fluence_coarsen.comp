#version 450
#extension GL_GOOGLE_include_directive : require
// fluence, step 3: the Galerkin operator P^T A P of level push.value.x + 1 from level push.value.x,
// P piecewise constant over 2x2x2 blocks: a coarse cell's diag is the sum of its children's diags
// and of the couplings between them (each pair twice), its coupling to the next coarse cell the sum
// of the couplings across their common face. One thread per coarse cell and channel. A coarse cell
// with no child in the system gets an empty row.
#include "fluence_common.glsl"

layout(local_size_x = STEPMAP_WG_LINEAR) in;

void main() {
    int fine = int(push.value.x), coarse = fine + 1;
    ivec4 cd = params.levelDims[coarse];
    uint item = gl_GlobalInvocationID.x;
    if (item >= uint(cd.w * CHANNELS)) return;
    int c = int(item / uint(cd.w));
    ivec3 P = cellOf(coarse, item % uint(cd.w));
    ivec3 fd = params.levelDims[fine].xyz;
    vec4 row = vec4(0.0);
    for (int dz = 0; dz < 2; ++dz)
        for (int dy = 0; dy < 2; ++dy)
            for (int dx = 0; dx < 2; ++dx) {
                ivec3 child = 2 * P + ivec3(dx, dy, dz);
                if (any(greaterThanEqual(child, fd))) continue;
                vec4 r = matrixAt(levelIndex(fine, c, child));
                if (r.x == 0.0) continue;
                row.x += r.x;
                if (dx == 0) row.x += 2.0 * r.y; else row.y += r.y;
                if (dy == 0) row.x += 2.0 * r.z; else row.z += r.z;
                if (dz == 0) row.x += 2.0 * r.w; else row.w += r.w;
            }
    matrix[levelIndex(coarse, c, P)] = row;
}
