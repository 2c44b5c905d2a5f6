// --res auto and --budget-ms (engine/render/auto_res.h): the choice logic with given tables and
// given timings (deterministic, no GPU), the scene kinds, and the built-in table against the file
// the tool wrote and against the reference scenes' kinds.
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "render/auto_res.h"
#include "scene/density.h"
#include "scene/mesh_io.h"
#include "test_assets.h"

using namespace stepmap;

namespace {

// Two methods, one kind each, figures chosen so that the tolerance decides.
const char* kTable = R"({
  "tolerance": 0.05,
  "methods": [
    {"name": "paper", "calibration": "paper", "propagation": "exact", "temperature": 0},
    {"name": "diffusion", "calibration": "diffusion", "propagation": "exact", "temperature": 0},
    {"name": "softmin_0.05", "calibration": "paper", "propagation": "softmin", "temperature": 0.05},
    {"name": "fluence", "calibration": "paper", "propagation": "fluence", "temperature": 0, "fluence_terms": "all"},
    {"name": "fluence_diffusion", "calibration": "paper", "propagation": "fluence", "temperature": 0, "fluence_terms": "none"}
  ],
  "rows": [
    {"method": "diffusion", "kind": "back/bulky/homogeneous", "scenes": ["a", "b"], "basis": "exact",
     "resolutions": [16, 32, 64, 128], "mean_flip": [0.50, 0.41, 0.40, 0.45]},
    {"method": "paper", "kind": "back/bulky/homogeneous", "scenes": ["a"], "basis": "exact",
     "resolutions": [16, 32, 64], "mean_flip": [0.30, 0.30, 0.30]},
    {"method": "softmin_0.05", "kind": "back/bulky/homogeneous", "scenes": ["a"], "basis": "exact",
     "resolutions": [16, 32, 64], "mean_flip": [0.60, 0.20, 0.10]},
    {"method": "fluence", "kind": "back/bulky/homogeneous", "scenes": ["a"], "basis": "exact",
     "resolutions": [16, 32, 64], "mean_flip": [0.35, 0.30, 0.31]},
    {"method": "fluence_diffusion", "kind": "back/bulky/homogeneous", "scenes": ["a"], "basis": "exact",
     "resolutions": [16, 32, 64], "mean_flip": [0.40, 0.39, 0.30]},
    {"method": "diffusion", "kind": "side/thin/heterogeneous", "scenes": ["c"], "basis": "no side-lit reference; widened",
     "resolutions": [16, 32, 64], "mean_flip": [0.10, 0.30, 0.20]}
  ]
})";

AccuracyTable table() {
    auto t = parseAccuracyTable(kTable, "test table");
    EXPECT_TRUE(t) << (t ? "" : t.error().message);
    return t ? *t : AccuracyTable{};
}

const SceneKind kBackBulky{LightSide::Back, false, false};

TEST(AutoResAccuracy, SmallestNWithinTheToleranceOfTheBest) {
    AccuracyTable t = table();
    PropagationSettings exact;
    auto c = chooseByAccuracy(t, kBackBulky, Calibration::Diffusion, exact);
    ASSERT_TRUE(c) << c.error().message;
    // best 0.40 at 64; the limit 0.42; 32 (0.41) is the smallest within it.
    EXPECT_EQ(c->resolution, 32);
    EXPECT_EQ(c->bestResolution, 64);
    EXPECT_DOUBLE_EQ(c->bestFlip, 0.40);
    EXPECT_DOUBLE_EQ(c->chosenFlip, 0.41);
    EXPECT_EQ(c->method, "diffusion");
    for (const char* part :
         {"back-lit, bulky, homogeneous", "diffusion", "a, b", "5 %", "0.410", "0.400", "N=64"})
        EXPECT_NE(c->reason.find(part), std::string::npos) << part << " not in: " << c->reason;

    // A tighter tolerance takes the best itself; ties take the smallest N.
    t.tolerance = 0.01;
    EXPECT_EQ(chooseByAccuracy(t, kBackBulky, Calibration::Diffusion, exact)->resolution, 64);
    EXPECT_EQ(chooseByAccuracy(t, kBackBulky, Calibration::Paper, exact)->resolution, 16);
}

