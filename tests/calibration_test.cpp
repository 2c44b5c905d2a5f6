// The calibration mappings (engine/core/material.h): physical parameters to step cost, and
// exp(-w) to displayed radiance; the scene-file field that selects one; and the fitted scales
// against the fit's record (tests/data/references/calibration.json).
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/material.h"
#include "scene/scene.h"
#include "test_assets.h"

using namespace stepmap;

namespace {

Material grey(float sigmaS, float sigmaA, Calibration c) {
    Material m;
    m.sigmaS = glm::vec3(sigmaS);
    m.sigmaA = glm::vec3(sigmaA);
    m.calibration = c;
    return m;
}

TEST(Calibration, PaperIsEquationThreeWithIsotropicPhase) {
    // (sigma_s + sigma_a) / (4 pi): 100 + 5 = 105 -> 8.3556
    Material m = grey(100.0f, 5.0f, Calibration::Paper);
    EXPECT_NEAR(stepCostPerUnit(m, 0), 105.0 / (4.0 * std::numbers::pi), 1e-5);
    EXPECT_NEAR(kIsotropicPhase, 1.0 / (4.0 * std::numbers::pi), 1e-8); // float: one ulp is 7e-9 here
    EXPECT_EQ(radianceScale(m), 1.0f);
    // The scaled variant keeps the paper's cost and only changes the display scale.
    Material s = grey(100.0f, 5.0f, Calibration::PaperScaled);
    EXPECT_EQ(stepCostPerUnit(s, 0), stepCostPerUnit(m, 0));
    EXPECT_EQ(radianceScale(s), kPaperScaledRadianceScale);
}

TEST(Calibration, DiffusionIsTheEffectiveTransportCoefficient) {
    // sqrt(3 sigma_a (sigma_a + sigma_s')) with g = 0: sqrt(3 * 5 * 105) = 39.686
    Material m = grey(100.0f, 5.0f, Calibration::Diffusion);
    EXPECT_NEAR(stepCostPerUnit(m, 0), std::sqrt(3.0 * 5.0 * 105.0), 1e-4);
    EXPECT_NEAR(stepCostPerUnit(m, 0), 39.6863, 1e-3);
    EXPECT_EQ(radianceScale(m), kDiffusionRadianceScale);
    // No absorption: diffusion does not attenuate at all.
    EXPECT_EQ(stepCostPerUnit(grey(100.0f, 0.0f, Calibration::Diffusion), 0), 0.0f);
    // Pure absorber: sqrt(3) sigma_a (diffusion's limit, not Beer-Lambert's sigma_a).
    EXPECT_NEAR(stepCostPerUnit(grey(0.0f, 2.0f, Calibration::Diffusion), 0), std::sqrt(3.0) * 2.0, 1e-5);
}

TEST(Calibration, BothScaleLinearlyWithDensityAndPerChannel) {
    for (Calibration c : {Calibration::Paper, Calibration::PaperScaled, Calibration::Diffusion}) {
        Material m;
        m.sigmaS = {60.0f, 80.0f, 100.0f};
        m.sigmaA = {2.0f, 4.0f, 8.0f};
        m.calibration = c;
        for (int ch = 0; ch < 3; ++ch) {
            float base = stepCostPerUnit(m, ch);
            EXPECT_GT(base, 0.0f);
            EXPECT_NEAR(stepCostPerUnit(m, ch, 3.5f), 3.5f * base, 1e-4f * base);
            EXPECT_EQ(stepCostPerUnit(m, ch, 0.0f), 0.0f);
        }
        // A redder-scattering material (less absorption in red) costs less in red.
        EXPECT_LT(stepCostPerUnit(m, 0), stepCostPerUnit(m, 2));
    }
}

TEST(Calibration, DiffusionAttenuatesMoreThanThePaperForAbsorbingMarble) {
    // For the default marble (albedo 0.95) diffusion theory decays ~4.7x faster per unit.
    Material p = grey(100.0f, 5.0f, Calibration::Paper), d = grey(100.0f, 5.0f, Calibration::Diffusion);
    EXPECT_NEAR(stepCostPerUnit(d, 0) / stepCostPerUnit(p, 0), 4.7497, 1e-3);
}

TEST(Calibration, SceneFieldSelectsTheMapping) {
    auto parse = [](const std::string& cal) {
        return parseScene(R"({"mesh": "procedural:sphere", "material": {"calibration": ")" + cal + R"("}})", "s.json", ".");
    };
    auto paper = parse("paper"), scaled = parse("paper_scaled"), diffusion = parse("diffusion");
    ASSERT_TRUE(paper && scaled && diffusion);
    EXPECT_EQ(paper->material.calibration, Calibration::Paper);
    EXPECT_EQ(scaled->material.calibration, Calibration::PaperScaled);
    EXPECT_EQ(diffusion->material.calibration, Calibration::Diffusion);
    auto none = parseScene(R"({"mesh": "procedural:sphere"})", "s.json", ".");
    ASSERT_TRUE(none);
    EXPECT_EQ(none->material.calibration, Calibration::Paper) << "the default is the paper's literal mapping";
    auto bad = parse("magic");
    ASSERT_FALSE(bad);
    EXPECT_EQ(bad.error().message,
              "s.json: material.calibration: unknown calibration \"magic\" (expected paper, paper_scaled or diffusion)");
    auto notString = parseScene(R"({"mesh": "procedural:sphere", "material": {"calibration": 3}})", "s.json", ".");
    ASSERT_FALSE(notString);
    EXPECT_NE(notString.error().message.find("material.calibration"), std::string::npos);
}

TEST(Calibration, CompiledScalesAreTheRecordedFit) {
    std::ifstream in(test::sourceDir() / "tests" / "data" / "references" / "calibration.json");
    ASSERT_TRUE(in) << "tests/data/references/calibration.json is missing (tools/accuracy/fit_calibration.py writes it)";
    std::stringstream text;
    text << in.rdbuf();
    nlohmann::json fit = nlohmann::json::parse(text.str());
    ASSERT_FALSE(fit.at("training").empty());
    double paper = fit.at("calibrations").at("paper_scaled").at("radiance_scale").get<double>();
    double diffusion = fit.at("calibrations").at("diffusion").at("radiance_scale").get<double>();
    EXPECT_GT(paper, 0.0);
    EXPECT_GT(diffusion, 0.0);
    EXPECT_NEAR(kPaperScaledRadianceScale, paper, 1e-6 * paper) << "rerun tools/accuracy/fit_calibration.py and rebuild";
    EXPECT_NEAR(kDiffusionRadianceScale, diffusion, 1e-6 * diffusion) << "rerun tools/accuracy/fit_calibration.py and rebuild";
}

TEST(Calibration, SceneRadianceScaleReplacesTheCalibrationsScaleOnly) {
    for (Calibration c : {Calibration::Paper, Calibration::PaperScaled, Calibration::Diffusion}) {
        Material m = grey(20.0f, 1.0f, c);
        Material o = m;
        o.radianceScaleOverride = 0.125f;
        EXPECT_EQ(radianceScale(o), 0.125f) << calibrationName(c);
        EXPECT_EQ(stepCostPerUnit(o, 0), stepCostPerUnit(m, 0)) << "the step cost stays the calibration's";
    }
    auto scene = parseScene(R"({"mesh": "procedural:sphere", "material": {"calibration": "diffusion", "radiance_scale": 0.03}})",
                            "s.json", ".");
    ASSERT_TRUE(scene) << scene.error().message;
    EXPECT_EQ(radianceScale(scene->material), 0.03f);
    EXPECT_EQ(scene->material.calibration, Calibration::Diffusion);
}

// Methods of tools/accuracy/methods.json marked "fitted_scale" (a propagation variant with a
// calibration's step cost and a radiance scale of its own) take that scale from calibration.json's
// "variants", which fit_calibration.py writes from the same training scenes as the compiled scales.
TEST(Calibration, VariantScalesAreRecordedForEveryFittedMethod) {
    auto readJson = [](const std::filesystem::path& p) {
        std::ifstream in(p);
        EXPECT_TRUE(in) << p << " is missing";
        std::stringstream text;
        text << in.rdbuf();
        return nlohmann::json::parse(text.str(), nullptr, true, true);
    };
    nlohmann::json fit = readJson(test::sourceDir() / "tests" / "data" / "references" / "calibration.json");
    nlohmann::json methods = readJson(test::sourceDir() / "tools" / "accuracy" / "methods.json");
    int fitted = 0;
    for (const auto& m : methods.at("methods")) {
        if (!m.value("fitted_scale", false) || !m.value("enabled", true)) continue;
        ++fitted;
        const std::string name = m.at("name").get<std::string>();
        ASSERT_TRUE(fit.contains("variants") && fit["variants"].contains(name))
            << name << ": no fitted scale in calibration.json (run tools/accuracy/fit_calibration.py --methods " << name << ")";
        const auto& v = fit["variants"][name];
        double k = v.at("radiance_scale").get<double>();
        EXPECT_GT(k, 0.0) << name;
        // The record says which scene overrides it was fitted for: the method's own.
        EXPECT_EQ(v.at("scene"), m.at("scene")) << name << ": methods.json changed since the fit; refit it";
        // The method's scene with the scale parses, and the scale is what the renderer shows.
        nlohmann::json scene = m.at("scene");
        scene["mesh"] = "procedural:sphere";
        scene["material"]["radiance_scale"] = k;
        auto parsed = parseScene(scene.dump(), name + ".json", ".");
        ASSERT_TRUE(parsed) << parsed.error().message;
        EXPECT_NEAR(radianceScale(parsed->material), k, 1e-6 * k) << name;
    }
    EXPECT_GT(fitted, 0) << "methods.json has no method with a fitted scale (multi_4_diffusion, softmin_0.05_diffusion)";
}

} // namespace
