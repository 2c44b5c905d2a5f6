// --res auto and --budget-ms: choosing the resolution N for a scene, from the accuracy table
// (docs/accuracy/auto_res.json, written by tools/accuracy/auto_res_table.py from the measured
// accuracy results and compiled in) and from frame times measured on this device.
//
// The choice logic (classifyScene, chooseByAccuracy, chooseByBudget, combineChoices) is plain
// CPU code with no GPU in it, so it is unit-tested with given tables and timings;
// measureFrameTimes is the one part that renders.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/error.h"
#include "gpu/context.h"
#include "render/renderer.h"
#include "scene/scene.h"

namespace stepmap {

// The kinds of scene the accuracy table tells apart (the ones its reference scenes cover).
enum class LightSide { Back, Side, Front };
const char* lightSideName(LightSide side); // "back", "side", "front"

struct SceneKind {
    LightSide light = LightSide::Back;
    bool thin = false;          // the smallest side of the mesh's box is under kThinRatio of its largest
    bool heterogeneous = false; // the material has a density field
    bool operator==(const SceneKind&) const = default;
};

// The angle between the way to the light and the way to the camera, seen from the object's centre:
// back-lit from kBackLitDegrees on, front-lit up to kFrontLitDegrees, side-lit between.
inline constexpr float kBackLitDegrees = 120.0f;
inline constexpr float kFrontLitDegrees = 60.0f;
inline constexpr float kThinRatio = 0.2f;

// "back/bulky/homogeneous": the table's key for a kind.
std::string sceneKindKey(const SceneKind& kind);
// Parses a key as sceneKindKey writes it; false when it is not one.
bool parseSceneKindKey(const std::string& key, SceneKind& kind);
// "back-lit, bulky, homogeneous": for messages.
std::string sceneKindText(const SceneKind& kind);

// The kind of `scene`: the light that gives the most irradiance at the object's centre decides
// back / side / front; the mesh's box in its own frame (at rest, before any deformation) decides
// thin / bulky; the material's density field heterogeneous / homogeneous.
SceneKind classifyScene(const Scene& scene);
// The angle in degrees that classifyScene compares (0: the light is behind the camera).
float lightViewAngleDegrees(const Scene& scene);

// One method of the accuracy results (tools/accuracy/methods.json): what a scene must use to be
// measured by it.
struct AccuracyMethod {
    std::string name; // "diffusion"
    Calibration calibration = Calibration::Paper;
    PropagationMethod propagation = PropagationMethod::Exact;
    float temperature = 0.0f;
    std::string fluenceTerms = "all"; // the fluence method: its near-surface terms (fluenceTermsName)
};

// One (method, kind) row of the table: the mean FLIP per N over `scenes`, the reference scenes of
// that kind (or, where there is none, of the nearest kind the table's tool found: `basis` says).
struct AccuracyRow {
    std::string method;
    SceneKind kind;
    std::vector<std::string> scenes;
    std::string basis;            // "exact" or how the tool widened the kind ("no thin side-lit scene: ...")
    std::vector<int> resolutions; // ascending
    std::vector<double> meanFlip; // one per resolution
};

struct AccuracyTable {
    double tolerance = 0.05; // relative: an N is good enough within (1 + tolerance) x the best mean FLIP
    std::string source;      // where the numbers came from (results file, its device)
    std::vector<AccuracyMethod> methods;
    std::vector<AccuracyRow> rows;
};

// Parse the table's JSON. Errors name `sourceName` and the field.
Expected<AccuracyTable> parseAccuracyTable(const std::string& jsonText, const std::string& sourceName);
// The table compiled into the programs (docs/accuracy/auto_res.json at build time).
const AccuracyTable& builtinAccuracyTable();

struct AccuracyChoice {
    int resolution = 0;
    std::string method;     // the table's method used
    std::string methodNote; // non-empty when the scene's method has no rows of its own
    SceneKind kind;
    const AccuracyRow* row = nullptr;
    int bestResolution = 0;
    double bestFlip = 0.0, chosenFlip = 0.0, limitFlip = 0.0;
    double tolerance = 0.0;
    std::string reason; // one line: the kind, the tolerance, the figures
};

// The smallest N of the row for (method of `material`/`propagation`, `kind`) whose mean FLIP is at
// most (1 + tolerance) x the row's best, among N <= maxResolution (0: no limit). The scene's
// method is the table's method with its calibration and propagation; a soft-min temperature the
// table lacks falls back to the exact step map of the same calibration (methodNote says so). The
// fluence method (no calibration) takes the table's fluence method with the same near-surface terms,
// else the one with all of them (methodNote says so).
// An error when the table has no row for that method and kind, or no N fits maxResolution.
Expected<AccuracyChoice> chooseByAccuracy(const AccuracyTable& table, const SceneKind& kind,
                                          Calibration calibration, const PropagationSettings& propagation,
                                          int maxResolution = 0);

struct FrameTiming {
    int resolution = 0;
    double frameMs = 0.0; // median of the timed frames
};

struct BudgetChoice {
    int resolution = 0; // 0: none fits
    double budgetMs = 0.0;
    std::vector<FrameTiming> timings;
    std::string reason;
};

// The largest resolution whose frame time is at most budgetMs, from timings in ascending N (the
// measurement stops at the first that is over). An error naming the smallest N's time when even
// that one is over the budget.
Expected<BudgetChoice> chooseByBudget(const std::vector<FrameTiming>& timings, double budgetMs);

struct ResolutionChoice {
    int resolution = 0;
    std::optional<AccuracyChoice> accuracy;
    std::optional<BudgetChoice> budget;
    std::string reason; // one line per bound, and which one won when both were asked for
};

// Both bounds (either may be absent, not both): the smaller N, saying which bound won.
ResolutionChoice combineChoices(std::optional<AccuracyChoice> accuracy, std::optional<BudgetChoice> budget);

// Times full frames (every pass forced to run, as stepmap-bench's main table) of `scene` at each of
// `candidates` (ascending) on `ctx`: one warm-up frame, then `frames` timed ones, the median wall
// time from submission to the finished frame. Stops after the first candidate over `budgetMs`
// (there is no need to know how far over the larger ones are). `progress` (may be empty) is told
// each result as it comes.
Expected<std::vector<FrameTiming>>
measureFrameTimes(gpu::Context& ctx, const Scene& scene, const RenderOptions& options,
                  const std::vector<int>& candidates, double budgetMs, int frames = 3,
                  const std::function<void(const FrameTiming&)>& progress = {});

// What a program was asked for: --res N, --res auto, --budget-ms MS (tools/common/command_line.h
// parses them the same way for every program).
struct ResolutionRequest {
    int fixed = -1;         // --res N; -1: not given
    bool automatic = false; // --res auto
    double budgetMs = -1.0; // --budget-ms; < 0: not given
    bool chooses() const { return automatic || budgetMs >= 0.0; }
};

// The whole choice for `scene` on `ctx`: accuracy (when automatic), budget (when budgetMs >= 0,
// timing only N up to the accuracy bound when there is one), within the device's largest grid.
// `log` gets each progress line ("N=32: 41.2 ms").
Expected<ResolutionChoice> chooseResolution(gpu::Context& ctx, const Scene& scene,
                                            const RenderOptions& options, const ResolutionRequest& request,
                                            const std::function<void(const std::string&)>& log = {});

} // namespace stepmap