TEST(AutoResAccuracy, TheDeviceLimitCapsTheCandidates) {
    AccuracyTable t = table();
    auto c = chooseByAccuracy(t, kBackBulky, Calibration::Diffusion, {}, 48);
    ASSERT_TRUE(c);
    EXPECT_EQ(c->bestResolution, 32);
    EXPECT_EQ(c->resolution, 32);
    auto none = chooseByAccuracy(t, kBackBulky, Calibration::Diffusion, {}, 8);
    ASSERT_FALSE(none);
    EXPECT_NE(none.error().message.find("fits the device"), std::string::npos) << none.error().message;
}

TEST(AutoResAccuracy, MethodsFollowCalibrationAndPropagation) {
    AccuracyTable t = table();
    PropagationSettings soft;
    soft.method = PropagationMethod::Softmin;
    soft.temperature = 0.05f;
    auto c = chooseByAccuracy(t, kBackBulky, Calibration::Paper, soft);
    ASSERT_TRUE(c);
    EXPECT_EQ(c->method, "softmin_0.05");
    EXPECT_EQ(c->resolution, 64); // 0.10 is the best; 0.20 is not within 5 %
    EXPECT_TRUE(c->methodNote.empty());
    // A temperature the table lacks: the exact step map of the same calibration, said so.
    soft.temperature = 0.3f;
    c = chooseByAccuracy(t, kBackBulky, Calibration::Paper, soft);
    ASSERT_TRUE(c);
    EXPECT_EQ(c->method, "paper");
    EXPECT_NE(c->methodNote.find("soft-min"), std::string::npos) << c->methodNote;
    EXPECT_NE(c->reason.find(c->methodNote), std::string::npos);
    // No method with this calibration, no row for this kind: errors that say so.
    auto noMethod = chooseByAccuracy(t, kBackBulky, Calibration::PaperScaled, {});
    ASSERT_FALSE(noMethod);
    EXPECT_NE(noMethod.error().message.find("paper_scaled"), std::string::npos);
    auto noRow = chooseByAccuracy(t, SceneKind{LightSide::Front, false, false}, Calibration::Diffusion, {});
    ASSERT_FALSE(noRow);
    EXPECT_NE(noRow.error().message.find("front-lit, bulky, homogeneous"), std::string::npos)
        << noRow.error().message;
    // The fluence method: its own rows whatever the calibration, by its near-surface terms; terms the
    // table lacks take the row with all of them, said so.
    PropagationSettings fluence;
    fluence.method = PropagationMethod::Fluence;
    c = chooseByAccuracy(t, kBackBulky, Calibration::Paper, fluence);
    ASSERT_TRUE(c);
    EXPECT_EQ(c->method, "fluence");
    EXPECT_EQ(c->resolution, 32);
    EXPECT_TRUE(c->methodNote.empty());
    fluence.unscattered = fluence.singleScattering = fluence.directionalExit = false;
    c = chooseByAccuracy(t, kBackBulky, Calibration::Diffusion, fluence);
    ASSERT_TRUE(c);
    EXPECT_EQ(c->method, "fluence_diffusion");
    EXPECT_EQ(c->resolution, 64);
    fluence.directionalExit = true;
    c = chooseByAccuracy(t, kBackBulky, Calibration::Paper, fluence);
    ASSERT_TRUE(c);
    EXPECT_EQ(c->method, "fluence");
    EXPECT_NE(c->methodNote.find("terms exit"), std::string::npos) << c->methodNote;
    // The step map never takes the fluence method's figures.
    c = chooseByAccuracy(t, kBackBulky, Calibration::Paper, {});
    ASSERT_TRUE(c);
    EXPECT_EQ(c->method, "paper");
    // A widened row says how it was widened.
    auto widened = chooseByAccuracy(t, SceneKind{LightSide::Side, true, true}, Calibration::Diffusion, {});
    ASSERT_TRUE(widened);
    EXPECT_EQ(widened->resolution, 16);
    EXPECT_NE(widened->reason.find("widened"), std::string::npos) << widened->reason;
}

