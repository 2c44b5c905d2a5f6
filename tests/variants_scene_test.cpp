// Scene-file keys of the method variants (issue 6): "lights" (point, spot, several) and
// "propagation" (soft-min), and their
// errors, which name the file and the key path. CPU only.
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "scene/scene.h"

namespace stepmap {
namespace {

TEST(SceneLights, AListOfPointSpotAndDirectionalLights) {
    const char* text = R"({
      "mesh": "procedural:sphere",
      "lights": [
        {"type": "point", "position": [0, 0, -2], "colour": [1, 0.5, 0.25], "intensity": 4},
        {"type": "spot", "position": [2, 0, 0], "direction": [-2, 0, 0], "angle_degrees": 20, "soft_degrees": 3},
        {"direction": [0, 0, 3]},
        {"type": "spot", "position": [0, 2, 0], "direction": [0, -1, 0], "angle_degrees": 2}
      ]
    })";
    Expected<Scene> r = parseScene(text, "lights.json", ".");
    ASSERT_TRUE(r) << r.error().message;
    const std::vector<Light> lights = r->lights();
    ASSERT_EQ(lights.size(), 4u);
    EXPECT_EQ(lights[0].type, LightType::Point);
    EXPECT_EQ(lights[0].position, glm::vec3(0, 0, -2));
    EXPECT_EQ(lights[0].colour, glm::vec3(1, 0.5f, 0.25f));
    EXPECT_EQ(lights[0].intensity, 4.0f);
    EXPECT_EQ(lights[1].type, LightType::Spot);
    EXPECT_EQ(lights[1].direction, glm::vec3(-1, 0, 0)); // normalised
    EXPECT_EQ(lights[1].spotAngleDegrees, 20.0f);
    EXPECT_EQ(lights[1].spotSoftDegrees, 3.0f);
    EXPECT_EQ(lights[2].type, LightType::Directional);
    EXPECT_EQ(lights[2].direction, glm::vec3(0, 0, 1));
    EXPECT_EQ(lights[2].intensity, 1.0f);       // each list entry starts from the defaults
    EXPECT_EQ(lights[3].spotSoftDegrees, 2.0f); // the default soft edge, held within the cone
    EXPECT_EQ(r->light.type, LightType::Point); // the first light is Scene::light
}

TEST(SceneLights, TheSingleLightKeyStillWorks) {
    Expected<Scene> r =
        parseScene(R"({"mesh": "procedural:sphere", "light": {"type": "point", "position": [1, 2, 3]}})",
                   "one.json", ".");
    ASSERT_TRUE(r) << r.error().message;
    EXPECT_EQ(r->lights().size(), 1u);
    EXPECT_EQ(r->light.type, LightType::Point);
    EXPECT_EQ(r->light.position, glm::vec3(1, 2, 3));
    Expected<Scene> d = parseScene(R"({"mesh": "procedural:sphere"})", "none.json", ".");
    ASSERT_TRUE(d);
    EXPECT_EQ(d->lights().size(), 1u);
    EXPECT_EQ(d->light.type, LightType::Directional);
}

TEST(SceneLights, ErrorsNameTheKeyPath) {
    const std::vector<std::pair<std::string, std::string>> cases = {
        {R"("lights": {})", "lights: expected a list of lights, got object"},
        {R"("lights": [])", "lights: must hold at least one light"},
        {R"("lights": [{}, {}, {}, {}, {}, {}, {}, {}, {}])", "lights: at most 8 lights, got 9"},
        {R"("lights": [3])", "lights[0]: expected an object, got number"},
        {R"("lights": [{}, {"kind": "point"}])", "lights[1].kind: unknown key"},
        {R"("lights": [{"type": "area"}])",
         "lights[0].type: unknown light type \"area\" (expected directional, point or spot)"},
        {R"("lights": [{"type": "point"}])", "lights[0].position: required for a point light"},
        {R"("lights": [{"type": "point", "position": [0, 0, 1], "direction": [0, 0, 1]}])",
         "lights[0].direction: a point light shines every way"},
        {R"("lights": [{"type": "point", "position": [0, 0, 1], "angle_degrees": 10}])",
         "lights[0].angle_degrees: only a spot light has a cone"},
        {R"("lights": [{"position": [0, 0, 1]}])", "lights[0].position: a directional light has no position"},
        {R"("lights": [{"type": "spot", "position": [0, 0, 1]}])",
         "lights[0].direction: required for a spot light"},
        {R"("lights": [{"type": "spot", "position": [0, 0, 1], "direction": [0, 0, 0]}])",
         "lights[0].direction: must be nonzero (the way the spot points)"},
        {R"("lights": [{"type": "spot", "position": [0, 0, 1], "direction": [0, 0, 1], "angle_degrees": 0}])",
         "lights[0].angle_degrees: must be in (0, 90], got 0"},
        {R"("lights": [{"type": "spot", "position": [0, 0, 1], "direction": [0, 0, 1], "angle_degrees": 10, "soft_degrees": 11}])",
         "lights[0].soft_degrees: must be in [0, angle_degrees = 10], got 11"},
        {R"("lights": [{"type": "point", "position": [0, "x", 1]}])",
         "lights[0].position[1]: expected a number, got string"},
        {R"("lights": [{"intensity": -1}])", "lights[0].intensity: must be >= 0, got -1"},
        {R"("light": {}, "lights": [{}])",
         "lights: give either \"light\" (one light) or \"lights\" (a list), not both"},
    };
    for (const auto& [keys, part] : cases) {
        const std::string text = R"({"mesh": "procedural:torus", )" + keys + "}";
        SCOPED_TRACE(text);
        Expected<Scene> r = parseScene(text, "bad.json", ".");
        ASSERT_FALSE(r);
        EXPECT_EQ(r.error().message.rfind("bad.json: ", 0), 0u) << r.error().message;
        EXPECT_NE(r.error().message.find(part), std::string::npos) << r.error().message;
    }
}

