// Stability where the method fails (issue 5), against the committed path-traced references in
// tests/data/references (never rendered here: no Mitsuba, no Python):
// - light angle and resolution: each case's relMSE and mean radiance ratio against the reference
//   stay within the margin of the numbers tests/stability_record recorded
//   (stability_recorded.json); every N gives a finite image with no unshaded vertex;
// - thin parts at low N: a plate thinner than a voxel keeps every vertex lit and finite; where a
//   part does vanish (buddha at N = 4) its vertices get exactly 0 and are counted, never NaN;
// - grazing and degenerate light: light parallel to faces, and no source at all, give a defined,
//   finite image.
#include <cmath>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "gpu_fixture.h"
#include "scene/mesh_io.h"
#include "stability.h"

using namespace stepmap;

namespace {

class Stability : public test::GpuTest {};

const nlohmann::json& recorded() {
    static const nlohmann::json doc = [] {
        std::ifstream in(test::referencesDir() / "stability_recorded.json");
        if (!in) return nlohmann::json();
        std::stringstream text;
        text << in.rdbuf();
        return nlohmann::json::parse(text.str());
    }();
    return doc;
}

void expectFinite(const std::vector<float>& values, const std::string& what) {
    size_t bad = 0;
    for (float v : values) bad += std::isfinite(v) ? 0 : 1;
    EXPECT_EQ(bad, 0u) << bad << " non-finite values in " << what;
}

class RecordedError : public test::GpuParamTest<test::StabilityCase> {};

TEST_P(RecordedError, StaysWithinTheRecordedMargin) {
    const test::StabilityCase& c = GetParam();
    auto doc = test::readReferenceJson(c.scene);
    ASSERT_TRUE(doc) << doc.error().message;
    std::string asset = test::referenceAsset(*doc);
    if (!asset.empty()) STEPMAP_REQUIRE_ASSET(asset);
    const nlohmann::json& rec = recorded();
    ASSERT_TRUE(rec.contains("cases")) << "tests/data/references/stability_recorded.json is missing or empty; "
                                          "run tools/accuracy/record-stability.sh";
    ASSERT_TRUE(rec["cases"].contains(test::caseKey(c)))
        << test::caseKey(c) << " is not recorded; run tools/accuracy/record-stability.sh";
    const nlohmann::json& r = rec["cases"][test::caseKey(c)];
    const nlohmann::json& margin = rec["margin"];

    auto scene = test::loadReferenceScene(c.scene, c.resolution, test::calibrationByName(c.calibration));
    ASSERT_TRUE(scene) << scene.error().message;
    auto ref = test::loadReferenceImage(c.scene);
    ASSERT_TRUE(ref) << ref.error().message;
    auto result = test::renderScene(ctx(), *scene);
    ASSERT_TRUE(result) << result.error().message;

    expectFinite(result->rgba, "the image");
    expectFinite(result->vertexRadiance, "the vertex radiance");
    EXPECT_EQ(result->stats.unshadedVertices, 0u) << "a vertex lost every surface voxel near it";
    test::ReferenceMetrics m = test::compareToReference(*ref, result->rgba);
    ASSERT_GT(m.pixels, 0);
    ASSERT_TRUE(std::isfinite(m.relMse) && std::isfinite(m.ratio));
    EXPECT_GT(m.meanTest, 0.0) << "the object went black";

    double recMse = r["rel_mse"], recRatio = r["ratio"];
    double allowedMse = recMse * (1.0 + margin["rel_mse"].get<double>()) + margin["rel_mse_abs"].get<double>();
    EXPECT_LE(m.relMse, allowedMse) << test::caseKey(c) << ": relMSE grew from the recorded " << recMse;
    EXPECT_NEAR(m.ratio, recRatio, margin["ratio"].get<double>() * recRatio)
        << test::caseKey(c) << ": mean radiance / reference moved from the recorded " << recRatio;
}

INSTANTIATE_TEST_SUITE_P(References, RecordedError, ::testing::ValuesIn(test::stabilityCases()),
                         [](const ::testing::TestParamInfo<test::StabilityCase>& p) {
                             return p.param.group + "_" + p.param.scene + "_" + p.param.calibration + "_N" +
                                    std::to_string(p.param.resolution);
                         });

// The recorded sweep itself shows the paper's finding: the back-lit bunny gets brighter as N
// grows (the shortest path gets shorter as the 26-neighbourhood approximates straight lines
// better), and no N is wildly off.
TEST(RecordedNumbers, ResolutionSweepIsFiniteAndBrightensWithN) {
    const nlohmann::json& rec = recorded();
    ASSERT_TRUE(rec.contains("cases")) << "run tools/accuracy/record-stability.sh";
    double previous = 0.0;
    for (int n : {16, 24, 32, 48, 64, 96, 128}) {
        std::string key = "resolution/bunny_back/paper/N" + std::to_string(n);
        ASSERT_TRUE(rec["cases"].contains(key)) << key;
        double ratio = rec["cases"][key]["ratio"];
        EXPECT_TRUE(std::isfinite(ratio) && ratio > 0.0) << key;
        EXPECT_GE(ratio, previous * 0.98) << key << ": dimmer than the N before it";
        previous = ratio;
    }
}

class ThinParts : public test::GpuParamTest<int> {};

// The plate is 0.05 thick: thinner than a voxel for N < 20. The grid is centred on the object,
// so a voxel centre lies inside the plate at every N and it never vanishes; back-lit, it is
// optically thin, so every vertex must receive light.
TEST_P(ThinParts, PlateThinnerThanAVoxelKeepsEveryVertexLit) {
    int n = GetParam();
    auto scene = test::loadReferenceScene("plate_back", n, Calibration::Paper);
    ASSERT_TRUE(scene) << scene.error().message;
    auto result = test::renderScene(ctx(), *scene);
    ASSERT_TRUE(result) << result.error().message;
    expectFinite(result->rgba, "the image");
    expectFinite(result->vertexRadiance, "the vertex radiance");
    EXPECT_EQ(result->stats.unshadedVertices, 0u);
    EXPECT_GT(result->stats.solidVoxels, 0u);
    size_t black = 0;
    for (float v : result->vertexRadiance) black += v > 0.0f ? 0 : 1;
    EXPECT_EQ(black, 0u) << black << " of " << result->vertexRadiance.size() << " plate vertices are black at N=" << n;
}

INSTANTIATE_TEST_SUITE_P(Resolutions, ThinParts, ::testing::Values(4, 6, 8, 12, 16, 24, 32, 64));

class ThinMeshes : public test::GpuParamTest<std::string> {};

// Stated behaviour for parts thinner than a voxel: a part survives when a voxel centre lies in
// it; otherwise its vertices take the radiance of the surface voxels within two voxels. From
// N = 6 on no vertex of the reference meshes is left without one.
TEST_P(ThinMeshes, NoVertexLosesItsVoxelFromNSix) {
    std::string name = GetParam();
    auto doc = test::readReferenceJson(name);
    ASSERT_TRUE(doc);
    STEPMAP_REQUIRE_ASSET(test::referenceAsset(*doc));
    for (int n : {6, 8, 12, 16}) {
        auto scene = test::loadReferenceScene(name, n, Calibration::Paper);
        ASSERT_TRUE(scene) << scene.error().message;
        auto result = test::renderScene(ctx(), *scene);
        ASSERT_TRUE(result) << result.error().message;
        expectFinite(result->vertexRadiance, name + " vertex radiance");
        EXPECT_EQ(result->stats.unshadedVertices, 0u) << name << " N=" << n;
    }
}

INSTANTIATE_TEST_SUITE_P(References, ThinMeshes, ::testing::Values("bunny_back", "dragon_back", "buddha_side"));

// Below that, parts do vanish: the buddha at N = 4 loses its thin parts. Their vertices get
// exactly 0 (drawn black) and are counted in the stats; nothing is NaN.
TEST_F(Stability, VanishedPartsGiveZeroNotNaN) {
    auto doc = test::readReferenceJson("buddha_side");
    ASSERT_TRUE(doc);
    STEPMAP_REQUIRE_ASSET(test::referenceAsset(*doc));
    auto scene = test::loadReferenceScene("buddha_side", 4, Calibration::Paper);
    ASSERT_TRUE(scene) << scene.error().message;
    auto result = test::renderScene(ctx(), *scene);
    ASSERT_TRUE(result) << result.error().message;
    expectFinite(result->rgba, "the image");
    expectFinite(result->vertexRadiance, "the vertex radiance");
    EXPECT_GT(result->stats.unshadedVertices, 0u) << "expected the documented vanishing at N=4";
    size_t zero = 0;
    for (float v : result->vertexRadiance) zero += v == 0.0f ? 1 : 0;
    EXPECT_GE(zero, result->stats.unshadedVertices);
}

Scene proceduralScene(Mesh mesh, glm::vec3 light, float transmittance = 0.5f) {
    Material m;
    m.sigmaS = glm::vec3(20.0f);
    m.sigmaA = glm::vec3(1.0f);
    m.transmittance = transmittance;
    m.specular = 0.0f;
    return test::makeTestScene(std::move(mesh), 16, m, light);
}

// Light exactly parallel to four faces of the box: e = 0 there (not a tiny negative cosine, not
// NaN); the face that looks into the light is a source and light reaches every vertex.
TEST_F(Stability, GrazingLightParallelToFacesIsDefined) {
    for (glm::vec3 light : {glm::vec3(1, 0, 0), glm::vec3(0, 1, 0), glm::vec3(0, 0, -1)}) {
        auto result = test::renderScene(ctx(), proceduralScene(makeBox(), light));
        ASSERT_TRUE(result) << result.error().message;
        expectFinite(result->rgba, "the image");
        expectFinite(result->vertexRadiance, "the vertex radiance");
        EXPECT_GT(result->stats.sourceVoxels, 0u);
        float maxRadiance = 0.0f;
        for (float v : result->vertexRadiance) maxRadiance = std::max(maxRadiance, v);
        EXPECT_GT(maxRadiance, 0.0f);
        EXPECT_LE(maxRadiance, 1.0f) << "exp(-w) above 1: a source got more than e T = 1";
    }
    // The thin plate lit edge-on: only its thin rim faces the light.
    auto result = test::renderScene(ctx(), proceduralScene(makePlate(), glm::vec3(1, 0, 0)));
    ASSERT_TRUE(result) << result.error().message;
    expectFinite(result->rgba, "the image");
    expectFinite(result->vertexRadiance, "the vertex radiance");
}

// e T = 0 everywhere (no light enters): no source voxel, every vertex exactly 0, and the image is
// the background plus a black object, all finite.
TEST_F(Stability, NoSourcesGiveABlackFiniteImage) {
    Scene scene = proceduralScene(makeSphere(), glm::vec3(0, 0, -1), 0.0f);
    scene.background = glm::vec3(0.0f);
    auto result = test::renderScene(ctx(), scene);
    ASSERT_TRUE(result) << result.error().message;
    EXPECT_EQ(result->stats.sourceVoxels, 0u);
    expectFinite(result->rgba, "the image");
    for (float v : result->vertexRadiance) ASSERT_EQ(v, 0.0f);
    for (size_t i = 0; i < result->rgba.size(); i += 4)
        ASSERT_TRUE(result->rgba[i] == 0.0f && result->rgba[i + 1] == 0.0f && result->rgba[i + 2] == 0.0f) << "pixel " << i / 4;
    // Zero intensity: sources exist, the image is still black and finite.
    Scene dark = proceduralScene(makeSphere(), glm::vec3(0, 0, -1));
    dark.background = glm::vec3(0.0f);
    dark.light.intensity = 0.0f;
    auto d = test::renderScene(ctx(), dark);
    ASSERT_TRUE(d) << d.error().message;
    EXPECT_GT(d->stats.sourceVoxels, 0u);
    for (size_t i = 0; i < d->rgba.size(); i += 4) ASSERT_EQ(d->rgba[i] + d->rgba[i + 1] + d->rgba[i + 2], 0.0f);
}

} // namespace