TEST(AutoResAccuracy, BadTablesAreErrorsNamingTheField) {
    struct Case {
        const char* json;
        const char* message;
    } cases[] = {
        {"[]", "not a JSON object"},
        {R"({"methods": [], "rows": []})", "tolerance"},
        {R"({"tolerance": -1, "methods": [], "rows": []})", "tolerance"},
        {R"({"tolerance": 0.05, "methods": [{"name": "m", "calibration": "odd"}], "rows": []})",
         "methods[0].calibration"},
        {R"({"tolerance": 0.05, "methods": [], "rows": [{"method": "m", "kind": "back/bulky/homogeneous"}]})",
         "not in methods"},
        {R"({"tolerance": 0.05, "methods": [{"name": "m", "calibration": "paper"}],
             "rows": [{"method": "m", "kind": "up/bulky/homogeneous", "resolutions": [16], "mean_flip": [0.1]}]})",
         "rows[0].kind"},
        {R"({"tolerance": 0.05, "methods": [{"name": "m", "calibration": "paper"}],
             "rows": [{"method": "m", "kind": "back/bulky/homogeneous", "resolutions": [32, 16], "mean_flip": [0.1, 0.2]}]})",
         "ascending"},
        {R"({"tolerance": 0.05, "methods": [{"name": "m", "calibration": "paper"}],
             "rows": [{"method": "m", "kind": "back/bulky/homogeneous", "resolutions": [16], "mean_flip": []}]})",
         "same, nonzero length"},
    };
    for (const Case& c : cases) {
        auto t = parseAccuracyTable(c.json, "t.json");
        ASSERT_FALSE(t) << c.json;
        EXPECT_NE(t.error().message.find("t.json"), std::string::npos) << t.error().message;
        EXPECT_NE(t.error().message.find(c.message), std::string::npos) << t.error().message;
    }
}

TEST(AutoResBudget, LargestNWithinTheBudget) {
    std::vector<FrameTiming> timings = {{16, 4.0}, {24, 7.5}, {32, 12.0}, {48, 30.0}};
    auto b = chooseByBudget(timings, 12.0);
    ASSERT_TRUE(b) << b.error().message;
    EXPECT_EQ(b->resolution, 32); // at most the budget: 12.0 fits 12
    for (const char* part : {"N=16 4.0 ms", "N=32 12.0 ms", "N=48 30.0 ms", "at most 12 ms"})
        EXPECT_NE(b->reason.find(part), std::string::npos) << part << " not in: " << b->reason;
    EXPECT_EQ(chooseByBudget(timings, 100.0)->resolution, 48);
    EXPECT_EQ(chooseByBudget(timings, 4.0)->resolution, 16);
    // Noise can make a larger N time faster than a smaller one: the largest that fits wins.
    EXPECT_EQ(chooseByBudget({{16, 5.0}, {24, 9.0}, {32, 8.0}}, 8.5)->resolution, 32);
}

TEST(AutoResBudget, NothingFitsIsAnErrorNamingTheSmallest) {
    auto b = chooseByBudget({{16, 40.0}}, 5.0);
    ASSERT_FALSE(b);
    EXPECT_NE(b.error().message.find("--budget-ms 5"), std::string::npos) << b.error().message;
    EXPECT_NE(b.error().message.find("N=16, took 40.0 ms"), std::string::npos) << b.error().message;
    EXPECT_FALSE(chooseByBudget({}, 5.0));
}

