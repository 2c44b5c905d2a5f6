#include "render/auto_res.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include <glm/gtc/constants.hpp>
#include <nlohmann/json.hpp>

namespace stepmap {

// docs/accuracy/auto_res.json, compiled in by CMake (auto_res_table.cpp.in).
extern const char* const kBuiltinAccuracyTableJson;

namespace {

using json = nlohmann::json;

std::string fixed(double v, int digits) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", digits, v);
    return buf;
}

std::string shortNumber(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

std::string percent(double share) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g %%", share * 100.0);
    return buf;
}

// Irradiance a light gives at `centre` (world), ignoring the spot cone's shape beyond on/off.
float irradianceAt(const Light& light, glm::vec3 centre) {
    if (light.type == LightType::Directional) return light.intensity;
    glm::vec3 d = centre - light.position;
    float d2 = std::max(glm::dot(d, d), 1e-8f);
    float e = light.intensity / d2;
    if (light.type == LightType::Spot) {
        float cosAngle = glm::dot(glm::normalize(d), glm::normalize(light.direction));
        if (cosAngle < std::cos(glm::radians(light.spotAngleDegrees))) e = 0.0f;
    }
    return e;
}

glm::vec3 objectCentre(const Scene& scene) {
    return glm::vec3(scene.transform.matrix() * glm::vec4(scene.mesh.bounds().center(), 1.0f));
}

bool parseCalibration(const std::string& s, Calibration& c) {
    if (s == "paper")
        c = Calibration::Paper;
    else if (s == "paper_scaled")
        c = Calibration::PaperScaled;
    else if (s == "diffusion")
        c = Calibration::Diffusion;
    else
        return false;
    return true;
}

} // namespace

const char* lightSideName(LightSide side) {
    switch (side) {
    case LightSide::Side:
        return "side";
    case LightSide::Front:
        return "front";
    default:
        return "back";
    }
}

std::string sceneKindKey(const SceneKind& k) {
    return std::string(lightSideName(k.light)) + "/" + (k.thin ? "thin" : "bulky") + "/" +
           (k.heterogeneous ? "heterogeneous" : "homogeneous");
}

bool parseSceneKindKey(const std::string& key, SceneKind& kind) {
    for (LightSide side : {LightSide::Back, LightSide::Side, LightSide::Front})
        for (bool thin : {false, true})
            for (bool het : {false, true}) {
                SceneKind k{side, thin, het};
                if (sceneKindKey(k) == key) {
                    kind = k;
                    return true;
                }
            }
    return false;
}

std::string sceneKindText(const SceneKind& k) {
    return std::string(lightSideName(k.light)) + "-lit, " + (k.thin ? "thin" : "bulky") + ", " +
           (k.heterogeneous ? "heterogeneous" : "homogeneous");
}

float lightViewAngleDegrees(const Scene& scene) {
    glm::vec3 centre = objectCentre(scene);
    const std::vector<Light> lights = scene.lights();
    const Light* main = &lights.front();
    float best = -1.0f;
    for (const Light& l : lights) {
        float e = irradianceAt(l, centre);
        if (e > best) {
            best = e;
            main = &l;
        }
    }
    glm::vec3 toLight = main->type == LightType::Directional ? -main->direction : main->position - centre;
    glm::vec3 toCamera = scene.camera.position - centre;
    if (glm::length(toLight) < 1e-8f || glm::length(toCamera) < 1e-8f) return 180.0f;
    float c = glm::dot(glm::normalize(toLight), glm::normalize(toCamera));
    return glm::degrees(std::acos(std::clamp(c, -1.0f, 1.0f)));
}

SceneKind classifyScene(const Scene& scene) {
    SceneKind k;
    float angle = lightViewAngleDegrees(scene);
    k.light = angle >= kBackLitDegrees    ? LightSide::Back
              : angle <= kFrontLitDegrees ? LightSide::Front
                                          : LightSide::Side;
    glm::vec3 e = scene.mesh.bounds().extent();
    float longest = std::max({e.x, e.y, e.z}), shortest = std::min({e.x, e.y, e.z});
    k.thin = longest > 0.0f && shortest < kThinRatio * longest;
    k.heterogeneous = scene.material.isHeterogeneous();
    return k;
}

