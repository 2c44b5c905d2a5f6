// The first minute of a new user: --mesh framing (the model upright in its own orientation, the
// camera on its box centre, filling a sensible part of the image), the measured material presets
// and their unit conversion, exposure and tone mapping, and the default scene's PNG with auto
// exposure for every propagation method.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "gpu_fixture.h"
#include "render/image_look.h"
#include "render/renderer.h"
#include "scene/framing.h"
#include "scene/material_presets.h"
#include "scene/mesh_io.h"
#include "scene/scene.h"
#include "test_assets.h"

namespace stepmap {
namespace {

// The models a user is most likely to try, framed as --mesh frames them.
TEST(Framing, ModelsAreUprightCentredAndFillASensiblePartOfTheImage) {
    for (const char* name : {"bunny.glb", "dragon.glb", "buddha.glb", "deforming/CesiumMan.glb"}) {
        STEPMAP_REQUIRE_ASSET(name);
        auto mesh = loadGltf(test::assetPath(name));
        ASSERT_TRUE(mesh) << mesh.error().message;
        normaliseMesh(*mesh);
        for (glm::ivec2 size : {glm::ivec2(256, 256), glm::ivec2(800, 600), glm::ivec2(480, 640)}) {
            Scene scene = defaultScene();
            scene.mesh = std::move(*mesh);
            scene.imageSize = size;
            frameMesh(scene);
            EXPECT_EQ(scene.transform.rotationDegrees, glm::vec3(0.0f)) << name; // the mesh's own orientation
            EXPECT_EQ(scene.transform.scale, 1.0f);
            const Bounds box = scene.mesh.bounds();
            EXPECT_LT(glm::length(scene.camera.target - box.center()), 1e-6f) << name;
            ASSERT_TRUE(checkObjectInView(scene)) << name;
            // The object's screen box from every vertex.
            const glm::mat4 vp = scene.camera.projection(float(size.x) / float(size.y)) * scene.camera.view();
            glm::vec2 lo(1e9f), hi(-1e9f);
            for (const glm::vec3& p : scene.mesh.positions) {
                const glm::vec4 clip = vp * glm::vec4(p, 1.0f);
                ASSERT_GT(clip.w, 0.0f);
                const glm::vec2 pixel = (glm::vec2(clip) / clip.w * 0.5f + 0.5f) * glm::vec2(size);
                lo = glm::min(lo, pixel);
                hi = glm::max(hi, pixel);
            }
            const float shorter = float(std::min(size.x, size.y));
            const float cover = std::max(hi.x - lo.x, hi.y - lo.y) / shorter;
            std::printf("%s at %dx%d: the screen box covers %.0f %% of the shorter side\n", name, size.x, size.y, 100.0f * cover);
            EXPECT_GE(cover, 0.4f) << name;
            EXPECT_LE(cover, 0.9f) << name;
            EXPECT_GE(lo.x, 0.0f);
            EXPECT_GE(lo.y, 0.0f);
            EXPECT_LE(hi.x, float(size.x));
            EXPECT_LE(hi.y, float(size.y));
            // Back-lit: the light's way is 140 degrees from the camera's.
            const glm::vec3 toCamera = glm::normalize(scene.camera.position - box.center());
            EXPECT_NEAR(glm::degrees(std::acos(glm::dot(toCamera, -scene.light.direction))), 140.0f, 10.0f);
            mesh = std::move(scene.mesh);
        }
    }
}

// The coefficients per world unit are the table's per-mm values times size_mm over the object's
// longest side (and over transform.scale): checked against the table for every preset.
TEST(MaterialPresets, UnitConversionFollowsTheTable) {
    const Mesh box = makeBox({1.0f, 0.5f, 0.25f}); // longest side 2 units
    EXPECT_EQ(materialPresets().size(), 11u);
    for (const MaterialPreset& p : materialPresets()) {
        Material m;
        ASSERT_TRUE(applyMaterialPreset(p, 60.0, box, 1.0f, m));
        for (int c = 0; c < 3; ++c) {
            EXPECT_FLOAT_EQ(m.sigmaS[c], p.reducedScattering[c] * 30.0f) << p.name; // 60 mm over 2 units
            EXPECT_FLOAT_EQ(m.sigmaA[c], p.absorption[c] * 30.0f) << p.name;
        }
        EXPECT_EQ(m.g, 0.0f);
        Material scaled;
        ASSERT_TRUE(applyMaterialPreset(p, 60.0, box, 4.0f, scaled));
        EXPECT_FLOAT_EQ(scaled.sigmaS.x * 4.0f, m.sigmaS.x); // per world unit: the object is 4x larger there
        EXPECT_EQ(findMaterialPreset(p.name), &p);
    }
    // Spot checks against Jensen et al. 2001, Table 1 (per mm).
    EXPECT_EQ(findMaterialPreset("marble")->reducedScattering, glm::vec3(2.19f, 2.62f, 3.00f));
    EXPECT_EQ(findMaterialPreset("marble")->absorption, glm::vec3(0.0021f, 0.0041f, 0.0071f));
    EXPECT_EQ(findMaterialPreset("skin1")->absorption, glm::vec3(0.032f, 0.17f, 0.48f));
    EXPECT_EQ(findMaterialPreset("wholemilk")->reducedScattering, glm::vec3(2.55f, 3.21f, 3.77f));
    EXPECT_EQ(findMaterialPreset("jade"), nullptr);
    Material m;
    EXPECT_FALSE(applyMaterialPreset(*findMaterialPreset("marble"), 0.0, box, 1.0f, m));
}

TEST(MaterialPresets, SceneFileKeys) {
    auto s = parseScene(R"({"mesh": "procedural:box", "normalise": true, "material": {"preset": "skin2", "size_mm": 80}})", "t.json", ".");
    ASSERT_TRUE(s) << s.error().message;
    const float longest = std::max({s->mesh.bounds().extent().x, s->mesh.bounds().extent().y, s->mesh.bounds().extent().z});
    EXPECT_NEAR(s->material.sigmaS.y, 1.59f * 80.0f / longest, 1e-3f);
    EXPECT_NEAR(s->material.sigmaA.z, 0.145f * 80.0f / longest, 1e-4f);
    auto fallback = parseScene(R"({"mesh": "procedural:box", "material": {"preset": "potato"}})", "t.json", ".");
    ASSERT_TRUE(fallback);
    const float boxLongest = std::max({fallback->mesh.bounds().extent().x, fallback->mesh.bounds().extent().y, fallback->mesh.bounds().extent().z});
    EXPECT_NEAR(fallback->material.sigmaS.x, 0.68f * float(kDefaultPresetSizeMm) / boxLongest, 1e-3f);
    struct Bad {
        const char* text;
        const char* message;
    };
    for (const Bad& b : {Bad{R"({"mesh": "procedural:box", "material": {"preset": "jade"}})", "material.preset: unknown preset \"jade\""},
                         Bad{R"({"mesh": "procedural:box", "material": {"preset": "marble", "sigma_s": 3}})",
                             "material.sigma_s: cannot be combined with material.preset"},
                         Bad{R"({"mesh": "procedural:box", "material": {"size_mm": 3}})", "material.size_mm: only with material.preset"},
                         Bad{R"({"mesh": "procedural:box", "material": {"preset": "marble", "size_mm": -1}})",
                             "material.size_mm: must be in [0.01, 1e6] millimetres"}}) {
        auto r = parseScene(b.text, "t.json", ".");
        ASSERT_FALSE(r) << b.text;
        EXPECT_NE(r.error().message.find(b.message), std::string::npos) << r.error().message;
    }
}

TEST(ImageLook, ToneMapsAndExposure) {
    // PBR Neutral leaves dark values (no channel below 0.08) alone until the shoulder at 0.76.
    const glm::vec3 mid(0.3f, 0.5f, 0.7f);
    const glm::vec3 n = shader::tonemapNeutral(mid);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(n[c], mid[c] - 0.04f, 1e-6f);
    // Both tone maps stay in [0, 1] and rise monotonically.
    float lastNeutral = 0.0f, lastAces = 0.0f;
    for (float x = 0.0f; x < 100.0f; x = x * 1.2f + 0.01f) {
        const float a = shader::acesChannel(x), b = shader::tonemapNeutral(glm::vec3(x)).x;
        EXPECT_GE(a, lastAces);
        EXPECT_GE(b, lastNeutral - 1e-6f);
        EXPECT_LE(a, 1.0f);
        EXPECT_LE(b, 1.0f);
        lastAces = a;
        lastNeutral = b;
    }
    // Exposure: 2^EV, the background untouched.
    const glm::vec3 bg(0.02f, 0.02f, 0.025f);
    std::vector<float> rgba{0.1f, 0.2f, 0.3f, 1.0f, bg.r, bg.g, bg.b, 1.0f};
    ImageLook look;
    look.exposureEv = 2.0f;
    applyImageLook(rgba, bg, look);
    EXPECT_FLOAT_EQ(rgba[0], 0.4f);
    EXPECT_FLOAT_EQ(rgba[2], 1.2f);
    EXPECT_FLOAT_EQ(rgba[4], bg.r);
    Tonemap t;
    EXPECT_TRUE(parseTonemap("aces", t) && t == Tonemap::Aces);
    EXPECT_FALSE(parseTonemap("filmic", t));
}

// Auto exposure on an image with a few very bright pixels: at most 1.5 % clipped, mean level at
// most 55 %, and the exposure as high as those allow (1/4 EV more breaks one of them).
TEST(ImageLook, AutoExposureBounds) {
    const glm::vec3 bg(0.0f);
    std::vector<float> rgba;
    for (int i = 0; i < 1000; ++i) {
        const float v = i < 15 ? 50.0f : 0.001f * float(1 + i % 97);
        rgba.insert(rgba.end(), {v, v * 0.8f, v * 0.6f, 1.0f});
    }
    for (Tonemap t : {Tonemap::None, Tonemap::Neutral, Tonemap::Aces}) {
        const AutoExposure a = autoExposureEv(rgba, bg, t);
        EXPECT_EQ(a.objectPixels, 1000u);
        EXPECT_LE(a.clippedShare, kAutoExposureClipped);
        EXPECT_LE(a.meanLevel, kAutoExposureMeanLevel);
        const AutoExposure more = measureLook(rgba, bg, a.exposureEv + 0.25f, t);
        EXPECT_TRUE(more.clippedShare > kAutoExposureClipped || more.meanLevel > kAutoExposureMeanLevel) << tonemapName(t);
        std::printf("tonemap %s: %+.3f EV, %.1f %% clipped, mean level %.0f %%\n", tonemapName(t), a.exposureEv,
                    100.0 * a.clippedShare, 100.0 * a.meanLevel);
    }
}

class FirstMinute : public test::GpuTest {};

// The default scene's PNG with --exposure auto (and the tone map it implies, neutral): at most 2 %
// of the object's pixels clipped and its mean level between 20 % and 70 % of full scale, for every
// propagation method. With no tone map or ACES the bounds on clipping and the mean's top hold too.
TEST_F(FirstMinute, DefaultSceneWithAutoExposureForEveryMethod) {
    for (PropagationMethod method : {PropagationMethod::Exact, PropagationMethod::Softmin, PropagationMethod::Multi, PropagationMethod::Fluence}) {
        Scene scene = defaultScene();
        scene.resolution = 24;
        scene.propagation.method = method;
        if (method == PropagationMethod::Softmin) scene.propagation.temperature = 0.05f;
        auto r = Renderer::create(ctx(), scene, RenderOptions{});
        ASSERT_TRUE(r) << r.error().message;
        ASSERT_TRUE((*r)->renderFrame());
        std::vector<float> rgba;
        ASSERT_TRUE((*r)->readImage(rgba));
        for (Tonemap t : {Tonemap::None, Tonemap::Neutral, Tonemap::Aces}) {
            ImageLook look;
            look.autoExposure = true;
            look.tonemap = t;
            std::vector<float> shown = rgba;
            AutoExposure chosen;
            applyImageLook(shown, scene.background, look, &chosen);
            const AutoExposure after = measureLook(shown, scene.background, 0.0f, Tonemap::None);
            std::printf("method %d, tonemap %s: %+.3f EV, %.2f %% clipped, mean %.0f %%\n", int(method), tonemapName(t),
                        chosen.exposureEv, 100.0 * after.clippedShare, 100.0 * after.meanLevel);
            EXPECT_GT(after.objectPixels, 1000u);
            EXPECT_LE(after.clippedShare, 0.02);
            EXPECT_LE(after.meanLevel, 0.7);
            if (t == Tonemap::Neutral) {
                EXPECT_GE(after.meanLevel, 0.2);
            }
        }
    }
}

// The look the draw applies for a display (Renderer::setDisplayLook, the viewer's) against the CPU
// look of the PNG writer (applyImageLook) on the linear frame: the same colours, background kept;
// the linear frame comes back when the look is reset.
TEST_F(FirstMinute, DisplayLookInTheDrawMatchesTheImageLook) {
    Scene scene = defaultScene();
    scene.resolution = 16;
    scene.imageSize = {96, 72};
    auto r = Renderer::create(ctx(), scene, RenderOptions{});
    ASSERT_TRUE(r) << r.error().message;
    ASSERT_TRUE((*r)->renderFrame());
    std::vector<float> linear;
    ASSERT_TRUE((*r)->readImage(linear));
    for (Tonemap t : {Tonemap::None, Tonemap::Neutral, Tonemap::Aces}) {
        for (float ev : {-1.5f, 0.0f, 2.25f}) {
            (*r)->setDisplayLook(ev, t);
            ASSERT_TRUE((*r)->renderFrame());
            std::vector<float> drawn;
            ASSERT_TRUE((*r)->readImage(drawn));
            std::vector<float> expected = linear;
            ImageLook look;
            look.exposureEv = ev;
            look.tonemap = t;
            applyImageLook(expected, scene.background, look);
            ASSERT_EQ(drawn.size(), expected.size());
            float worst = 0.0f;
            for (size_t i = 0; i < drawn.size(); ++i)
                worst = std::max(worst, std::abs(drawn[i] - expected[i]) / std::max(1.0f, std::abs(expected[i])));
            // The colour image is half float: 2^-10 relative.
            EXPECT_LE(worst, 1.0f / 1024.0f) << tonemapName(t) << " " << ev << " EV";
        }
    }
    (*r)->setDisplayLook(0.0f, Tonemap::None);
    ASSERT_TRUE((*r)->renderFrame());
    std::vector<float> again;
    ASSERT_TRUE((*r)->readImage(again));
    EXPECT_EQ(again, linear);
}

} // namespace
} // namespace stepmap