TEST(AutoResCombine, TheSmallerBoundWinsAndSaysSo) {
    AccuracyChoice a;
    a.resolution = 48;
    a.reason = "accuracy: N=48";
    BudgetChoice b;
    b.resolution = 24;
    b.reason = "budget: N=24";
    ResolutionChoice c = combineChoices(a, b);
    EXPECT_EQ(c.resolution, 24);
    EXPECT_NE(c.reason.find("the budget bound is the smaller"), std::string::npos) << c.reason;
    EXPECT_NE(c.reason.find("accuracy: N=48"), std::string::npos);
    b.resolution = 64;
    c = combineChoices(a, b);
    EXPECT_EQ(c.resolution, 48);
    EXPECT_NE(c.reason.find("the accuracy bound is the smaller"), std::string::npos) << c.reason;
    b.resolution = 48;
    EXPECT_NE(combineChoices(a, b).reason.find("the accuracy bound, and it fits the budget"),
              std::string::npos);
    EXPECT_EQ(combineChoices(a, std::nullopt).resolution, 48);
    EXPECT_NE(combineChoices(a, std::nullopt).reason.find("accuracy bound only"), std::string::npos);
    EXPECT_EQ(combineChoices(std::nullopt, b).resolution, 48);
    EXPECT_NE(combineChoices(std::nullopt, b).reason.find("budget bound only"), std::string::npos);
}

Scene sphereScene(glm::vec3 lightTravel) {
    Scene s = sceneFileDefaults();
    s.mesh = makeSphere();
    s.meshSource = "procedural:sphere";
    s.camera.position = {0.0f, 0.0f, 2.2f};
    s.light.direction = glm::normalize(lightTravel);
    return s;
}

TEST(AutoResKind, LightSideThinnessAndMedium) {
    // The camera is on +z; a light travelling towards +z comes from behind the object.
    EXPECT_EQ(classifyScene(sphereScene({0.3f, -0.2f, 1.0f})).light, LightSide::Back);
    EXPECT_EQ(classifyScene(sphereScene({1.0f, 0.0f, 0.0f})).light, LightSide::Side);
    EXPECT_EQ(classifyScene(sphereScene({0.0f, 0.0f, -1.0f})).light, LightSide::Front);
    EXPECT_NEAR(lightViewAngleDegrees(sphereScene({1.0f, 0.0f, 1.0f})), 135.0f, 1e-3f);
    EXPECT_EQ(classifyScene(sphereScene({1.0f, 0.0f, 1.0f})).light, LightSide::Back);   // 135 >= 120
    EXPECT_EQ(classifyScene(sphereScene({1.0f, 0.0f, -1.0f})).light, LightSide::Front); // 45 <= 60

    Scene sphere = sphereScene({0.0f, 0.0f, 1.0f});
    EXPECT_FALSE(classifyScene(sphere).thin);
    EXPECT_FALSE(classifyScene(sphere).heterogeneous);
    Scene plate = sphere;
    plate.mesh = makePlate();
    plate.transform.rotationDegrees = {0.0f, 35.0f, 0.0f}; // thinness is the object's own, not its world box
    EXPECT_TRUE(classifyScene(plate).thin);
    Scene veined = sphere;
    veined.material.density = bakeVeinDensity(sphere.mesh.bounds(), 8, VeinDensity{});
    EXPECT_TRUE(classifyScene(veined).heterogeneous);
    EXPECT_EQ(sceneKindKey(classifyScene(veined)), "back/bulky/heterogeneous");
    SceneKind parsed;
    ASSERT_TRUE(parseSceneKindKey("front/thin/homogeneous", parsed));
    EXPECT_EQ(parsed, (SceneKind{LightSide::Front, true, false}));
    EXPECT_FALSE(parseSceneKindKey("front/thin", parsed));
}

