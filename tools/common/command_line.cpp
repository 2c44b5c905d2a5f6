// The shared command-line layer (command_line.h).
#include "command_line.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "cli.h"
#include "core/material.h"

namespace stepmap::cli {

namespace {

constexpr size_t kHelpWidth = 100; // the help's lines, at most
constexpr size_t kNameColumn = 22; // where an option's description starts

// `text` as lines of at most `width` characters, broken at spaces; a '\n' in it starts a new line.
std::string wrap(const std::string& text, size_t width, const std::string& indent = "") {
    std::string out, line;
    std::istringstream paragraphs(text);
    std::string paragraph;
    bool firstParagraph = true;
    while (std::getline(paragraphs, paragraph)) {
        if (!firstParagraph) out += "\n" + indent;
        firstParagraph = false;
        std::istringstream words(paragraph);
        std::string word;
        line.clear();
        bool firstLine = true;
        while (words >> word) {
            if (!line.empty() && line.size() + 1 + word.size() > width) {
                out += (firstLine ? "" : "\n" + indent) + line;
                firstLine = false;
                line.clear();
            }
            line += (line.empty() ? "" : " ") + word;
        }
        out += (firstLine ? "" : "\n" + indent) + line;
    }
    return out;
}

const char* kExitStatus =
    "exit status: 0 on success; 1 on a runtime error (a file that cannot be read or written, no usable "
    "Vulkan device, a failed render, a validation message), with one line on stderr saying what and where; 2 "
    "on a usage error (an unknown option, a bad or missing value, options that conflict), with one line on "
    "stderr ending \"(see --help)\".";

// The help's layout: usage, the paragraph about the program, the options in the order they were
// added (descriptions wrapped beside the names), the epilogue and the exit statuses.
class HelpFormatter : public CLI::Formatter {
  public:
    HelpFormatter(std::string usage, const std::string* epilogue)
        : usage_(std::move(usage)), epilogue_(epilogue) {
        column_width(kNameColumn);
    }
    std::string make_help(const CLI::App* app, std::string, CLI::AppFormatMode) const override {
        std::string out =
            "usage: " + usage_ + "\n\n" + wrap(app->get_description(), kHelpWidth) + "\n\noptions:\n";
        const CLI::Option* help = app->get_help_ptr();
        for (const CLI::Option* opt :
             app->get_options([](const CLI::Option* o) { return o->nonpositional(); }))
            if (opt != help) out += make_option(opt, false);
        out += make_option(help, false); // last, as is usual
        if (!epilogue_->empty()) out += "\n" + *epilogue_;
        return out + "\n" + wrap(kExitStatus, kHelpWidth) + "\n";
    }
    std::string make_option_name(const CLI::Option* opt, bool) const override {
        const std::string names = opt->get_name(false, true); // "-h,--help"
        return names == "-h,--help" ? "-h, --help" : names;
    }
    std::string make_option_opts(const CLI::Option* opt) const override {
        return opt->get_type_size() == 0 ? "" : " " + opt->get_type_name();
    }
    std::string make_option_desc(const CLI::Option* opt) const override {
        return wrap(opt->get_description(), kHelpWidth - kNameColumn);
    }

