#include "options.h"

#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include "command_line.h"
#include "render/image_io.h"
#include "viewer_log.h"

namespace stepmap::viewer {

namespace {

const char* kAbout =
    "Shows a translucent object lit by the voxel step map (Ozawa et al.) in a window, with a panel to change "
    "the model, resolution, material, light, motion and debug views live. Starts on a back-lit translucent "
    "torus that twists and slowly turns, or on the scene file given (docs/scene-format.md: its mesh, "
    "material, light, camera, resolution and deformation). With --headless it renders frames offscreen to "
    "PNG instead (no window).";

const char* kScriptHelp =
    "replay input actions, e.g. \"3:drag 40 0;5:key L;8:scroll 2\" (frame:action; --script @FILE reads "
    "them from FILE, separated by ';' or new lines; actions: drag DX DY, lightdrag DX DY, scroll STEPS, "
    "key K, resize W H, minimise MS (the window minimised for MS milliseconds, then restored), and "
    "settings by name: light add point|spot|directional, light remove, light select I, light type T, "
    "light intensity X, light colour R G B, light angles AZ EL, light direction X Y Z, light position X Y "
    "Z, light distance D, light cone ANGLE SOFT, light orbit on|off, orbit-speed DEG, propagation exact | "
    "softmin TAU | multi K | fluence, calibration NAME, density uniform|core|veins|shell [KEY VALUE]... "
    "(the scene format's keys), density npy FILE [[scale] S] (a .npy volume over the object's box, its "
    "values times S; a file that cannot be read is refused with its name and what is wrong; without FILE "
    "the volume loaded last), rgb on|off, sigma_s X [Y Z], sigma_a X [Y Z], transmittance T, colour R G "
    "B, res N | res auto, exposure EV | exposure auto, tonemap none|neutral|aces, devices N (the frames "
    "from then on on N devices in turn, as --devices N: new devices and renderers for the same scene)). "
    "A refused action is a runtime error (exit status 1), as a bad scene file is";

const char* kControls = R"(  left drag           orbit the camera
  shift + left drag   move the light (also right drag)
  mouse wheel         zoom
  space               pause / resume the motion
  . (period)          step one frame while paused
  [ / ]               resolution N down / up by 8
  M                   next model
  D                   next deformer (none, twist, bend, breathe, the glTF animation)
  C                   GPU / CPU reference path
  L                   turn the selected light 45 degrees about the vertical axis
  O                   the selected light orbits (moving light) / stops
  A                   choose N again (--res auto / --budget-ms, else the accuracy table)
  G                   grey / RGB coefficients
  H                   density: uniform, core, veins, shell, the .npy volume (once one is loaded)
  K                   calibration: paper, paper_scaled, diffusion
  T                   propagation: exact (the paper), soft-min, several step maps
  0 - 4               debug view: none, voxel points, voxel boxes, step map slice, surface voxels
  5                   per-vertex radiance only (on / off)
  R                   reset camera and light
  V                   vsync on / off
  tab                 hide / show the panel
  P                   write a screenshot
  esc, Q              quit
)";

// What the options are parsed into before they go into Options (the shared options' own types).
struct Parsed {
    cli::ImageSize size;
    cli::DrawChoices draw;
    cli::DeviceChoice device;
    bool framesGiven = false, devicesGiven = false, noVsync = false;
};

void addRunOptions(CLI::App& app, Options& o, Parsed& p) {
    cli::addFlag(app, "--headless", o.headless,
                 "no window: render --frames frames offscreen and write DIR/frame_0000.png ...");
    cli::addText(app, "--out", "DIR", o.outDir,
                 "headless output folder (created if missing; default stepmap-viewer-frames)");
    cli::addValue(
        app, "--frames", "N",
        [&o, &p](const std::string& v) {
            o.frames = cli::readInt("--frames", v, 1, std::numeric_limits<int>::max(), "an integer >= 1");
            p.framesGiven = true;
        },
        "number of frames (headless: default 30; windowed: quit after N frames)");
    cli::addValue(
        app, "--dt", "S",
        [&o](const std::string& v) {
            o.dt = cli::readFloat("--dt", v, 0.0f, 60.0f, "a number of seconds in [0, 60]");
        },
        "headless: animation seconds per frame (default 1/30)");
    cli::addValue(
        app, "--screenshot", "FILE",
        [&o](const std::string& v) {
            if (Status ok = checkImageFormat(v); !ok)
                throw cli::UsageError("--screenshot " + ok.error().message);
            o.screenshot = v;
        },
        "windowed: write the window (with the panel) to FILE (.png) after a few frames (or at --frames) and "
        "quit; the P key writes it too, without quitting");
    cli::addText(app, "--mesh", "FILE", o.mesh,
                 "add this glTF mesh (.glb/.gltf) to the models and start on it");
    cli::addText(
        app, "--model", "NAME", o.model,
        "start on NAME: sphere, torus, box, plate, bunny, dragon, buddha, cesium_man, morph_sphere (the last "
        "five need the assets folder), mesh (--mesh) or scene (the scene file)");
}

void addViewOptions(CLI::App& app, Options& o, Parsed& p) {
    cli::addResolutionOption(
        app, o.resolutionRequest,
        "voxels across the object's longest side (N >= 2, default 32 or the scene's), or auto: N from the "
        "accuracy table for this kind of scene (light from the back, side or front; thin or bulky; "
        "homogeneous or heterogeneous): the smallest N within 5 % of the best N's mean FLIP; the panel shows "
        "the choice and why (key A chooses again for the scene as it is then)");
    cli::addBudgetOption(
        app, o.resolutionRequest,
        "choose the largest N whose full frame takes at most MS ms, timed at the start on this device; with "
        "--res auto the smaller of the two");
    cli::addSizeOption(app, p.size,
                       "window or image size in pixels (default 960x640; headless: or the scene's)");
    cli::addFlag(app, "--no-vsync", p.noVsync,
                 "present without waiting for the display (mailbox or immediate)");
    cli::addReferenceCpuOption(app, o.cpuReference, "start on the CPU reference path (key C toggles it)");
    cli::addTechniqueOption(app, o.technique);
    cli::addDrawOptions(app, p.draw);
    for (const char* name : {"--vertex-lighting", "--lit-mesh", "--draw-mesh"})
        cli::appendHelp(app, name, "; also in the panel");
    cli::addLookOptions(app, o.exposure, o.tonemap, "the displayed image");
    cli::addText(app, "--script", "ACTIONS", o.script, kScriptHelp);
}

void addDeviceOptions(CLI::App& app, Options& o, Parsed& p) {
    cli::addDeviceOptions(app, p.device);
    cli::addDevicesOption(
        app, o.devices, p.devicesGiven,
        "render on N devices (1 to 8, default 1) taking the frames in turn (alternate-frame rendering): each "
        "device renders its frame while the others render theirs, and a frame reaches the screen N - 1 "
        "frames later. On lavapipe a device is a set of CPU threads, and a second one fills the time the "
        "first leaves the cores idle (more frames per second, N renderers' memory); a real GPU overlaps "
        "frames by itself. The frames are the ones one device would draw (headless: the same files)");
    cli::addText(
        app, "--soak-report", "FILE", o.soakReport,
        "write one JSON line a frame (in a window, a presented frame) to FILE: the frame's time, the scene, "
        "the window's size, present mode and minimise count, the live Vulkan objects by kind and the device "
        "memory the engine allocated, VK_EXT_memory_budget's usage where the device "
        "has it, resident memory, the C heap, open file descriptors and validation messages "
        "(tools/soak/soak.py reads it)");
}

// --script @FILE: the actions from FILE (tools/soak/soak.py's scripts), separated by ';' or lines.
Status readScriptFile(std::string& script) {
    std::ifstream file(script.substr(1));
    std::stringstream text;
    if (!(file && text << file.rdbuf()))
        return makeError("--script " + script + ": cannot read the file, or it is empty");
    script = text.str();
    for (char& c : script)
        if (c == '\n') c = ';';
    return {};
}

// The options that only make sense together; the message of a usage error.
Status checkCombinations(const Options& o) {
    if (Status ok = cli::checkResolutionRequest(o.resolutionRequest); !ok) return ok;
    if (o.headless && !o.screenshot.empty())
        return makeError("--screenshot is for the window; --headless writes every frame to --out");
    if (!o.headless && !o.outDir.empty())
        return makeError("--out is for --headless; in a window use --screenshot FILE");
    return {};
}

} // namespace

