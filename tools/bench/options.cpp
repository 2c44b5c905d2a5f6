// stepmap-bench's command line (options.h).
#include "options.h"

#include <limits>

namespace stepmap::bench {

namespace {

constexpr int kMaxInt = std::numeric_limits<int>::max();

void addWhatOptions(CLI::App& app, Command& c) {
    cli::addValue(
        app, "--models", "LIST",
        [&c](const std::string& v) {
            c.modelNames.clear();
            size_t start = 0;
            for (;;) {
                const size_t comma = v.find(',', start);
                c.modelNames.push_back(v.substr(start, comma - start));
                if (c.modelNames.back().empty())
                    throw cli::UsageError("--models: empty name in \"" + v + "\"");
                if (comma == std::string::npos) break;
                start = comma + 1;
            }
        },
        "comma list: sphere, torus, plate, box (procedural); bunny, bunny_lo, dragon, dragon_lo, buddha, "
        "buddha_lo (Stanford meshes from the assets folder: $STEPMAP_ASSETS, else the source tree's assets/, "
        "else an assets folder beside or above the executable, else ./assets); or .glb/.gltf paths. Default torus,sphere, plus bunny_lo when assets exist");
    app.add_option(
           "--scene", c.sceneFiles,
           "time this scene file (mesh, material, light, camera and image size; --size overrides the size) "
           "instead of --models; may be given more than once")
        ->type_name("FILE")
        ->expected(1)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    cli::addResolutionListOption(
        app, c.resolutions, c.resGiven, c.autoRequest,
        "comma list of resolutions N >= 2 (default 16,32,64); \"auto\" in the list is N chosen per model "
        "from the accuracy table, as stepmap-render --res auto does (the choice and its reason go to stderr "
        "and into the JSON's res_choice)");
    cli::addBudgetOption(
        app, c.autoRequest,
        "\"auto\" entries (or, without --res, the one row per model) take the largest N whose full frame "
        "fits MS milliseconds, timed first on this device (with \"auto\" in --res: the smaller of that and "
        "the accuracy table's N)");
}

void addFrameOptions(CLI::App& app, Settings& s) {
    cli::addValue(
        app, "--frames", "K",
        [&s](const std::string& v) { s.frames = cli::readInt("--frames", v, 1, kMaxInt, "an integer >= 1"); },
        "frames measured per row and kind of frame; medians over them (default 20)");
    cli::addValue(
        app, "--warmup", "W",
        [&s](const std::string& v) { s.warmup = cli::readInt("--warmup", v, 0, kMaxInt, "an integer >= 0"); },
        "frames run and discarded before measuring each kind (default 3)");
    cli::addSizeOption(app, s.size, "image size in pixels (default 800x600; overrides a --scene file's)");
    cli::addValue(
        app, "--density", "KIND",
        [&s](const std::string& v) {
            if (v != "none" && v != "core" && v != "veins")
                cli::badValue("--density", "none, core or veins", v);
            s.density = v;
        },
        "material density: none (homogeneous, the default), core or veins (heterogeneous, 32^3 samples over "
        "the mesh's box; rows are named model/KIND)");
    cli::addMethodOptions(app, s.method);
    cli::appendHelp(
        app, "--propagation",
        "(default exact); rows are named model/multiK, model/softminT or model/fluence (the fluence pass is "
        "the fluence column, the rounds column its V-cycles)");
    cli::appendHelp(app, "--fluence-terms", "(rows are named model/fluence-L unless all)");
    cli::appendHelp(app, "--calibration", "(rows are named model/NAME)");
    cli::addFlag(
        app, "--rgb-together", s.rgbTogether,
        "RGB materials: propagate the three colour channels of a voxel together as a vec3, one work item per "
        "brick, instead of one work item per channel (the default); rows are named model/vec3");
    cli::addFlag(
        app, "--deform", s.deform,
        "deform the mesh every frame: a glTF file's own animation (skins, morph targets) when it has one, "
        "else a twist (amplitude 0.8 rad, 0.5 cycles/s); the full frames then advance the time by 1/60 s "
        "each, so the deform pass and everything after it run every frame (deform_ms is that pass's GPU "
        "time)");
    cli::addDrawOptions(app, s.draw);
    cli::appendHelp(
        app, "--vertex-lighting",
        "; rows are named model/vertex-lit or model/auto-lit, and the JSON's draw_lighting says which the "
        "draw used");
    cli::appendHelp(
        app, "--lit-mesh",
        "; rows are named model/simplified or model/auto-mesh unless full, and the \"lit\" column and the "
        "JSON's lit_triangles say how many triangles they read");
    cli::appendHelp(
        app, "--draw-mesh",
        "; rows are named model/draw-simplified or model/draw-auto unless full, and the \"drawn\" column and "
        "the JSON's draw_triangles say how many it drew");
    cli::addLookOptions(app, s.exposure, s.tonemap, "a displayed image's look");
    cli::appendHelp(
        app, "--tonemap",
        "; the bench writes no image, so the two change nothing it measures (taken so that a command line "
        "means the same in every program)");
}

void addOutputOptions(CLI::App& app, Command& c) {
    cli::addDevicesOption(
        app, c.set.devices, c.set.devicesGiven,
        "also time the full frames rendered by N devices in turn (alternate-frame rendering, "
        "render/alternate_frames.h: a renderer per device, each on a thread of its own, frame k on device k "
        "mod N; on lavapipe a device is a set of CPU threads, and a second one fills the time the first "
        "leaves its cores idle): columns \"afr ms\" and \"afr fps\", JSON afr_frame_ms and afr_fps (the "
        "median over the frames of a whole turn's time per frame). 1 to 8, default 2; 1 turns it off. Each "
        "frame is the one a single device draws; it is ready later. Without --devices, a second device or "
        "renderer that cannot be made (too little memory) drops the columns with a warning; with it, that is "
        "an error");
    cli::addText(
        app, "--json", "FILE", c.jsonPath,
        "also write the rows as a JSON list (written atomically); besides the medians (<pass>_ms) it holds "
        "each pass's fastest full frame (<pass>_ms_min), which moves less than the median on a machine "
        "shared with other work, and draw_pixels, how many of the image's pixels the last full frame's draw "
        "cleared and rasterized (from the image's corner to the far corner of the object's)");
    cli::addText(app, "--csv", "FILE", c.csvPath, "also write the rows as CSV (written atomically)");
    cli::addDeviceOptions(app, c.device);
    cli::appendHelp(app, "--validation", "; a validation message makes the run fail");
}

} // namespace

void addOptions(cli::CommandLine& line, Command& c) {
    CLI::App& app = line.app();
    addWhatOptions(app, c);
    addFrameOptions(app, c.set);
    addOutputOptions(app, c);
}

Status finishCommand(Command& c) {
    if (c.autoRequest.budgetMs >= 0.0) {
        if (!c.resGiven)
            c.resolutions = {0};
        else if (!c.autoRequest.automatic)
            return makeError(
                "--budget-ms chooses N itself: give it without --res, or with \"auto\" in --res");
    }
    if (!c.sceneFiles.empty() && !c.modelNames.empty())
        return makeError("--scene and --models cannot be combined");
    return {};
}

} // namespace stepmap::bench
