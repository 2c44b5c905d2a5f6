// The light list of the light pass (uniform "lights"), shared by light_accumulate.comp and the
// CPU reference (engine/reference/light.cpp), with the per-triangle weight both compute the same way.
#ifndef STEPMAP_LIGHT_SHARED_H
#define STEPMAP_LIGHT_SHARED_H

#include "geometry.h"
#include "glsl_cpp.h"

#ifdef __cplusplus
namespace stepmap::shader {
using std::sqrt;
}
#endif

SHADER_NS_BEGIN

#define STEPMAP_MAX_LIGHTS 8
#define STEPMAP_LIGHT_DIRECTIONAL 0
#define STEPMAP_LIGHT_POINT 1
#define STEPMAP_LIGHT_SPOT 2

// light_accumulate.comp's specialisation constants (passes/light.h LightTypes).
#define STEPMAP_LIGHT_SPEC_COUNT 0
#define STEPMAP_LIGHT_SPEC_TYPES 1
#define STEPMAP_LIGHT_SPEC_PAIRS 2

// One light in the object's frame. A light's share of the frame's light is `share`; a point or
// spot light's falloff is (d_centre / d)^2, the inverse square relative to the object's centre,
// held at most `maxFalloff` (a light almost touching a triangle).
struct LightParams {
    vec4 place;   // directional: xyz = the way the light travels (unit); point/spot: xyz = position. w = type
    vec4 axis;    // spot: xyz = the direction the cone points (unit), w = cos(cone half-angle)
    vec4 weights; // x = share, y = d_centre^2, z = maxFalloff, w = spot: cos(half-angle - soft edge)
};

struct LightList {
    ivec4 count; // x = lights in use (1 to STEPMAP_MAX_LIGHTS)
    LightParams lights[STEPMAP_MAX_LIGHTS];
};

// Spot cone: 1 inside the inner angle, 0 outside the outer one, a smoothstep between.
SHADER_INLINE float spotCone(float cosAngle, float cosOuter, float cosInner) {
    if (cosAngle <= cosOuter) return 0.0;
    if (cosAngle >= cosInner) return 1.0;
    PRECISE float t = (cosAngle - cosOuter) / (cosInner - cosOuter);
    PRECISE float r = t * t * (3.0 - 2.0 * t);
    return r;
}

// One light's weighted Lambert term for triangle (a, b, c) with n = crossPrecise(b - a, c - a):
// share * falloff * cone * max(0, -L.n), where L is the light's direction of travel, for a point
// or spot light the direction from the light to the triangle's centroid. Twice eq. (2)'s
// s(t) * max(0, -L.N(t)) for one light.
// `type` is the light's STEPMAP_LIGHT_* type (light.place.w): light_accumulate.comp passes it as a
// constant where it is specialised for the scene's lights, and only that type's code is compiled.
SHADER_INLINE float litFacingOfType(LightParams light, int type, vec3 a, vec3 b, vec3 c, vec3 n) {
    if (type == STEPMAP_LIGHT_DIRECTIONAL)
        return light.weights.x * max(0.0f, facingPrecise(vec3(light.place), n));
    PRECISE vec3 middle = (a + b + c) * (1.0f / 3.0f);
    PRECISE vec3 toTriangle = middle - vec3(light.place);
    PRECISE float d2 =
        (toTriangle.x * toTriangle.x + toTriangle.y * toTriangle.y) + toTriangle.z * toTriangle.z;
    if (!(d2 > 0.0)) return 0.0;
    PRECISE float d = sqrt(d2);
    PRECISE vec3 dir = toTriangle / d;
    PRECISE float falloff = min(light.weights.y / d2, light.weights.z);
    PRECISE float weight = light.weights.x * falloff;
    if (type == STEPMAP_LIGHT_SPOT) {
        PRECISE float cosAngle = (dir.x * light.axis.x + dir.y * light.axis.y) + dir.z * light.axis.z;
        weight = weight * spotCone(cosAngle, light.axis.w, light.weights.w);
    }
    PRECISE float r = weight * max(0.0f, facingPrecise(dir, n));
    return r;
}

SHADER_INLINE float litFacing(LightParams light, vec3 a, vec3 b, vec3 c, vec3 n) {
    return litFacingOfType(light, int(light.place.w), a, b, c, n);
}

SHADER_NS_END

#ifdef __cplusplus
static_assert(sizeof(stepmap::shader::LightParams) == 48);
static_assert(sizeof(stepmap::shader::LightList) == 16 + 48 * STEPMAP_MAX_LIGHTS);
#endif

#endif
