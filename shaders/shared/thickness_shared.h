// The thickness technique (passes/thickness.h, docs/method.md "Baseline techniques"), shared by
// thickness_map.comp, thickness_shade.comp and the CPU reference (reference/thickness.h): the
// parameters, the light depth maps' projection and the transmittance of a slab in diffusion theory.
#ifndef STEPMAP_THICKNESS_SHARED_H
#define STEPMAP_THICKNESS_SHARED_H

#include "glsl_cpp.h"
#include "light_shared.h"

#ifdef __cplusplus
namespace stepmap::shader {
using std::exp;
using std::floor;
using std::sqrt;
} // namespace stepmap::shader
#endif

SHADER_NS_BEGIN

#define STEPMAP_THICKNESS_DEFAULT_MAP 256 // texels per side of a light's depth map
#define STEPMAP_THICKNESS_MIN_MAP 16
#define STEPMAP_THICKNESS_MAX_MAP 2048
// A texel no triangle covers (cleared to it; the depths are non-negative floats stored as their
// bits, so a smaller value is a nearer face and atomicMin keeps the nearest).
#define STEPMAP_THICKNESS_EMPTY 0xFFFFFFFFu
// How much farther than the map's face a point may be and still count as that lit face: this many
// map texels, plus two per unit of the slope tan(theta) of the surface against the light, at most
// STEPMAP_THICKNESS_MAX_BIAS texels (a vertex and the face the map holds at its texel differ by
// up to a texel across and the slope times that along the light).
#define STEPMAP_THICKNESS_BIAS 1.5f
#define STEPMAP_THICKNESS_MAX_BIAS 8.0f

struct ThicknessParams {
    ivec4 counts;            // x = map size (texels per side), y = lights, z = triangles, w = render vertices
    vec4 reducedExtinction;  // xyz = sigma_t' = sigma_a + (1 - g) sigma_s per object unit; w = A, the boundary's (1 + F_dr) / (1 - F_dr)
    vec4 absorption;         // xyz = sigma_a per object unit; w = T, the share of the light that enters
    // Light l's map, object frame. Directional: an orthographic map across the light, centred on the
    // object's bounds; point and spot: a perspective map from the light towards the bounds' centre.
    vec4 mapOrigin[STEPMAP_MAX_LIGHTS]; // xyz = the bounds' centre (directional) or the light's position; w = STEPMAP_LIGHT_* type
    vec4 mapU[STEPMAP_MAX_LIGHTS];      // xyz = the map's x axis (unit); w = directional: half-width; point/spot: tan of the half-angle
    vec4 mapV[STEPMAP_MAX_LIGHTS];      // xyz = the map's y axis (unit)
    vec4 mapW[STEPMAP_MAX_LIGHTS];      // xyz = the way the light travels (directional) or the map's axis; w = directional: depth offset
};

// Where p falls in light l's map: xy = continuous texel coordinates (0 .. size), z = the depth
// stored there (directional: the distance along the light from the plane before the bounds;
// point/spot: the distance from the light), w = 1 if p projects into the map's frustum, else 0
// (behind a point light).
SHADER_INLINE vec4 thicknessMapPoint(vec4 origin, vec4 u, vec4 v, vec4 w, float size, vec3 p) {
    PRECISE vec3 q = p - vec3(origin);
    PRECISE float qu = (q.x * u.x + q.y * u.y) + q.z * u.z;
    PRECISE float qv = (q.x * v.x + q.y * v.y) + q.z * v.z;
    PRECISE float qw = (q.x * w.x + q.y * w.y) + q.z * w.z;
    if (int(origin.w) == STEPMAP_LIGHT_DIRECTIONAL) {
        PRECISE float x = (qu / u.w * 0.5f + 0.5f) * size;
        PRECISE float y = (qv / u.w * 0.5f + 0.5f) * size;
        PRECISE float depth = qw + w.w;
        return vec4(x, y, depth, 1.0f);
    }
    if (!(qw > 0.0f)) return vec4(0.0f);
    PRECISE float x = (qu / (qw * u.w) * 0.5f + 0.5f) * size;
    PRECISE float y = (qv / (qw * u.w) * 0.5f + 0.5f) * size;
    PRECISE float depth = sqrt((q.x * q.x + q.y * q.y) + q.z * q.z);
    return vec4(x, y, depth, 1.0f);
}

