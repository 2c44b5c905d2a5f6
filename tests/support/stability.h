// Shared by tests/stability_test.cpp and tests/stability_record.cpp: render a committed
// reference scene with the step map and compare it with its path-traced reference
// (tests/data/references/exr). The metric definitions are those of tools/accuracy/metrics.py
// (object mask = reference alpha > 0.5; relMSE with eps = (0.1 * mean reference)^2).
#pragma once

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "render/image_io.h"
#include "render/renderer.h"
#include "scene/scene.h"
#include "test_assets.h"

namespace stepmap::test {

inline std::filesystem::path referencesDir() { return sourceDir() / "tests" / "data" / "references"; }

struct ReferenceMetrics {
    double relMse = 0.0;
    double meanReference = 0.0; // mean linear RGB over the object's pixels
    double meanTest = 0.0;
    double ratio = 0.0;         // meanTest / meanReference: > 1 means too bright
    int pixels = 0;
};

// The scene file's glTF asset name ("bunny_lo.glb"), or "" for a procedural mesh.
inline std::string referenceAsset(const nlohmann::json& scene) {
    std::string mesh = scene.at("mesh").get<std::string>();
    if (mesh.rfind("procedural:", 0) == 0) return "";
    return std::filesystem::path(mesh).filename().string();
}

inline Expected<nlohmann::json> readReferenceJson(const std::string& name) {
    std::ifstream in(referencesDir() / (name + ".json"));
    if (!in) return makeError((referencesDir() / (name + ".json")).string() + ": cannot read");
    std::stringstream text;
    text << in.rdbuf();
    try {
        return nlohmann::json::parse(text.str());
    } catch (const std::exception& e) {
        return makeError(name + ".json: " + e.what());
    }
}

// The reference scene NAME with its mesh taken from the assets folder ($STEPMAP_ASSETS or the
// repository's assets/), resolution N and the given calibration.
inline Expected<Scene> loadReferenceScene(const std::string& name, int resolution, Calibration calibration) {
    auto doc = readReferenceJson(name);
    if (!doc) return doc.error();
    std::string asset = referenceAsset(*doc);
    if (!asset.empty()) (*doc)["mesh"] = assetPath(asset).string();
    auto scene = parseScene(doc->dump(), name + ".json", referencesDir());
    if (!scene) return scene.error();
    scene->resolution = resolution;
    scene->material.calibration = calibration;
    return scene;
}

struct ReferenceImage {
    std::vector<float> rgba;
    int width = 0, height = 0;
};

inline Expected<ReferenceImage> loadReferenceImage(const std::string& name) {
    ReferenceImage img;
    Status s = readImage(referencesDir() / "exr" / (name + ".exr"), img.rgba, img.width, img.height);
    if (!s) return s.error();
    return img;
}

inline ReferenceMetrics compareToReference(const ReferenceImage& ref, const std::vector<float>& test) {
    ReferenceMetrics m;
    const size_t n = size_t(ref.width) * size_t(ref.height);
    double sum = 0.0;
    for (size_t i = 0; i < n; ++i)
        if (ref.rgba[4 * i + 3] > 0.5f) {
            ++m.pixels;
            for (int c = 0; c < 3; ++c) sum += ref.rgba[4 * i + c];
        }
    if (m.pixels == 0) return m;
    const double count = 3.0 * m.pixels;
    m.meanReference = sum / count;
    const double eps = (0.1 * m.meanReference) * (0.1 * m.meanReference);
    double rel = 0.0, testSum = 0.0;
    for (size_t i = 0; i < n; ++i) {
        if (!(ref.rgba[4 * i + 3] > 0.5f)) continue;
        for (int c = 0; c < 3; ++c) {
            double r = ref.rgba[4 * i + c], s = test[4 * i + c];
            rel += (s - r) * (s - r) / (r * r + eps);
            testSum += s;
        }
    }
    m.relMse = rel / count;
    m.meanTest = testSum / count;
    m.ratio = m.meanTest / m.meanReference;
    return m;
}

struct CaseResult {
    std::vector<float> rgba;
    std::vector<float> vertexRadiance;
    FrameStats stats;
};

inline Expected<CaseResult> renderScene(gpu::Context& ctx, const Scene& scene) {
    auto renderer = Renderer::create(ctx, scene, RenderOptions{});
    if (!renderer) return renderer.error();
    CaseResult out;
    if (Status s = (*renderer)->renderFrame(); !s) return s.error();
    if (Status s = (*renderer)->readImage(out.rgba); !s) return s.error();
    auto v = (*renderer)->readVertexRadiance();
    if (!v) return v.error();
    out.vertexRadiance = std::move(*v);
    out.stats = (*renderer)->stats();
    return out;
}

inline Calibration calibrationByName(const std::string& name) {
    if (name == "diffusion") return Calibration::Diffusion;
    if (name == "paper_scaled") return Calibration::PaperScaled;
    return Calibration::Paper;
}

// The cases whose errors tests/data/references/stability_recorded.json records: the light angle
// (bunny lit from behind, 45 degrees, the side, the front) and the resolution sweep (back-lit
// bunny and side-lit buddha), for the paper's calibration and the diffusion one.
struct StabilityCase {
    std::string group, scene, calibration;
    int resolution;
};

inline std::vector<StabilityCase> stabilityCases() {
    std::vector<StabilityCase> cases;
    for (const char* cal : {"paper", "diffusion"}) {
        for (const char* scene : {"bunny_back", "bunny_45", "bunny_side", "bunny_front"})
            cases.push_back({"angle", scene, cal, 32});
        for (const char* scene : {"bunny_back", "buddha_side"})
            for (int n : {16, 24, 32, 48, 64, 96, 128}) cases.push_back({"resolution", scene, cal, n});
    }
    return cases;
}

inline std::string caseKey(const StabilityCase& c) {
    return c.group + "/" + c.scene + "/" + c.calibration + "/N" + std::to_string(c.resolution);
}

// So that GoogleTest and CTest name a case by its key, not by its bytes.
inline void PrintTo(const StabilityCase& c, std::ostream* os) { *os << caseKey(c); }

} // namespace stepmap::test