Expected<AccuracyTable> parseAccuracyTable(const std::string& text, const std::string& name) {
    json j = json::parse(text, nullptr, false);
    if (j.is_discarded() || !j.is_object()) return makeError(name + ": not a JSON object");
    auto bad = [&](const std::string& field, const std::string& why) {
        return makeError(name + ": " + field + ": " + why);
    };
    AccuracyTable t;
    if (!j.contains("tolerance") || !j["tolerance"].is_number() || !(j["tolerance"].get<double>() >= 0.0))
        return bad("tolerance", "must be a number >= 0");
    t.tolerance = j["tolerance"].get<double>();
    if (j.contains("source") && j["source"].is_string()) t.source = j["source"].get<std::string>();
    if (!j.contains("methods") || !j["methods"].is_array()) return bad("methods", "must be a list");
    for (size_t i = 0; i < j["methods"].size(); ++i) {
        const json& m = j["methods"][i];
        std::string at = "methods[" + std::to_string(i) + "]";
        AccuracyMethod am;
        if (!m.is_object() || !m.contains("name") || !m["name"].is_string()) return bad(at, "needs a name");
        am.name = m["name"].get<std::string>();
        if (!m.contains("calibration") || !m["calibration"].is_string() ||
            !parseCalibration(m["calibration"].get<std::string>(), am.calibration))
            return bad(at + ".calibration", "must be paper, paper_scaled or diffusion");
        std::string prop = m.value("propagation", std::string("exact"));
        if (prop == "softmin")
            am.propagation = PropagationMethod::Softmin;
        else if (prop == "multi")
            am.propagation = PropagationMethod::Multi;
        else if (prop == "fluence")
            am.propagation = PropagationMethod::Fluence;
        else if (prop != "exact")
            return bad(at + ".propagation", "must be exact, softmin, multi or fluence");
        if (m.contains("fluence_terms")) {
            PropagationSettings check;
            if (!m["fluence_terms"].is_string() || !parseFluenceTerms(m["fluence_terms"].get<std::string>(), check))
                return bad(at + ".fluence_terms", "must be all, none or a list of unscattered, single and exit");
            am.fluenceTerms = fluenceTermsName(check);
        }
        if (m.contains("temperature")) {
            if (!m["temperature"].is_number()) return bad(at + ".temperature", "must be a number");
            am.temperature = m["temperature"].get<float>();
        }
        t.methods.push_back(am);
    }
    if (!j.contains("rows") || !j["rows"].is_array()) return bad("rows", "must be a list");
    for (size_t i = 0; i < j["rows"].size(); ++i) {
        const json& r = j["rows"][i];
        std::string at = "rows[" + std::to_string(i) + "]";
        AccuracyRow row;
        if (!r.is_object() || !r.contains("method") || !r["method"].is_string())
            return bad(at, "needs a method");
        row.method = r["method"].get<std::string>();
        if (std::none_of(t.methods.begin(), t.methods.end(),
                         [&](const AccuracyMethod& m) { return m.name == row.method; }))
            return bad(at + ".method", "\"" + row.method + "\" is not in methods");
        if (!r.contains("kind") || !r["kind"].is_string() ||
            !parseSceneKindKey(r["kind"].get<std::string>(), row.kind))
            return bad(at + ".kind",
                       "must be LIGHT/SHAPE/MEDIUM (back|side|front, bulky|thin, homogeneous|heterogeneous)");
        if (r.contains("scenes") && r["scenes"].is_array())
            for (const json& s : r["scenes"])
                if (s.is_string()) row.scenes.push_back(s.get<std::string>());
        row.basis = r.value("basis", std::string("exact"));
        if (!r.contains("resolutions") || !r["resolutions"].is_array() || !r.contains("mean_flip") ||
            !r["mean_flip"].is_array() || r["resolutions"].size() != r["mean_flip"].size() ||
            r["resolutions"].empty())
            return bad(at, "resolutions and mean_flip must be lists of the same, nonzero length");
        for (size_t k = 0; k < r["resolutions"].size(); ++k) {
            const json& n = r["resolutions"][k];
            const json& f = r["mean_flip"][k];
            if (!n.is_number_integer() || n.get<int>() < 2)
                return bad(at + ".resolutions", "every N must be an integer >= 2");
            if (!f.is_number() || !std::isfinite(f.get<double>()))
                return bad(at + ".mean_flip", "every value must be a number");
            if (!row.resolutions.empty() && n.get<int>() <= row.resolutions.back())
                return bad(at + ".resolutions", "must be ascending");
            row.resolutions.push_back(n.get<int>());
            row.meanFlip.push_back(f.get<double>());
        }
        t.rows.push_back(std::move(row));
    }
    return t;
}

