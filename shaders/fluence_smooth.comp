#version 450
#extension GL_GOOGLE_include_directive : require
// fluence, multigrid smoother: one red-black Gauss-Seidel half sweep over level push.value.x, the
// cells with (x + y + z) % 2 == push.value.y. One thread per two cells of a row and channel.
#include "fluence_common.glsl"

layout(local_size_x = STEPMAP_WG_LINEAR) in;

void main() {
    int l = int(push.value.x);
    ivec3 d = params.levelDims[l].xyz;
    int halfX = (d.x + 1) / 2;
    uint perChannel = uint(halfX * d.y * d.z);
    uint item = gl_GlobalInvocationID.x;
    if (item >= perChannel * uint(CHANNELS)) return;
    int c = int(item / perChannel);
    int k = int(item % perChannel);
    int y = (k / halfX) % d.y, z = k / (halfX * d.y);
    int x = 2 * (k % halfX) + ((y + z + int(push.value.y)) & 1);
    if (x >= d.x) return;
    ivec3 p = ivec3(x, y, z);
    uint i = levelIndex(l, c, p);
    vec4 row = matrixAt(i);
    if (row.x == 0.0) return;
    uint sy = uint(d.x), sz = uint(d.x * d.y);
    float sum = rhsAt(i);
    if (x + 1 < d.x) sum -= row.y * phiAt(i + 1u);
    if (x > 0) sum -= matrixAt(i - 1u).y * phiAt(i - 1u);
    if (y + 1 < d.y) sum -= row.z * phiAt(i + sy);
    if (y > 0) sum -= matrixAt(i - sy).z * phiAt(i - sy);
    if (z + 1 < d.z) sum -= row.w * phiAt(i + sz);
    if (z > 0) sum -= matrixAt(i - sz).w * phiAt(i - sz);
    phi[i] = sum / row.x;
}