// One map texel's size in object units at p (for the bias): directional 2 half-width / size,
// point/spot 2 tan(half-angle) times p's distance along the axis / size.
SHADER_INLINE float thicknessTexelSize(vec4 origin, vec4 u, vec4 w, float size, vec3 p) {
    if (int(origin.w) == STEPMAP_LIGHT_DIRECTIONAL) return 2.0f * u.w / size;
    vec3 q = p - vec3(origin);
    float qw = (q.x * w.x + q.y * w.y) + q.z * w.z;
    return 2.0f * u.w * max(qw, 0.0f) / size;
}

// Rasterizing a triangle into a map: texel (ix, iy) takes the triangle when its centre lies inside
// the projected triangle (edge functions, either winding; edges count as inside) and then the depth
// interpolated linearly over the map (exact for the orthographic maps; for a point light's a
// triangle's depth is linear in the map only to first order, which small triangles make close).
// `a`, `b`, `c`: thicknessMapPoint's xyz of the corners. Returns the depth, or -1 outside.
SHADER_INLINE float thicknessTexelDepth(vec3 a, vec3 b, vec3 c, float ix, float iy) {
    PRECISE float px = ix + 0.5f;
    PRECISE float py = iy + 0.5f;
    PRECISE float area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
    if (area == 0.0f) return -1.0f;
    PRECISE float e0 = (c.x - b.x) * (py - b.y) - (c.y - b.y) * (px - b.x); // weight of a
    PRECISE float e1 = (a.x - c.x) * (py - c.y) - (a.y - c.y) * (px - c.x); // weight of b
    PRECISE float e2 = (b.x - a.x) * (py - a.y) - (b.y - a.y) * (px - a.x); // weight of c
    if (area < 0.0f) {
        e0 = -e0;
        e1 = -e1;
        e2 = -e2;
    }
    if (e0 < 0.0f || e1 < 0.0f || e2 < 0.0f) return -1.0f;
    PRECISE float depth = (e0 * a.z + e1 * b.z + e2 * c.z) / (e0 + e1 + e2);
    return max(depth, 0.0f);
}

// Diffusion theory in a slab (one colour channel), the model both terms of the technique use: the
// light entering a face (irradiance 1 across the light) scatters first at depth min(z0, d),
// z0 = 1 / sigma_t' (a plane source of strength albedo' (1 - exp(-sigma_t' d)), albedo' = 1 -
// sigma_a / sigma_t'); the fluence of the 1D diffusion equation D phi'' = sigma_a phi vanishes at
// the extrapolated boundaries z_b = 2 A D outside both faces (D = 1 / (3 sigma_t')), so with
// sigma_tr = sqrt(3 sigma_a sigma_t'), W = d + 2 z_b and s = z_b + min(z0, d) the flux leaving the
// far face is strength cosh(sigma_tr z_b) sinh(sigma_tr s) / sinh(sigma_tr W), which falls as
// exp(-sigma_tr d), and the one leaving the lit face of a thick slab strength cosh(sigma_tr z_b)
// exp(-sigma_tr s). Written with exponentials of negative arguments only, so no thickness overflows.
SHADER_INLINE float slabSinhRatio(float kappa, float s, float width) {
    if (!(kappa * width > 1e-4f)) return s / width; // no absorption: the linear profile
    float r = exp(-kappa * (width - s)) * (1.0f - exp(-2.0f * kappa * s)) / (1.0f - exp(-2.0f * kappa * width));
    return r;
}

SHADER_INLINE float slabBoundary(float sigmaTPrime, float robinA) { return 2.0f * robinA / (3.0f * sigmaTPrime); }

// The diffuse transmittance of a slab of thickness d along the light (the flux out of the far face
// per unit irradiance entering the near one).
SHADER_INLINE float slabTransmittance(float d, float sigmaA, float sigmaTPrime, float robinA) {
    if (!(d > 0.0f) || !(sigmaTPrime > 0.0f)) return 0.0f;
    float kappa = sqrt(3.0f * sigmaA * sigmaTPrime);
    float zb = slabBoundary(sigmaTPrime, robinA);
    float strength = (1.0f - sigmaA / sigmaTPrime) * (1.0f - exp(-sigmaTPrime * d));
    float s = zb + min(1.0f / sigmaTPrime, d);
    float coshB = 0.5f * (exp(kappa * zb) + exp(-kappa * zb));
    return strength * coshB * slabSinhRatio(kappa, s, d + 2.0f * zb);
}