TEST(ScenePropagation, MethodAndTemperature) {
    Expected<Scene> d = parseScene(R"({"mesh": "procedural:torus"})", "d.json", ".");
    ASSERT_TRUE(d);
    EXPECT_EQ(d->propagation.method, PropagationMethod::Exact);
    EXPECT_FALSE(d->propagation.softmin());
    Expected<Scene> s = parseScene(
        R"({"mesh": "procedural:torus", "propagation": {"method": "softmin", "temperature": 0.25}})",
        "s.json", ".");
    ASSERT_TRUE(s) << s.error().message;
    EXPECT_EQ(s->propagation.method, PropagationMethod::Softmin);
    EXPECT_EQ(s->propagation.temperature, 0.25f);
    EXPECT_TRUE(s->propagation.softmin());
    Expected<Scene> z =
        parseScene(R"({"mesh": "procedural:torus", "propagation": {"method": "softmin", "temperature": 0}})",
                   "z.json", ".");
    ASSERT_TRUE(z);
    EXPECT_FALSE(z->propagation.softmin()); // tau = 0: the exact method
    Expected<Scene> e = parseScene(
        R"({"mesh": "procedural:torus", "propagation": {"method": "exact"}, "cutoff": 0.01})", "e.json", ".");
    ASSERT_TRUE(e);
    EXPECT_EQ(e->propagation.cutoffRadiance, 0.01f); // the cutoff key still applies
    Expected<Scene> m =
        parseScene(R"({"mesh": "procedural:torus", "propagation": {"method": "multi", "clusters": 6}})", "m.json", ".");
    ASSERT_TRUE(m) << m.error().message;
    EXPECT_TRUE(m->propagation.multi());
    EXPECT_EQ(m->propagation.clusters, 6);
    Expected<Scene> md = parseScene(R"({"mesh": "procedural:torus", "propagation": {"method": "multi"}})", "md.json", ".");
    ASSERT_TRUE(md);
    EXPECT_EQ(md->propagation.clusters, 4); // the default
}

TEST(ScenePropagation, ErrorsNameTheKeyPath) {
    const std::vector<std::pair<std::string, std::string>> cases = {
        {R"("propagation": 1)", "propagation: expected an object, got number"},
        {R"("propagation": {"method": "fast"})",
         "propagation.method: unknown method \"fast\" (expected exact, softmin, multi or fluence)"},
        {R"("propagation": {"clusters": 2})", "propagation.clusters: only for method \"multi\""},
        {R"("propagation": {"method": "multi", "clusters": 9})", "propagation.clusters: must be in [1, 8], got 9"},
        {R"("propagation": {"method": "multi", "clusters": 0})", "propagation.clusters: must be in [1, 8], got 0"},
        {R"("propagation": {"method": "multi", "clusters": 2.5})", "propagation.clusters"},
        {R"("propagation": {"method": "multi", "temperature": 1})", "propagation.temperature: only for method \"softmin\""},
        {R"("propagation": {"method": "softmin"})",
         "propagation.temperature: required for method \"softmin\""},
        {R"("propagation": {"temperature": 1})", "propagation.temperature: only for method \"softmin\""},
        {R"("propagation": {"method": "softmin", "temperature": 11})",
         "propagation.temperature: must be in [0, 10], got 11"},
        {R"("propagation": {"method": "softmin", "temperature": "hot"})",
         "propagation.temperature: expected a number, got string"},
        {R"("propagation": {"method": "softmin", "temperature": 1, "tau": 1})",
         "propagation.tau: unknown key"},
    };
    for (const auto& [keys, part] : cases) {
        const std::string text = R"({"mesh": "procedural:torus", )" + keys + "}";
        SCOPED_TRACE(text);
        Expected<Scene> r = parseScene(text, "bad.json", ".");
        ASSERT_FALSE(r);
        EXPECT_NE(r.error().message.find(part), std::string::npos) << r.error().message;
    }
}

} // namespace
} // namespace stepmap
