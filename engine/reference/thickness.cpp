#include "reference/thickness.h"

#include <algorithm>
#include <bit>
#include <cmath>

#include "fluence_shared.h"

namespace stepmap::reference {

shader::ThicknessParams thicknessParams(const Material& m, const shader::LightList& lights, const Bounds& bounds, int mapSize,
                                        uint32_t triangles, uint32_t vertices) {
    shader::ThicknessParams p{};
    p.counts = glm::ivec4(mapSize, lights.count.x, int(triangles), int(vertices));
    const glm::vec3 reduced = m.sigmaA + (1.0f - m.g) * m.sigmaS;
    p.reducedExtinction = glm::vec4(reduced, shader::fluenceRobinA(m.ior));
    p.absorption = glm::vec4(m.sigmaA, m.transmittance);
    const glm::vec3 centre = bounds.center();
    // The enclosing sphere, a little larger so that no face lands on the map's last texel.
    const float radius = std::max(0.5f * glm::length(bounds.extent()), 1e-6f) * 1.02f;
    for (int l = 0; l < lights.count.x; ++l) {
        const shader::LightParams& light = lights.lights[l];
        const int type = int(light.place.w);
        glm::vec3 axis = type == STEPMAP_LIGHT_DIRECTIONAL ? glm::vec3(light.place) : centre - glm::vec3(light.place);
        const float distance = glm::length(axis);
        axis = distance > 0.0f ? axis / distance : glm::vec3(0.0f, 0.0f, -1.0f);
        // Any axis across the light: the world axis least aligned with it, made orthogonal.
        const glm::vec3 a = glm::abs(axis);
        const glm::vec3 helper = a.x <= a.y && a.x <= a.z ? glm::vec3(1, 0, 0) : a.y <= a.z ? glm::vec3(0, 1, 0) : glm::vec3(0, 0, 1);
        const glm::vec3 u = glm::normalize(glm::cross(axis, helper));
        const glm::vec3 v = glm::cross(axis, u);
        if (type == STEPMAP_LIGHT_DIRECTIONAL) {
            p.mapOrigin[l] = glm::vec4(centre, float(type));
            p.mapU[l] = glm::vec4(u, radius);
            p.mapW[l] = glm::vec4(axis, radius);
        } else {
            // tan of the half-angle that holds the sphere seen from the light (80 degrees at most).
            const float maxTan = 5.67128182f;
            const float tangent = distance > radius ? std::min(radius / std::sqrt(distance * distance - radius * radius), maxTan) : maxTan;
            p.mapOrigin[l] = glm::vec4(glm::vec3(light.place), float(type));
            p.mapU[l] = glm::vec4(u, tangent);
            p.mapW[l] = glm::vec4(axis, 0.0f);
        }
        p.mapV[l] = glm::vec4(v, 0.0f);
    }
    return p;
}

std::vector<uint32_t> thicknessMaps(const std::vector<glm::vec3>& positions, const std::vector<uint32_t>& indices,
                                    const shader::ThicknessParams& p) {
    const int size = p.counts.x;
    const int lights = p.counts.y;
    std::vector<uint32_t> maps(size_t(lights) * size * size, STEPMAP_THICKNESS_EMPTY);
    for (int l = 0; l < lights; ++l) {
        uint32_t* map = maps.data() + size_t(l) * size * size;
        for (size_t t = 0; t + 2 < indices.size(); t += 3) {
            glm::vec4 corner[3];
            bool behind = false;
            for (int k = 0; k < 3; ++k) {
                corner[k] = shader::thicknessMapPoint(p.mapOrigin[l], p.mapU[l], p.mapV[l], p.mapW[l], float(size),
                                                      positions[indices[t + k]]);
                behind |= corner[k].w == 0.0f;
            }
            if (behind) continue;
            const glm::vec2 limitLo(-1.0f), limitHi(float(size) + 1.0f);
            const glm::vec2 lo = glm::clamp(glm::min(glm::min(glm::vec2(corner[0]), glm::vec2(corner[1])), glm::vec2(corner[2])), limitLo, limitHi);
            const glm::vec2 hi = glm::clamp(glm::max(glm::max(glm::vec2(corner[0]), glm::vec2(corner[1])), glm::vec2(corner[2])), limitLo, limitHi);
            const glm::ivec2 first = glm::max(glm::ivec2(glm::floor(lo - 0.5f)), glm::ivec2(0));
            const glm::ivec2 last = glm::min(glm::ivec2(glm::floor(hi - 0.5f)) + 1, glm::ivec2(size - 1));
            for (int iy = first.y; iy <= last.y; ++iy)
                for (int ix = first.x; ix <= last.x; ++ix) {
                    const float depth = shader::thicknessTexelDepth(glm::vec3(corner[0]), glm::vec3(corner[1]), glm::vec3(corner[2]),
                                                                    float(ix), float(iy));
                    if (depth < 0.0f) continue;
                    uint32_t& texel = map[size_t(iy) * size + ix];
                    texel = std::min(texel, std::bit_cast<uint32_t>(depth));
                }
        }
    }
    return maps;
}

std::vector<glm::vec4> thicknessShade(const std::vector<glm::vec3>& positions, const std::vector<glm::vec3>& normals,
                                      const std::vector<uint32_t>& maps, const shader::ThicknessParams& p,
                                      const shader::LightList& lights, bool transmit) {
    const int size = p.counts.x;
    auto mapDepth = [&](int l, int ix, int iy) {
        if (ix < 0 || iy < 0 || ix >= size || iy >= size) return -1.0f;
        const uint32_t v = maps[size_t(l) * size * size + size_t(iy) * size + ix];
        return v == STEPMAP_THICKNESS_EMPTY ? -1.0f : std::bit_cast<float>(v);
    };
    std::vector<glm::vec4> radiance(positions.size());
    for (size_t i = 0; i < positions.size(); ++i) {
        const glm::vec3 pos = positions[i];
        const float len = glm::length(normals[i]);
        const glm::vec3 n = len > 0.0f ? normals[i] / len : glm::vec3(0.0f);
        glm::vec3 sum(0.0f);
        for (int l = 0; l < p.counts.y; ++l) {
            const glm::vec4 m = shader::thicknessMapPoint(p.mapOrigin[l], p.mapU[l], p.mapV[l], p.mapW[l], float(size), pos);
            float front = -1.0f;
            if (m.w != 0.0f) {
                const glm::ivec2 texel(glm::floor(glm::clamp(glm::vec2(m), glm::vec2(-2.0f), glm::vec2(float(size) + 2.0f))));
                front = mapDepth(l, texel.x, texel.y);
                if (front < 0.0f)
                    for (int dy = -1; dy <= 1; ++dy)
                        for (int dx = -1; dx <= 1; ++dx) {
                            const float f = mapDepth(l, texel.x + dx, texel.y + dy);
                            if (f >= 0.0f && (front < 0.0f || f < front)) front = f;
                        }
            }
            const float texelSize = shader::thicknessTexelSize(p.mapOrigin[l], p.mapU[l], p.mapW[l], float(size), pos);
            sum += shader::thicknessRadiance(lights.lights[l], pos, n, m.z, front, texelSize, glm::vec3(p.absorption),
                                             glm::vec3(p.reducedExtinction), p.reducedExtinction.w, p.absorption.w, transmit);
        }
        radiance[i] = glm::vec4(sum, 1.0f);
    }
    return radiance;
}

} // namespace stepmap::reference
