// The draw's colour at one point of the surface: subsurface radiance x material colour x light,
// plus a plain specular reflection of every light so a front-lit object does not look flat.
// Linear output; the tools encode sRGB for PNG. draw.frag evaluates it for every pixel,
// draw_vertex_lit.vert for every vertex (passes/draw.h DrawShading). The includer declares the
// DrawBlock uniform `draw` first.
//
// The renderer compiles it for the scene's lights (their number and types, as specialisation
// constants): the reflection then unrolls to one constant-indexed term per light. lavapipe runs a
// shader's branches and loops for every SIMD lane, masked, so the general loop over a uniform
// count of lights of any type cost about three times the rest of the draw.

#if STEPMAP_MAX_LIGHTS != 8
#error "litColour() below unrolls the specialised reflection for exactly STEPMAP_MAX_LIGHTS lights"
#endif

layout(constant_id = STEPMAP_DRAW_SPEC_LIGHT_COUNT) const int kLightCount = -1; // -1: general
layout(constant_id = STEPMAP_DRAW_SPEC_LIGHT_TYPES) const int kLightTypes = 0;
layout(constant_id = STEPMAP_DRAW_SPEC_SHININESS) const int kShininess = 0; // 0: draw.material.w

// x^kShininess by squaring (at most 9 squarings for exponents up to 511); with the exponent a
// constant the compiler keeps only the multiplications its bits ask for.
float powShininess(float x) {
    if (kShininess == 0) return pow(x, draw.material.w);
    float result = 1.0;
    for (int bit = 0; bit < 9; ++bit) {
        if (((kShininess >> bit) & 1) != 0) result *= x;
        x *= x;
    }
    return result;
}

// Light l's specular reflection towards the eye (Blinn-Phong) at `world`, `type` its
// STEPMAP_LIGHT_* type.
vec3 reflectedLight(int l, int type, vec3 n, vec3 toEye, vec3 world) {
    vec4 place = draw.lightPlace[l];
    vec3 radiance = draw.lightRadiance[l].rgb;
    vec3 toLight;
    if (type == STEPMAP_LIGHT_DIRECTIONAL) {
        toLight = -place.xyz;
    } else {
        vec3 offset = place.xyz - world;
        float d2 = max(dot(offset, offset), 1e-6);
        toLight = offset * inversesqrt(d2);
        radiance /= d2; // inverse-square falloff
        if (type == STEPMAP_LIGHT_SPOT)
            radiance *= spotCone(dot(-toLight, draw.lightAxis[l].xyz), draw.lightAxis[l].w, draw.lightRadiance[l].w);
    }
    vec3 halfway = normalize(toLight + toEye);
    float nl = max(dot(n, toLight), 0.0);
    float spec = nl > 0.0 ? powShininess(max(dot(n, halfway), 0.0)) : 0.0;
    return spec * radiance;
}

// Light l's term of the specialised shader: nothing past kLightCount; the type from kLightTypes.
#define SPECIALISED_LIGHT(l) \
    if (kLightCount > l) reflected += reflectedLight(l, (kLightTypes >> (2 * l)) & 3, n, toEye, world)

// The colour at world position `world` with (not necessarily unit) normal `normal` and
// subsurface radiance `radiance` (from shade).
vec3 litColour(vec3 radiance, vec3 normal, vec3 world) {
    vec3 n = normalize(normal);
    vec3 toEye = normalize(draw.eye.xyz - world);
    if (dot(n, toEye) < 0.0) n = -n;
    // Schlick Fresnel for an index of about 1.5 (F0 = 0.04) keeps the highlight plausible.
    // (1 - cos)^5 by multiplications: lavapipe's pow is an exp2(log2) pair per call.
    float m = 1.0 - max(dot(n, toEye), 0.0);
    float m2 = m * m;
    float fresnel = 0.04 + 0.96 * (m2 * m2 * m);
    vec3 reflected = vec3(0.0);
    if (kLightCount < 0) {
        for (int l = 0; l < draw.lightCount.x; ++l) reflected += reflectedLight(l, int(draw.lightPlace[l].w), n, toEye, world);
    } else {
        SPECIALISED_LIGHT(0);
        SPECIALISED_LIGHT(1);
        SPECIALISED_LIGHT(2);
        SPECIALISED_LIGHT(3);
        SPECIALISED_LIGHT(4);
        SPECIALISED_LIGHT(5);
        SPECIALISED_LIGHT(6);
        SPECIALISED_LIGHT(7);
    }
    vec3 subsurface = radiance * draw.albedo.rgb * draw.lightColour.rgb;
    vec3 reflection = draw.albedo.w * fresnel * reflected * 8.0;
    return subsurface + reflection;
}