// The diffuse reflectance of the lit face of a thick body (the slab above as d grows without bound).
SHADER_INLINE float slabReflectance(float sigmaA, float sigmaTPrime, float robinA) {
    if (!(sigmaTPrime > 0.0f)) return 0.0f;
    float kappa = sqrt(3.0f * sigmaA * sigmaTPrime);
    float zb = slabBoundary(sigmaTPrime, robinA);
    float coshB = 0.5f * (exp(kappa * zb) + exp(-kappa * zb));
    return (1.0f - sigmaA / sigmaTPrime) * coshB * exp(-kappa * (zb + 1.0f / sigmaTPrime));
}

// Light `light`'s contribution to the radiance leaving a point p with unit outward normal n (per
// unit irradiance of the lights together, as the voxel methods' radiance: the draw multiplies it by
// the lights' irradiance and colour). `depth`: p's depth in the light's map, `front`: the map's
// depth at p (the nearest face towards the light; front < 0 when p's texel holds none), `texel`: a
// texel's size at p. Within the bias of the front face, p is on the lit face and gets its diffuse
// reflectance: facing x R_d (slabReflectance); farther, it is behind d = depth - front of the object
// along the light and gets the slab's transmittance through d. Both times T / pi (the light that
// enters, leaving evenly) and the light's share, falloff and cone (light_shared.h). `transmit`
// false leaves out the transmittance: the screen-space technique's irradiance, the lit face alone.
SHADER_INLINE vec3 thicknessRadiance(LightParams light, vec3 p, vec3 n, float depth, float front, float texel, vec3 sigmaA,
                                     vec3 sigmaTPrime, float robinA, float transmittance, bool transmit) {
    int type = int(light.place.w);
    vec3 travel = vec3(light.place);
    float weight = light.weights.x;
    if (type != STEPMAP_LIGHT_DIRECTIONAL) {
        vec3 toPoint = p - vec3(light.place);
        float d2 = (toPoint.x * toPoint.x + toPoint.y * toPoint.y) + toPoint.z * toPoint.z;
        if (!(d2 > 0.0f)) return vec3(0.0f);
        travel = toPoint / sqrt(d2);
        weight = weight * min(light.weights.y / d2, light.weights.z);
        if (type == STEPMAP_LIGHT_SPOT)
            weight = weight * spotCone((travel.x * light.axis.x + travel.y * light.axis.y) + travel.z * light.axis.z, light.axis.w,
                                       light.weights.w);
    }
    float facing = max(0.0f, -((n.x * travel.x + n.y * travel.y) + n.z * travel.z));
    float cosine = max(facing, 1e-3f);
    float slope = sqrt(max(0.0f, 1.0f - cosine * cosine)) / cosine;
    float bias = texel * min(STEPMAP_THICKNESS_BIAS + 2.0f * slope, STEPMAP_THICKNESS_MAX_BIAS);
    float thickness = front < 0.0f ? 0.0f : max(0.0f, depth - front);
    vec3 r = vec3(0.0f);
    if (thickness <= bias) {
        r = facing * vec3(slabReflectance(sigmaA.x, sigmaTPrime.x, robinA), slabReflectance(sigmaA.y, sigmaTPrime.y, robinA),
                          slabReflectance(sigmaA.z, sigmaTPrime.z, robinA));
    } else if (transmit) {
        r = vec3(slabTransmittance(thickness, sigmaA.x, sigmaTPrime.x, robinA),
                 slabTransmittance(thickness, sigmaA.y, sigmaTPrime.y, robinA),
                 slabTransmittance(thickness, sigmaA.z, sigmaTPrime.z, robinA));
    }
    return r * (weight * transmittance * 0.318309886183791f);
}

SHADER_NS_END

#ifdef __cplusplus
static_assert(sizeof(stepmap::shader::ThicknessParams) == 3 * 16 + 4 * 16 * STEPMAP_MAX_LIGHTS);
#endif

#endif