TEST(AutoResKind, TheStrongestLightDecides) {
    Scene s = sphereScene({0.0f, 0.0f, 1.0f}); // back light, irradiance 1
    Light front;
    front.type = LightType::Point;
    front.position = {0.0f, 0.0f, 1.0f}; // in front, 1 unit from the centre: irradiance 3 / 1
    front.intensity = 3.0f;
    s.moreLights = {front};
    EXPECT_EQ(classifyScene(s).light, LightSide::Front);
    s.moreLights[0].intensity = 0.5f;
    EXPECT_EQ(classifyScene(s).light, LightSide::Back);
    // A spot light that does not point at the object gives it nothing.
    s.moreLights[0] = front;
    s.moreLights[0].type = LightType::Spot;
    s.moreLights[0].direction = {0.0f, 0.0f, 1.0f}; // away from the object
    EXPECT_EQ(classifyScene(s).light, LightSide::Back);
}

std::string readFile(const std::filesystem::path& p) {
    std::ifstream f(p);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

TEST(AutoResTable, TheBuiltInTableIsTheCommittedFile) {
    const AccuracyTable& builtin = builtinAccuracyTable();
    ASSERT_FALSE(builtin.rows.empty()) << "the built-in table did not parse";
    auto file = parseAccuracyTable(readFile(test::sourceDir() / "docs" / "accuracy" / "auto_res.json"),
                                   "auto_res.json");
    ASSERT_TRUE(file) << file.error().message;
    ASSERT_EQ(builtin.rows.size(), file->rows.size())
        << "rebuild after regenerating docs/accuracy/auto_res.json";
    for (size_t i = 0; i < builtin.rows.size(); ++i)
        EXPECT_EQ(builtin.rows[i].meanFlip, file->rows[i].meanFlip) << i;
}

TEST(AutoResTable, EveryRowChoosesWhatTheToolRecorded) {
    // tools/accuracy/auto_res_table.py records best_res and chosen_res; the programs recompute them.
    nlohmann::json j =
        nlohmann::json::parse(readFile(test::sourceDir() / "docs" / "accuracy" / "auto_res.json"));
    const AccuracyTable& t = builtinAccuracyTable();
    ASSERT_EQ(j["rows"].size(), t.rows.size());
    // 3 sides x thin/bulky x homogeneous/heterogeneous for every method.
    EXPECT_EQ(t.rows.size(), t.methods.size() * 12);
    for (size_t i = 0; i < t.rows.size(); ++i) {
        const AccuracyRow& row = t.rows[i];
        const AccuracyMethod* method = nullptr;
        for (const AccuracyMethod& m : t.methods)
            if (m.name == row.method) method = &m;
        ASSERT_NE(method, nullptr);
        PropagationSettings p;
        p.method = method->propagation;
        p.temperature = method->temperature;
        ASSERT_TRUE(parseFluenceTerms(method->fluenceTerms, p));
        auto c = chooseByAccuracy(t, row.kind, method->calibration, p);
        ASSERT_TRUE(c) << c.error().message;
        EXPECT_EQ(c->row, &row);
        EXPECT_EQ(c->resolution, j["rows"][i]["chosen_res"].get<int>())
            << row.method << " " << sceneKindKey(row.kind);
        EXPECT_EQ(c->bestResolution, j["rows"][i]["best_res"].get<int>())
            << row.method << " " << sceneKindKey(row.kind);
    }
}

TEST(AutoResTable, ReferenceScenesHaveTheKindsTheTableRecorded) {
    STEPMAP_REQUIRE_ASSET("bunny_lo.glb");
    nlohmann::json j =
        nlohmann::json::parse(readFile(test::sourceDir() / "docs" / "accuracy" / "auto_res.json"));
    ASSERT_FALSE(j["scenes"].empty());
    for (const auto& [name, kind] : j["scenes"].items()) {
        auto scene = loadSceneFile(test::sourceDir() / "tests" / "data" / "references" / (name + ".json"));
        ASSERT_TRUE(scene) << scene.error().message;
        EXPECT_EQ(sceneKindKey(classifyScene(*scene)), kind.get<std::string>()) << name;
    }
}

} // namespace