const char* controlsText() {
    return kControls;
}

int parseOptions(int argc, char** argv, Options& o) {
    cli::CommandLine line("stepmap-viewer", "[scene.json] [options]", kAbout);
    CLI::App& app = line.app();
    Parsed p;
    app.add_option("scene", o.scenePath, "the scene file (docs/scene-format.md)");
    line.setExtraArgumentMessage([&o](const std::string& extra) {
        return "more than one scene file given (" + o.scenePath + ", " + extra + ")";
    });
    addRunOptions(app, o, p);
    addViewOptions(app, o, p);
    addDeviceOptions(app, o, p);
    line.setEpilogue(
        "The Stanford meshes and the deforming glTF samples are listed when the assets folder is found: "
        "$STEPMAP_ASSETS, else the source tree's assets/, else assets in a folder above the executable.\n\n"
        "controls:\n" +
        std::string(kControls));
    if (int code = line.parse(argc, argv); code >= 0) return code;

    if (o.resolutionRequest.fixed > 0) o.resolution = o.resolutionRequest.fixed;
    o.resolutionGiven = o.resolutionRequest.fixed > 0;
    if (p.size.given) o.size = p.size.size;
    o.sizeGiven = p.size.given;
    o.vertexLighting = p.draw.vertexLighting;
    o.litMesh = p.draw.litMesh;
    o.drawMesh = p.draw.drawMesh;
    o.vsync = !p.noVsync;
    o.device = p.device.name;
    o.validation = p.device.validation;
    if (Status ok = checkCombinations(o); !ok) return line.usageError(ok.error().message);
    if (o.headless) {
        if (!p.framesGiven) o.frames = 30;
        if (o.outDir.empty()) o.outDir = "stepmap-viewer-frames";
    }
    if (!o.script.empty() && o.script[0] == '@') {
        if (Status ok = readScriptFile(o.script); !ok) return line.fail(ok.error().message);
    }
    return -1;
}

} // namespace stepmap::viewer