const AccuracyTable& builtinAccuracyTable() {
    static const AccuracyTable table = [] {
        auto t = parseAccuracyTable(kBuiltinAccuracyTableJson, "docs/accuracy/auto_res.json (built in)");
        return t ? *t : AccuracyTable{}; // the build's test (auto_res_tests) fails on a bad table
    }();
    return table;
}

Expected<AccuracyChoice> chooseByAccuracy(const AccuracyTable& table, const SceneKind& kind,
                                          Calibration calibration, const PropagationSettings& propagation,
                                          int maxResolution) {
    AccuracyChoice c;
    c.kind = kind;
    c.tolerance = table.tolerance;
    const AccuracyMethod* method = nullptr;
    const bool soft = propagation.softmin();
    if (propagation.fluence()) {
        const std::string terms = fluenceTermsName(propagation);
        for (const AccuracyMethod& m : table.methods)
            if (m.propagation == PropagationMethod::Fluence && m.fluenceTerms == terms && !method) method = &m;
        for (const AccuracyMethod& m : table.methods)
            if (m.propagation == PropagationMethod::Fluence && m.fluenceTerms == "all" && !method) {
                method = &m;
                c.methodNote = "no accuracy figures for the fluence method with terms " + terms + "; using " + m.name + "'s";
            }
        if (!method) return makeError("--res auto: the accuracy table has no figures for the fluence method");
    }
    for (const AccuracyMethod& m : table.methods) {
        if (method) break;
        if (m.propagation == PropagationMethod::Fluence) continue;
        bool mSoft = m.propagation == PropagationMethod::Softmin && m.temperature > 0.0f;
        if (m.calibration != calibration || mSoft != soft) continue;
        if ((m.propagation == PropagationMethod::Multi) != propagation.multi()) continue; // several step maps: their own figures
        if (soft && std::fabs(m.temperature - propagation.temperature) > 1e-6f) continue;
        method = &m;
        break;
    }
    if (!method && (soft || propagation.multi())) {
        for (const AccuracyMethod& m : table.methods)
            if (m.calibration == calibration && m.propagation != PropagationMethod::Multi && m.propagation != PropagationMethod::Fluence &&
                !(m.propagation == PropagationMethod::Softmin && m.temperature > 0.0f)) {
                method = &m;
                break;
            }
        if (method)
            c.methodNote = (soft ? "no accuracy figures for soft-min at temperature " + fixed(propagation.temperature, 3)
                                 : std::string("no accuracy figures for several step maps")) +
                           "; using the exact step map's (" + method->name + ")";
    }
    if (!method)
        return makeError(std::string("--res auto: the accuracy table has no method with calibration ") +
                         calibrationName(calibration) + (soft ? " and soft-min propagation" : ""));
    c.method = method->name;
    for (const AccuracyRow& r : table.rows)
        if (r.method == method->name && r.kind == kind) c.row = &r;
    if (!c.row)
        return makeError("--res auto: the accuracy table has no row for " + method->name + ", " +
                         sceneKindText(kind));
    const AccuracyRow& r = *c.row;
    double best = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < r.resolutions.size(); ++i) {
        if (maxResolution > 0 && r.resolutions[i] > maxResolution) continue;
        if (r.meanFlip[i] < best) {
            best = r.meanFlip[i];
            c.bestResolution = r.resolutions[i];
        }
    }
    if (c.bestResolution == 0)
        return makeError("--res auto: no resolution of the accuracy table (smallest " +
                         std::to_string(r.resolutions.front()) + ") fits the device (largest N " +
                         std::to_string(maxResolution) + ")");
    c.bestFlip = best;
    c.limitFlip = best * (1.0 + table.tolerance);
    for (size_t i = 0; i < r.resolutions.size(); ++i) {
        if (maxResolution > 0 && r.resolutions[i] > maxResolution) continue;
        if (r.meanFlip[i] <= c.limitFlip) {
            c.resolution = r.resolutions[i];
            c.chosenFlip = r.meanFlip[i];
            break;
        }
    }
    std::string scenes;
    for (const std::string& s : r.scenes)
        scenes += (scenes.empty() ? "" : ", ") + s;
    c.reason = "accuracy: N=" + std::to_string(c.resolution) + " for a " + sceneKindText(kind) +
               " scene (method " + method->name + "; " + (c.methodNote.empty() ? "" : c.methodNote + "; ") +
               "references " + scenes + (r.basis == "exact" ? "" : " (" + r.basis + ")") +
               "): the smallest N whose mean FLIP, " + fixed(c.chosenFlip, 3) + ", is within " +
               percent(table.tolerance) + " of the best, " + fixed(best, 3) +
               " at N=" + std::to_string(c.bestResolution) +
               (maxResolution > 0 && maxResolution < r.resolutions.back()
                    ? " (N above " + std::to_string(maxResolution) + " does not fit this device)"
                    : "");
    return c;
}

