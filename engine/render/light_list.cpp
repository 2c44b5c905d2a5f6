#include "render/light_list.h"

#include <cmath>
#include <string>

namespace stepmap {

float lightIrradianceAt(const Light& light, glm::vec3 worldCentre) {
    if (light.type == LightType::Directional) return light.intensity;
    glm::vec3 d = worldCentre - light.position;
    float d2 = std::max(glm::dot(d, d), 1e-6f);
    return light.intensity / d2;
}

Expected<LightFrame> makeLightFrame(const std::vector<Light>& lights, const glm::mat4& objectToWorld,
                                    glm::vec3 worldCentre) {
    if (lights.empty()) return makeError("the scene has no light");
    if (lights.size() > STEPMAP_MAX_LIGHTS)
        return makeError("the scene has " + std::to_string(lights.size()) + " lights; at most " +
                         std::to_string(STEPMAP_MAX_LIGHTS) + " are supported");
    LightFrame frame;
    frame.list.count = glm::ivec4(int(lights.size()), 0, 0, 0);
    double total = 0.0;
    for (const Light& l : lights)
        total += lightIrradianceAt(l, worldCentre);
    const glm::mat4 objectFromWorld = glm::inverse(objectToWorld);
    const glm::mat3 linear = glm::inverse(glm::mat3(objectToWorld));
    const glm::vec3 objectCentre = glm::vec3(objectFromWorld * glm::vec4(worldCentre, 1.0f));
    for (size_t i = 0; i < lights.size(); ++i) {
        const Light& l = lights[i];
        const float e = lightIrradianceAt(l, worldCentre);
        frame.colour += e * l.colour;
        shader::LightParams& p = frame.list.lights[i];
        const float share = total > 0.0 ? float(e / total) : 1.0f / float(lights.size());
        p.weights = glm::vec4(share, 0.0f, kMaxLightFalloff, 0.0f);
        if (l.type == LightType::Directional) {
            p.place = glm::vec4(glm::normalize(linear * l.direction), float(STEPMAP_LIGHT_DIRECTIONAL));
            continue;
        }
        glm::vec3 position = glm::vec3(objectFromWorld * glm::vec4(l.position, 1.0f));
        glm::vec3 toCentre = objectCentre - position;
        p.weights.y = std::max(glm::dot(toCentre, toCentre), 1e-12f);
        if (l.type == LightType::Point) {
            p.place = glm::vec4(position, float(STEPMAP_LIGHT_POINT));
        } else {
            p.place = glm::vec4(position, float(STEPMAP_LIGHT_SPOT));
            float outer = glm::radians(l.spotAngleDegrees);
            float inner = glm::radians(std::max(l.spotAngleDegrees - l.spotSoftDegrees, 0.0f));
            p.axis = glm::vec4(glm::normalize(linear * l.direction), std::cos(outer));
            p.weights.w = std::cos(inner);
        }
    }
    return frame;
}

} // namespace stepmap
