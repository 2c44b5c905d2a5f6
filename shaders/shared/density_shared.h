// Where the density field is looked up for a voxel of a deforming mesh: the voxel's position
// taken back to the object's rest pose, in which the field is defined (core/material.h:
// DensityField). Shared by shaders/voxelize_classify.comp and the CPU reference
// (engine/reference/medium.cpp); the host fills DensityWarp per frame (engine/render/density_warp.h).
//   none:        the identity (a static mesh; `transform` moves the whole grid, so it needs nothing)
//   twist:       exact inverse: the rotation by -strength * h about the main axis (h is unchanged)
//   breathe:     exact inverse: the cross-section divided by 1 + strength * (1 - 4 h^2)
//   bend:        exact inverse of the circular arc (polar coordinates about the bend's centre)
//   animation:   one affine map, rest-pose average of the joint matrices times the inverse of this
//                frame's average (weighted by each joint's total skin weight): exact for rigid
//                (node) animation, where every joint moves alike; for skinning it follows the
//                mesh's mean motion only, and morph targets are not followed.
#ifndef STEPMAP_DENSITY_SHARED_H
#define STEPMAP_DENSITY_SHARED_H

#include "deform_shared.h"
#include "glsl_cpp.h"

#ifdef __cplusplus
namespace stepmap::shader {
using std::sqrt; // IEEE, correctly rounded, as lavapipe's
} // namespace stepmap::shader
#endif

SHADER_NS_BEGIN

struct DensityWarp {
    ivec4 kind;          // x = STEPMAP_DEFORM_* of this frame (NONE: identity); yzw unused
    ivec4 axes;          // as DeformParams.axes: x = main axis a, y = bend direction, z, w = the axes across a
    vec4 restMin;        // as DeformParams: xyz = rest bounds min, w = strength
    vec4 restCentre;     // xyz = rest bounds centre, w unused
    vec4 restInvExtent;  // xyz = 1 / rest extent, w = bend curvature k = strength / extent[a]
    vec4 affine0;        // animation: rows of the 3 x 4 map from this frame's object frame to the rest pose
    vec4 affine1;
    vec4 affine2;
};

// atan2 from IEEE adds, multiplies and divides only (PRECISE), so the GPU and the CPU agree to
// the bit: |y/x| or |x/y| reduced to [0, 1], then about 1 to tan(pi/8) by
// atan(a) = pi/4 + atan((a - 1) / (a + 1)), then the odd series to z^21 (error below 1e-10 there).
SHADER_INLINE float warpAtan2(float y, float x) {
    float ax = abs(x), ay = abs(y);
    if (ax == 0.0f && ay == 0.0f) return 0.0f;
    bool steep = ay > ax;
    PRECISE float a = steep ? ax / ay : ay / ax;
    bool high = a > 0.41421356f;
    PRECISE float z = high ? (a - 1.0f) / (a + 1.0f) : a;
    PRECISE float z2 = z * z;
    PRECISE float series = z * (1.0f + z2 * (-0.333333333f + z2 * (0.2f + z2 * (-0.142857143f + z2 * (0.111111111f +
                               z2 * (-0.0909090909f + z2 * (0.0769230769f + z2 * (-0.0666666667f + z2 * (0.0588235294f +
                               z2 * (-0.0526315789f + z2 * 0.0476190476f))))))))));
    PRECISE float r = high ? 0.785398163f + series : series;
    if (steep) r = 1.57079633f - r;
    if (x < 0.0f) r = 3.14159265f - r;
    return y < 0.0f ? -r : r;
}

SHADER_INLINE vec3 densityRestPosition(vec3 p, DensityWarp w) {
    int kind = w.kind.x;
    vec3 q = p;
    if (kind == STEPMAP_DEFORM_TWIST || kind == STEPMAP_DEFORM_BREATHE) {
        int a = w.axes.x, b = w.axes.z, c = w.axes.w;
        PRECISE float h = (p[a] - w.restMin[a]) * w.restInvExtent[a] - 0.5f;
        PRECISE float u = p[b] - w.restCentre[b];
        PRECISE float v = p[c] - w.restCentre[c];
        if (kind == STEPMAP_DEFORM_TWIST) {
            PRECISE float theta = w.restMin.w * h; // the rotation deformTwist applied at this h
            vec2 sc = deformSinCos(theta);
            PRECISE float qb = w.restCentre[b] + (u * sc.y + v * sc.x);
            PRECISE float qc = w.restCentre[c] + (v * sc.y - u * sc.x);
            q[b] = qb;
            q[c] = qc;
        } else {
            PRECISE float s = 1.0f + w.restMin.w * (1.0f - 4.0f * h * h);
            if (s > 1e-6f) {
                PRECISE float qb = w.restCentre[b] + u / s;
                PRECISE float qc = w.restCentre[c] + v / s;
                q[b] = qb;
                q[c] = qc;
            }
        }
    } else if (kind == STEPMAP_DEFORM_BEND) {
        // deformBend maps (u, v) across and along the axis to e = (u cos t + (1 - cos t) / k,
        // (1 - k u) sin t / k), t = k v. So (1 - k e_b, k e_a) = (1 - k u)(cos t, sin t): t is its
        // angle and 1 - k u = |.|; u = (1 - W) / k is written (2 e_b - k |e|^2) / (1 + W),
        // which stays exact as k goes to 0. Beyond the bend's centre (1 - k u < 0, a strong bend
        // of a thick mesh) the angle is t + pi: the rest points have |t| <= |strength| / 2, which
        // tells the two apart while |strength| < pi.
        int a = w.axes.x, b = w.axes.y;
        float k = w.restInvExtent.w;
        if (k != 0.0f) {
            PRECISE float eb = p[b] - w.restCentre[b];
            PRECISE float ea = p[a] - w.restCentre[a];
            PRECISE float x = 1.0f - k * eb;
            PRECISE float y = k * ea;
            PRECISE float W = sqrt(x * x + y * y);
            float t = warpAtan2(y, x);
            float reach = 0.5f * abs(w.restMin.w);
            PRECISE float flipped = t > 0.0f ? t - 3.14159265f : t + 3.14159265f;
            PRECISE float qb;
            if (abs(t) > reach && abs(flipped) < abs(t)) {
                qb = w.restCentre[b] + (1.0f + W) / k;
                t = flipped;
            } else {
                qb = w.restCentre[b] + (2.0f * eb - k * (eb * eb + ea * ea)) / (1.0f + W);
            }
            PRECISE float qa = w.restCentre[a] + t / k;
            q[b] = qb;
            q[a] = qa;
        }
    } else if (kind == STEPMAP_DEFORM_ANIMATION) {
        // Written out rather than dot(), whose order of adds is the compiler's.
        PRECISE float qx = ((w.affine0.x * p.x + w.affine0.y * p.y) + w.affine0.z * p.z) + w.affine0.w;
        PRECISE float qy = ((w.affine1.x * p.x + w.affine1.y * p.y) + w.affine1.z * p.z) + w.affine1.w;
        PRECISE float qz = ((w.affine2.x * p.x + w.affine2.y * p.y) + w.affine2.z * p.z) + w.affine2.w;
        q = vec3(qx, qy, qz);
    }
    return q;
}

SHADER_NS_END

#ifdef __cplusplus
static_assert(sizeof(stepmap::shader::DensityWarp) == 8 * 16);
#endif

#endif