namespace {

// The calibration changes only the step cost and the display scale; the GPU and the CPU
// reference path must still agree for each (vertex radiance to 1e-4, as tests/gpu_stages_test).
TEST_F(Stability, EveryCalibrationMatchesTheCpuReference) {
    for (Calibration c : {Calibration::Paper, Calibration::PaperScaled, Calibration::Diffusion}) {
        Scene scene = proceduralScene(makeSphere(), glm::vec3(0.3f, -0.2f, 1.0f));
        scene.material.calibration = c;
        scene.material.sigmaA = glm::vec3(1.0f, 2.0f, 4.0f); // RGB: one step map per channel
        std::vector<float> radiance[2];
        for (int cpu = 0; cpu < 2; ++cpu) {
            RenderOptions options;
            options.cpuReference = cpu == 1;
            auto r = Renderer::create(ctx(), scene, options);
            ASSERT_TRUE(r) << r.error().message;
            ASSERT_TRUE((*r)->renderFrame());
            auto v = (*r)->readVertexRadiance();
            ASSERT_TRUE(v) << v.error().message;
            radiance[cpu] = std::move(*v);
        }
        ASSERT_EQ(radiance[0].size(), radiance[1].size());
        float maxValue = 0.0f;
        for (size_t i = 0; i < radiance[0].size(); ++i) {
            ASSERT_NEAR(radiance[0][i], radiance[1][i], 1e-4f) << calibrationName(c) << " vertex value " << i;
            maxValue = std::max(maxValue, radiance[0][i]);
        }
        EXPECT_GT(maxValue, 0.0f) << calibrationName(c);
    }
}

} // namespace