Expected<BudgetChoice> chooseByBudget(const std::vector<FrameTiming>& timings, double budgetMs) {
    BudgetChoice b;
    b.budgetMs = budgetMs;
    b.timings = timings;
    if (timings.empty()) return makeError("--budget-ms: no resolution was timed");
    std::string measured;
    for (const FrameTiming& t : timings) {
        measured += (measured.empty() ? "" : ", ") +
                    ("N=" + std::to_string(t.resolution) + " " + fixed(t.frameMs, 1) + " ms");
        if (t.frameMs <= budgetMs) b.resolution = std::max(b.resolution, t.resolution);
    }
    if (b.resolution == 0)
        return makeError("--budget-ms " + shortNumber(budgetMs) + ": no resolution fits: the smallest, N=" +
                         std::to_string(timings.front().resolution) + ", took " +
                         fixed(timings.front().frameMs, 1) + " ms a frame");
    b.reason = "budget: N=" + std::to_string(b.resolution) +
               ", the largest N whose full frame takes at most " + shortNumber(budgetMs) +
               " ms (measured: " + measured + ")";
    return b;
}

ResolutionChoice combineChoices(std::optional<AccuracyChoice> accuracy, std::optional<BudgetChoice> budget) {
    ResolutionChoice c;
    c.accuracy = std::move(accuracy);
    c.budget = std::move(budget);
    if (c.accuracy && c.budget) {
        int a = c.accuracy->resolution, b = c.budget->resolution;
        c.resolution = std::min(a, b);
        c.reason =
            c.accuracy->reason + "\n" + c.budget->reason + "\nchose N=" + std::to_string(c.resolution) +
            ": " +
            (a == b  ? "the accuracy bound, and it fits the budget"
             : a < b ? "the accuracy bound is the smaller (a larger N would cost time and gain no accuracy)"
                     : "the budget bound is the smaller (N=" + std::to_string(a) +
                           " would be more accurate but too slow)");
    } else if (c.accuracy) {
        c.resolution = c.accuracy->resolution;
        c.reason =
            c.accuracy->reason + "\nchose N=" + std::to_string(c.resolution) + " (accuracy bound only)";
    } else if (c.budget) {
        c.resolution = c.budget->resolution;
        c.reason = c.budget->reason + "\nchose N=" + std::to_string(c.resolution) + " (budget bound only)";
    }
    return c;
}