  private:
    std::string usage_;
    const std::string* epilogue_;
};

std::string quoted(const std::string& value) {
    return "\"" + value + "\"";
}

} // namespace

void badValue(const std::string& option, const std::string& expected, const std::string& value) {
    throw UsageError(option + ": expected " + expected + ", got " + quoted(value));
}

CommandLine::CommandLine(std::string program, std::string usage, std::string about)
    : program_(program), usage_(program + " " + usage), app_(std::move(about), std::move(program)) {
    app_.formatter(std::make_shared<HelpFormatter>(usage_, &epilogue_));
    app_.set_help_flag("-h,--help", "show this help");
    app_.allow_extras(); // parse() words the message for an unknown option or argument itself
    app_.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
}

int CommandLine::parse(int argc, char** argv) {
    try {
        app_.parse(argc, argv);
        for (const std::string& extra : app_.remaining()) {
            if (extra.size() > 1 && extra[0] == '-') throw UsageError("unknown option " + extra);
            throw UsageError(extra_ ? extra_(extra) : "unexpected argument " + extra);
        }
    } catch (const CLI::CallForHelp&) {
        std::fputs(help().c_str(), stdout);
        return kExitSuccess;
    } catch (const CLI::ArgumentMismatch& e) {
        // "--out: 1 required FILE missing": the option is what comes before the colon.
        const std::string what = e.what();
        return usageError(what.substr(0, what.find(':')) + " needs a value");
    } catch (const CLI::ParseError& e) {
        return usageError(e.what());
    } catch (const UsageError& e) {
        return usageError(e.what());
    }
    return -1;
}

std::string CommandLine::help() const {
    return app_.help();
}

int CommandLine::fail(const std::string& message) const {
    std::fprintf(stderr, "%s: error: %s\n", program_.c_str(), message.c_str());
    return kExitFailure;
}

int CommandLine::usageError(const std::string& message) const {
    std::fprintf(stderr, "%s: error: %s (see --help)\n", program_.c_str(), message.c_str());
    return kExitUsage;
}

void CommandLine::warn(const std::string& message) const {
    std::fprintf(stderr, "%s: warning: %s\n", program_.c_str(), message.c_str());
}

void CommandLine::note(const std::string& message) const {
    std::fprintf(stderr, "%s: %s\n", program_.c_str(), message.c_str());
}

CLI::Option* addValue(CLI::App& app, const std::string& name, const std::string& valueName,
                      std::function<void(const std::string&)> parse, const std::string& help) {
    return app.add_option_function<std::string>(name, std::move(parse), help)->type_name(valueName);
}

CLI::Option* addText(CLI::App& app, const std::string& name, const std::string& valueName, std::string& value,
                     const std::string& help) {
    return addValue(
        app, name, valueName, [&value](const std::string& v) { value = v; }, help);
}

CLI::Option* addFlag(CLI::App& app, const std::string& name, bool& value, const std::string& help) {
    return app.add_flag(name, value, help);
}

void appendHelp(CLI::App& app, const std::string& name, const std::string& text) {
    CLI::Option* opt = app.get_option(name);
    const bool joined = !text.empty() && (text[0] == ';' || text[0] == ',');
    opt->description(opt->get_description() + (joined ? "" : " ") + text);
}

int readInt(const std::string& option, const std::string& value, int min, int max,
            const std::string& expected) {
    int n = 0;
    if (!parseInt(value, n) || n < min || n > max) badValue(option, expected, value);
    return n;
}

float readFloat(const std::string& option, const std::string& value, float min, float max,
                const std::string& expected) {
    float x = 0.0f;
    if (!parseFloat(value, x) || !std::isfinite(x) || !(x >= min && x <= max))
        badValue(option, expected, value);
    return x;
}

// --- The shared options ---

void addSizeOption(CLI::App& app, ImageSize& out, const std::string& help) {
    addValue(
        app, "--size", "WxH",
        [&out](const std::string& v) {
            int w = 0, h = 0;
            if (!parseSize(v, w, h) || w < kMinImageSide || h < kMinImageSide || w > kMaxImageSide ||
                h > kMaxImageSide)
                badValue("--size",
                         "WxH with width and height in " + std::to_string(kMinImageSide) + ".." +
                             std::to_string(kMaxImageSide),
                         v);
            out = {{w, h}, true};
        },
        help);
}

namespace {

// One N of --res: an integer >= 2 or "auto" (0).
int readResolution(const std::string& v) {
    if (v == "auto") return 0;
    int n = 0;
    if (!parseInt(v, n) || n < 2) badValue("--res", "an integer N >= 2 or \"auto\"", v);
    return n;
}

} // namespace

void addResolutionOption(CLI::App& app, ResolutionRequest& out, const std::string& help) {
    addValue(
        app, "--res", "N|auto",
        [&out](const std::string& v) {
            const int n = readResolution(v);
            out.automatic = n == 0;
            out.fixed = n == 0 ? -1 : n;
        },
        help);
}

void addResolutionListOption(CLI::App& app, std::vector<int>& list, bool& given, ResolutionRequest& out,
                             const std::string& help) {
    addValue(
        app, "--res", "LIST",
        [&list, &given, &out](const std::string& v) {
            list.clear();
            given = true;
            size_t start = 0;
            for (;;) {
                const size_t comma = v.find(',', start);
                const int n = readResolution(v.substr(start, comma - start));
                if (n == 0) out.automatic = true;
                list.push_back(n);
                if (comma == std::string::npos) break;
                start = comma + 1;
            }
        },
        help);
}

void addBudgetOption(CLI::App& app, ResolutionRequest& out, const std::string& help) {
    addValue(
        app, "--budget-ms", "MS",
        [&out](const std::string& v) {
            float ms = 0.0f;
            if (!parseFloat(v, ms) || !std::isfinite(ms) || !(ms > 0.0f) || ms > 1e7f)
                badValue("--budget-ms", "a frame time in milliseconds, > 0", v);
            out.budgetMs = ms;
        },
        help);
}

Status checkResolutionRequest(const ResolutionRequest& request) {
    if (request.fixed > 0 && request.budgetMs >= 0.0)
        return makeError("--budget-ms chooses N itself: it cannot be combined with --res " +
                         std::to_string(request.fixed) +
                         " (use --res auto to bound it by the accuracy table as well)");
    return {};
}

void DrawChoices::applyTo(RenderOptions& options) const {
    options.vertexLighting = vertexLighting;
    options.litMesh = litMesh;
    options.drawMesh = drawMesh;
}

void addDrawOptions(CLI::App& app, DrawChoices& out) {
    addValue(
        app, "--vertex-lighting", "M",
        [&out](const std::string& v) {
            if (!parseVertexLighting(v, out.vertexLighting))
                badValue("--vertex-lighting", "off, on or auto", v);
        },
        "the draw's lighting: off (every pixel, the default), on (every vertex: about half the draw's "
        "rasterizer work on lavapipe for a fine mesh, softer highlights on a coarse one) or auto (per vertex "
        "on a CPU device while the triangles are at most 8 pixels on screen)");
    addValue(
        app, "--lit-mesh", "M",
        [&out](const std::string& v) {
            if (!parseMeshChoice(v, out.litMesh)) badValue("--lit-mesh", "full, simplified or auto", v);
        },
        "the triangles the voxel grid is built and lit from: full (the mesh's own, the default), simplified "
        "(a copy within a fifth of a voxel of the surface: voxelize and light several times faster for a "
        "fine mesh, the image a few per cent darker) or auto (simplified when that keeps at most half the "
        "triangles); the draw always takes the whole mesh");
    addValue(
        app, "--draw-mesh", "M",
        [&out](const std::string& v) {
            if (!parseMeshChoice(v, out.drawMesh)) badValue("--draw-mesh", "full, simplified or auto", v);
        },
        "the triangles the draw rasterizes: full (the mesh's own, the default), simplified (the coarsest of "
        "a chain of simplified copies that stays within a pixel of the surface on screen, chosen as the "
        "camera moves: a faster draw for a fine mesh on lavapipe, the silhouette and highlights a few levels "
        "apart) or auto (simplified on a CPU device such as lavapipe, full elsewhere)");
}

gpu::ContextOptions DeviceChoice::contextOptions() const {
    gpu::ContextOptions options;
    options.deviceSubstring = name;
    options.validation = validation;
    return options;
}

void addDeviceOptions(CLI::App& app, DeviceChoice& out) {
    addText(app, "--device", "NAME", out.name,
            "use the Vulkan device whose name contains NAME (also $STEPMAP_DEVICE)");
    addFlag(app, "--validation", out.validation,
            "enable the Vulkan validation layers (also $STEPMAP_VALIDATION=1)");
}

void addDevicesOption(CLI::App& app, int& devices, bool& given, const std::string& help) {
    const std::string expected = "a device count from 1 to " + std::to_string(kMaxDevices);
    addValue(
        app, "--devices", "N",
        [&devices, &given, expected](const std::string& v) {
            devices = readInt("--devices", v, 1, kMaxDevices, expected);
            given = true;
        },
        help);
}

void addReferenceCpuOption(CLI::App& app, bool& out, const std::string& help) {
    addFlag(app, "--reference-cpu", out, help);
}

void addLookOptions(CLI::App& app, ExposureChoice& exposure, TonemapChoice& tonemap,
                    const std::string& appliesTo) {
    addValue(
        app, "--exposure", "EV",
        [&exposure](const std::string& v) {
            exposure.given = true;
            if (v == "auto") {
                exposure.automatic = true;
                return;
            }
            float ev = 0.0f;
            if (!parseFloat(v, ev) || !(std::fabs(ev) <= kMaxExposureEv))
                badValue("--exposure", "auto or a number of stops in [-20, 20]", v);
            exposure.ev = ev;
            exposure.automatic = false;
        },
        appliesTo +
            ": multiply the image by 2^EV (-20 to 20, default 0), or auto: the largest exposure that leaves "
            "at most 1.5 % of the object's pixels at full scale and their mean level at most 55 %");
    addValue(
        app, "--tonemap", "T",
        [&tonemap](const std::string& v) {
            if (!parseTonemap(v, tonemap.curve)) badValue("--tonemap", "none, neutral or aces", v);
            tonemap.given = true;
        },
        appliesTo +
            ": none (clip; the default), neutral (Khronos PBR Neutral; the default with --exposure auto) or "
            "aces (ACES filmic), after the exposure");
}

ImageLook imageLook(const ExposureChoice& exposure, const TonemapChoice& tonemap) {
    ImageLook look;
    look.exposureEv = exposure.ev;
    look.autoExposure = exposure.automatic;
    look.tonemap = tonemap.given ? tonemap.curve : exposure.automatic ? Tonemap::Neutral : Tonemap::None;
    return look;
}

void addTechniqueOption(CLI::App& app, std::optional<Technique>& out) {
    addValue(
        app, "--technique", "T",
        [&out](const std::string& v) {
            Technique t;
            if (!parseTechnique(v, t)) badValue("--technique", kTechniqueNames, v);
            out = t;
        },
        "voxel (the default: the voxel methods), thickness or screen-space: the baselines real-time engines "
        "ship, with no voxel pass (docs/method.md, \"Baseline techniques\"); overrides the scene's "
        "\"technique\"");
}

Status MethodChoice::applyTo(Scene& scene) const {
    if (technique) scene.technique.kind = *technique;
    PropagationSettings& p = scene.propagation;
    if (cutoff >= 0.0f) p.cutoffRadiance = cutoff;
    if (!calibration.empty())
        scene.material.calibration = calibration == "diffusion"      ? Calibration::Diffusion
                                     : calibration == "paper_scaled" ? Calibration::PaperScaled
                                                                     : Calibration::Paper;
    float temperature = softmin;
    int clusters = multi;
    if (propagation == "exact" || propagation == "fluence") {
        if (softmin >= 0.0f || multi > 0)
            return makeError("--propagation " + propagation +
                             " cannot be combined with --softmin or --multi");
        p.method = propagation == "exact" ? PropagationMethod::Exact : PropagationMethod::Fluence;
    } else if (propagation == "softmin" && temperature < 0.0f) {
        temperature = 0.05f;
    } else if (propagation == "multi" && clusters == 0) {
        clusters = 4;
    }
    if (temperature >= 0.0f) {
        p.method = PropagationMethod::Softmin;
        p.temperature = temperature;
    }
    if (clusters > 0) {
        p.method = PropagationMethod::Multi;
        p.clusters = clusters;
    }
    if (!fluenceTerms.empty()) {
        if (!p.fluence())
            return makeError("--fluence-terms is only for the fluence method (--propagation fluence)");
        p.unscattered = terms.unscattered;
        p.singleScattering = terms.singleScattering;
        p.directionalExit = terms.directionalExit;
    }
    return {};
}

void addMethodOptions(CLI::App& app, MethodChoice& out) {
    addTechniqueOption(app, out.technique);
    addValue(
        app, "--propagation", "M",
        [&out](const std::string& v) {
            if (v != "exact" && v != "softmin" && v != "multi" && v != "fluence")
                badValue("--propagation", "exact, softmin, multi or fluence", v);
            out.propagation = v;
        },
        "exact, softmin, multi or fluence: the paper's step map, its soft-min or several-map variants "
        "(temperature and count from --softmin / --multi, else 0.05 and 4), or the fluence method (a "
        "diffusion solve on the voxel grid, in absolute units: no calibration); overrides the scene's "
        "\"propagation\"");
    addValue(
        app, "--softmin", "T",
        [&out](const std::string& v) {
            out.softmin =
                readFloat("--softmin", v, 0.0f, float(kMaxSoftminTemperature), "a temperature in [0, 10]");
        },
        "soft-min propagation at temperature T (optical depth, 0 to 10; 0 = the exact step map): "
        "near-shortest paths add up; overrides the scene's \"propagation\"");
    addValue(
        app, "--multi", "K",
        [&out](const std::string& v) {
            out.multi = readInt("--multi", v, 1, kMaxSourceClusters, "a cluster count from 1 to 8");
        },
        "several step maps summed in radiance: one per light when the scene has several lights, else K "
        "clusters (1 to 8; 1 = the paper's step map) of the light's entry points, each weighted by its share "
        "of the entering light; overrides the scene's \"propagation\"");
    addValue(
        app, "--fluence-terms", "L",
        [&out](const std::string& v) {
            if (!stepmap::parseFluenceTerms(v, out.terms))
                badValue("--fluence-terms", "all, none or a list of unscattered, single and exit", v);
            out.fluenceTerms = v;
        },
        "the fluence method's near-surface terms: all (the default), none (the diffusion solve alone) or a "
        "comma-separated list of unscattered (light that crosses a thin part unscattered does not feed the "
        "diffusion), single (single scattering marched below each vertex) and exit (the diffusion's "
        "directional exit, (2 + 3 cos) / 4); needs the fluence method");
    addValue(
        app, "--calibration", "NAME",
        [&out](const std::string& v) {
            if (v != "paper" && v != "paper_scaled" && v != "diffusion")
                badValue("--calibration", "paper, paper_scaled or diffusion", v);
            out.calibration = v;
        },
        "paper, paper_scaled or diffusion: how sigma_s, sigma_a become step cost and exp(-w) becomes "
        "radiance (docs/accuracy.md); overrides material.calibration");
    addValue(
        app, "--cutoff", "X",
        [&out](const std::string& v) {
            float x = 0.0f;
            if (!parseFloat(v, x) || !(x >= 0.0f && x < 1.0f)) badValue("--cutoff", "a number in [0, 1)", v);
            out.cutoff = x;
        },
        "stop propagating where exp(-w) < X (default 1/1024; 0 = off, exact everywhere)");
}

} // namespace stepmap::cli
