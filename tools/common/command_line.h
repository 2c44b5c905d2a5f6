// The command line of stepmap-render, stepmap-bench and stepmap-viewer, on CLI11: the options the
// programs share, each defined once here with its checks and its messages; the help's layout; the
// error lines; and the exit statuses. A program makes a CommandLine, adds the shared options it
// takes (add*Options) and its own (addValue, addFlag), calls parse(), and after that reports with
// fail() and usageError().
#pragma once

#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <glm/glm.hpp>

#include "core/technique.h"
#include "gpu/context.h"
#include "render/auto_res.h"
#include "render/image_look.h"
#include "render/renderer.h"
#include "scene/scene.h"

namespace stepmap::cli {

// The exit statuses of the three programs, as grep and diff have them.
inline constexpr int kExitSuccess = 0;
inline constexpr int kExitFailure = 1; // a runtime error: a file, the device, the render, validation
inline constexpr int kExitUsage = 2;   // a usage error: unknown option, bad or missing value, conflict

// A usage error, thrown by an option's parser (addValue) while CommandLine::parse runs: parse
// prints the message as one error line and returns kExitUsage.
struct UsageError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// Throws UsageError("OPTION: expected EXPECTED, got "VALUE""): the one wording of a bad value.
[[noreturn]] void badValue(const std::string& option, const std::string& expected, const std::string& value);

// One program's command line.
class CommandLine {
  public:
    // `program` ("stepmap-render") starts every line it prints; `usage` is the help's first line
    // after the program's name ("[scene.json] [options]"); `about` the paragraph that follows.
    CommandLine(std::string program, std::string usage, std::string about);
    CommandLine(const CommandLine&) = delete;
    CommandLine& operator=(const CommandLine&) = delete;

    CLI::App& app() { return app_; }

    // Text the help shows after the options and before the exit status (the viewer's controls).
    void setEpilogue(std::string text) { epilogue_ = std::move(text); }
    // The message for an argument that is neither an option nor a positional the program declared
    // (default: "unexpected argument X").
    void setExtraArgumentMessage(std::function<std::string(const std::string&)> message) {
        extra_ = std::move(message);
    }

    // Parses argv. -1: go on. 0: --help was given and the help printed on stdout. kExitUsage: a
    // usage error, its one line printed on stderr.
    int parse(int argc, char** argv);

    // The help text (what --help prints).
    std::string help() const;

    // "<program>: error: <message>" on stderr; returns kExitFailure.
    int fail(const std::string& message) const;
    // "<program>: error: <message> (see --help)" on stderr; returns kExitUsage.
    int usageError(const std::string& message) const;
    // "<program>: warning: <message>" and "<program>: <message>" on stderr.
    void warn(const std::string& message) const;
    void note(const std::string& message) const;