Expected<std::vector<FrameTiming>>
measureFrameTimes(gpu::Context& ctx, const Scene& base, const RenderOptions& options,
                  const std::vector<int>& candidates, double budgetMs, int frames,
                  const std::function<void(const FrameTiming&)>& progress) {
    std::vector<FrameTiming> out;
    for (int n : candidates) {
        Scene scene = base;
        scene.resolution = n;
        // Frame times without pass timestamps, which would add their own cost to the budget.
        RenderOptions untimed = options;
        untimed.timePasses = false;
        auto created = Renderer::create(ctx, scene, untimed);
        if (!created)
            return makeError("--budget-ms: N=" + std::to_string(n) + ": " + created.error().message);
        Renderer& r = **created;
        std::vector<double> ms;
        for (int i = 0; i < frames + 1; ++i) {
            // As stepmap-bench's full frames: every pass runs again (a deforming mesh moves on).
            if (r.animated())
                r.setTime(r.time() + 1.0 / 60.0);
            else
                r.setTransform(scene.transform);
            auto t0 = std::chrono::steady_clock::now();
            Status s = r.renderFrame();
            double elapsed =
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
            if (!s) return makeError("--budget-ms: N=" + std::to_string(n) + ": " + s.error().message);
            if (i > 0) ms.push_back(elapsed); // the first frame also pays for first use of everything
        }
        std::sort(ms.begin(), ms.end());
        size_t k = ms.size();
        FrameTiming t{n, k % 2 ? ms[k / 2] : 0.5 * (ms[k / 2 - 1] + ms[k / 2])};
        out.push_back(t);
        if (progress) progress(t);
        if (t.frameMs > budgetMs) break;
    }
    return out;
}

Expected<ResolutionChoice> chooseResolution(gpu::Context& ctx, const Scene& scene,
                                            const RenderOptions& options, const ResolutionRequest& request,
                                            const std::function<void(const std::string&)>& log) {
    const AccuracyTable& table = builtinAccuracyTable();
    if (table.rows.empty())
        return makeError("--res auto: the built-in accuracy table is empty or unreadable");
    const Material& m = scene.material;
    int channels = m.isGrey() ? 1 : 3;
    int deviceMax = largestFittingResolution(ctx, scene.mesh.bounds(), channels, m.isHeterogeneous());
    std::optional<AccuracyChoice> accuracy;
    if (request.automatic) {
        auto a = chooseByAccuracy(table, classifyScene(scene), m.calibration, scene.propagation, deviceMax);
        if (!a) return a.error();
        accuracy = *a;
    }
    std::optional<BudgetChoice> budget;
    if (request.budgetMs >= 0.0) {
        // The candidates: the table's resolutions, up to the accuracy bound and the device's limit.
        std::vector<int> candidates;
        for (int n : table.rows.front().resolutions)
            if ((deviceMax <= 0 || n <= deviceMax) && (!accuracy || n <= accuracy->resolution))
                candidates.push_back(n);
        if (candidates.empty()) return makeError("--budget-ms: no candidate resolution fits the device");
        auto timings = measureFrameTimes(ctx, scene, options, candidates, request.budgetMs, 3,
                                         [&](const FrameTiming& t) {
                                             if (log)
                                                 log("timing N=" + std::to_string(t.resolution) + ": " +
                                                     fixed(t.frameMs, 1) + " ms a full frame");
                                         });
        if (!timings) return timings.error();
        auto b = chooseByBudget(*timings, request.budgetMs);
        if (!b) return b.error();
        budget = *b;
    }
    return combineChoices(std::move(accuracy), std::move(budget));
}

} // namespace stepmap