  private:
    std::string program_, usage_, epilogue_;
    std::function<std::string(const std::string&)> extra_;
    CLI::App app_;
};

// An option with one value: `parse` reads and stores it, or throws UsageError (badValue). Given
// more than once, the last one counts. `valueName` names the value in the help ("FILE", "N").
CLI::Option* addValue(CLI::App& app, const std::string& name, const std::string& valueName,
                      std::function<void(const std::string&)> parse, const std::string& help);
// An option with one value stored as it is (a path, a name).
CLI::Option* addText(CLI::App& app, const std::string& name, const std::string& valueName, std::string& value,
                     const std::string& help);
// A flag without a value.
CLI::Option* addFlag(CLI::App& app, const std::string& name, bool& value, const std::string& help);
// Adds `text` to the help of option `name` (a program's note on a shared option).
void appendHelp(CLI::App& app, const std::string& name, const std::string& text);

// Value readers with one wording of their errors (badValue), for the programs' own options.
int readInt(const std::string& option, const std::string& value, int min, int max,
            const std::string& expected);
float readFloat(const std::string& option, const std::string& value, float min, float max,
                const std::string& expected);

// --- The shared options ---

// --size WxH: the image (or window) in pixels, each side kMinImageSide..kMaxImageSide.
inline constexpr int kMinImageSide = 16, kMaxImageSide = 16384;
struct ImageSize {
    glm::ivec2 size{0};
    bool given = false;
};
void addSizeOption(CLI::App& app, ImageSize& out, const std::string& help);

// --res N|auto and --budget-ms MS (engine/render/auto_res.h says how N is then chosen).
void addResolutionOption(CLI::App& app, ResolutionRequest& out, const std::string& help);
// --res LIST (stepmap-bench): a comma list of N and "auto" entries; an "auto" entry is 0 in `list`
// and sets out.automatic.
void addResolutionListOption(CLI::App& app, std::vector<int>& list, bool& given, ResolutionRequest& out,
                             const std::string& help);
void addBudgetOption(CLI::App& app, ResolutionRequest& out, const std::string& help);
// After parsing: a fixed N and a budget contradict each other (a usage error).
Status checkResolutionRequest(const ResolutionRequest& request);

// --vertex-lighting off|on|auto, --lit-mesh full|simplified|auto, --draw-mesh full|simplified|auto:
// RenderOptions::vertexLighting, litMesh and drawMesh.
struct DrawChoices {
    int vertexLighting = 0, litMesh = 0, drawMesh = 0;
    void applyTo(RenderOptions& options) const;
};
void addDrawOptions(CLI::App& app, DrawChoices& out);

// --device NAME and --validation (gpu::ContextOptions); --devices N, 1 to kMaxDevices renderers
// taking the frames in turn; --reference-cpu (RenderOptions::cpuReference).
inline constexpr int kMaxDevices = 8;
struct DeviceChoice {
    std::string name;
    bool validation = false;
    gpu::ContextOptions contextOptions() const;
};
void addDeviceOptions(CLI::App& app, DeviceChoice& out);
void addDevicesOption(CLI::App& app, int& devices, bool& given, const std::string& help);
void addReferenceCpuOption(CLI::App& app, bool& out, const std::string& help);

// --exposure EV|auto and --tonemap none|neutral|aces.
struct ExposureChoice {
    float ev = 0.0f;
    bool automatic = false;
    bool given = false;
};
struct TonemapChoice {
    Tonemap curve = Tonemap::None;
    bool given = false;
};
void addLookOptions(CLI::App& app, ExposureChoice& exposure, TonemapChoice& tonemap,
                    const std::string& appliesTo);
// The look they ask for: auto exposure brings the neutral tone map unless --tonemap names one.
ImageLook imageLook(const ExposureChoice& exposure, const TonemapChoice& tonemap);

// --technique voxel|thickness|screen-space: the voxel methods or a baseline with no voxel pass;
// it overrides the scene's "technique".
void addTechniqueOption(CLI::App& app, std::optional<Technique>& out);

// --technique, --propagation, --softmin, --multi, --fluence-terms, --calibration and --cutoff: how
// light moves through the medium.
struct MethodChoice {
    std::string propagation;            // exact, softmin, multi or fluence; empty when not given
    float softmin = -1.0f;              // --softmin T; < 0 when not given
    int multi = 0;                      // --multi K; 0 when not given
    std::string calibration;            // paper, paper_scaled or diffusion; empty when not given
    std::string fluenceTerms;           // as given ("all", "none", "single,exit"); empty when not given
    PropagationSettings terms;          // the terms --fluence-terms names
    float cutoff = -1.0f;               // --cutoff X; < 0 when not given
    std::optional<Technique> technique; // --technique; empty when not given

    // Whether the command line says how light propagates (--propagation, --softmin, --multi,
    // --calibration): the default scene's own choice then gives way.
    bool choosesMethod() const {
        return !propagation.empty() || softmin >= 0.0f || multi > 0 || !calibration.empty();
    }
    // Applies the choice to `scene` (technique, cutoff, calibration, method and its parameters,
    // fluence terms). An error is a usage error: --propagation exact or fluence with --softmin or --multi, or
    // --fluence-terms where the scene's method is not the fluence method.
    Status applyTo(Scene& scene) const;
};
void addMethodOptions(CLI::App& app, MethodChoice& out);

} // namespace stepmap::cli
