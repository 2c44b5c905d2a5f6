#include "options.h"

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "cli.h"
#include "res_option.h"
#include "viewer_log.h"

namespace stepmap::viewer {

namespace {

const char* kUsage = R"(usage: stepmap-viewer [scene.json] [options]

Shows a translucent object lit by the voxel step map (Ozawa et al.) in a window, with a panel to change
the model, resolution, material, light, motion and debug views live. Starts on a back-lit translucent
torus that twists and slowly turns, or on the scene file given (docs/scene-format.md: its mesh,
material, light, camera, resolution and deformation). With --headless it renders frames offscreen to
PNG instead (no window).

options:
  --headless          no window: render --frames frames offscreen and write DIR/frame_0000.png ...
  --out DIR           headless output folder (created if missing; default stepmap-viewer-frames)
  --frames N          number of frames (headless: default 30; windowed: quit after N frames)
  --dt S              headless: animation seconds per frame (default 1/30)
  --screenshot FILE   windowed: write the window (with the panel) to FILE (.png) after a few frames
                      (or at --frames) and quit; the P key writes it too, without quitting
  --mesh FILE         add this glTF mesh (.glb/.gltf) to the models and start on it
  --model NAME        start on NAME: sphere, torus, box, plate, bunny, dragon, buddha, cesium_man,
                      morph_sphere (the last five need the assets folder), mesh (--mesh) or
                      scene (the scene file)
  --res N             voxels across the object's longest side (N >= 2, default 32 or the scene's)
  --res auto          choose N from the accuracy table for this kind of scene (light from the back,
                      side or front; thin or bulky; homogeneous or heterogeneous): the smallest N
                      within 5 %% of the best N's mean FLIP; the panel shows the choice and why
                      (key A chooses again for the scene as it is then)
  --budget-ms MS      choose the largest N whose full frame takes at most MS ms, timed at the start
                      on this device; with --res auto the smaller of the two
  --size WxH          window or image size in pixels (default 960x640; headless: or the scene's)
  --no-vsync          present without waiting for the display (mailbox or immediate)
  --reference-cpu     start on the CPU reference path (key C toggles it)
  --technique T       voxel (the default: the voxel methods), thickness or screen-space: the
                      baselines engines ship, with no voxel pass (docs/method.md); overrides the
                      scene file's "technique"
  --vertex-lighting M light the mesh per pixel (off, the default), per vertex (on: faster on
                      lavapipe, softer highlights on a coarse mesh) or auto (per vertex on a CPU
                      device while the triangles are at most 8 pixels on screen); also in the panel
  --lit-mesh M        build and light the voxel grid from the mesh's own triangles (full, the
                      default), from a simplified copy within a fifth of a voxel of its surface
                      (simplified: faster for a fine mesh, a few per cent darker) or from that copy
                      when it halves the triangles (auto); also in the panel
  --draw-mesh M       draw the mesh's own triangles (full, the default), the coarsest of a chain of
                      simplified copies within a pixel of the surface on screen, chosen frame by
                      frame as the camera moves (simplified: a faster draw for a fine mesh on
                      lavapipe), or that chain on a CPU device only (auto); also in the panel
  --script ACTIONS    replay input actions, e.g. "3:drag 40 0;5:key L;8:scroll 2" (frame:action;
                      --script @FILE reads them from FILE, separated by ';' or new lines;
                      actions: drag DX DY, lightdrag DX DY, scroll STEPS, key K, resize W H, and
                      settings by name: light add point|spot|directional, light remove,
                      light select I, light type T, light intensity X, light colour R G B,
                      light angles AZ EL, light direction X Y Z, light position X Y Z,
                      light distance D, light cone ANGLE SOFT, light orbit on|off,
                      orbit-speed DEG, propagation exact | softmin TAU | multi K | fluence, calibration NAME,
                      density uniform|core|veins|shell [KEY VALUE]... (the scene format's keys),
                      density npy FILE [[scale] S] (a .npy volume over the object's box, its
                      values times S; a file that cannot be read is refused with its name and
                      what is wrong; without FILE the volume loaded last),
                      rgb on|off, sigma_s X [Y Z], sigma_a X [Y Z], transmittance T,
                      colour R G B, res N | res auto)
  --device NAME       use the Vulkan device whose name contains NAME (also $STEPMAP_DEVICE)
  --devices N         render on N devices (1 to 4, default 1) taking the frames in turn
                      (alternate-frame rendering): each device renders its frame while the others
                      render theirs, and a frame reaches the screen N - 1 frames later. On
                      lavapipe a device is a set of CPU threads, and a second one fills the time
                      the first leaves the cores idle (more frames per second, N renderers'
                      memory); a real GPU overlaps frames by itself. The frames are the ones one
                      device would draw (headless: the same files)
  --validation        enable the Vulkan validation layers (also $STEPMAP_VALIDATION=1)
  --soak-report FILE  headless: write one JSON line a frame to FILE: the frame's time, the scene,
                      the live Vulkan objects by kind and the device memory the engine allocated,
                      VK_EXT_memory_budget's usage where the device has it, resident memory, open
                      file descriptors and validation messages (tools/soak/soak.py reads it)
  -h, --help          show this help

The Stanford meshes and the deforming glTF samples are listed when the assets folder is found:
$STEPMAP_ASSETS, else the source tree's assets/, else assets in a folder above the executable.

controls:
%s
exit status: 0 on success, 1 on an error (one line on stderr saying what), 2 on bad usage.
)";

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

int usageError(const std::string& message) {
    std::fprintf(stderr, "stepmap-viewer: %s (see --help)\n", message.c_str());
    return 2;
}

} // namespace

const char* controlsText() {
    return kControls;
}

int parseOptions(int argc, char** argv, Options& o) {
    bool framesGiven = false;
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
        if (a == "-h" || a == "--help") {
            std::printf(kUsage, kControls);
            return 0;
        } else if (a == "--headless")
            o.headless = true;
        else if (a == "--no-vsync")
            o.vsync = false;
        else if (a == "--validation")
            o.validation = true;
        else if (a == "--reference-cpu")
            o.cpuReference = true;
        else if (a == "--out" || a == "--frames" || a == "--dt" || a == "--screenshot" || a == "--mesh" ||
                 a == "--model" || a == "--res" || a == "--size" || a == "--device" || a == "--script" ||
                 a == "--budget-ms" || a == "--vertex-lighting" || a == "--lit-mesh" ||
                 a == "--draw-mesh" || a == "--devices" || a == "--soak-report" || a == "--technique") {
            if (i + 1 >= argc) return usageError(a + " needs a value");
            std::string v = argv[++i];
            if (a == "--out")
                o.outDir = v;
            else if (a == "--vertex-lighting") {
                if (!cli::parseVertexLighting(v, o.vertexLighting))
                    return usageError("--vertex-lighting: expected off, on or auto, got \"" + v + "\"");
            }
            else if (a == "--technique") {
                Technique t;
                if (!parseTechnique(v, t)) return usageError("--technique: expected " + std::string(kTechniqueNames) + ", got \"" + v + "\"");
                o.technique = t;
            }
            else if (a == "--lit-mesh") {
                if (!cli::parseMeshChoice(v, o.litMesh))
                    return usageError("--lit-mesh: expected full, simplified or auto, got \"" + v + "\"");
            }
            else if (a == "--draw-mesh") {
                if (!cli::parseMeshChoice(v, o.drawMesh))
                    return usageError("--draw-mesh: expected full, simplified or auto, got \"" + v + "\"");
            }
            else if (a == "--devices") {
                if (!cli::parseInt(v, o.devices)) return usageError("--devices: \"" + v + "\" is not an integer");
                if (o.devices < 1 || o.devices > kMaxDevices)
                    return fail("--devices " + v + ": must be a device count from 1 to " + std::to_string(kMaxDevices));
            }
            else if (a == "--screenshot")
                o.screenshot = v;
            else if (a == "--mesh")
                o.mesh = v;
            else if (a == "--model")
                o.model = v;
            else if (a == "--device")
                o.device = v;
            else if (a == "--script" && !v.empty() && v[0] == '@') {
                // A long script (tools/soak/soak.py's) from a file: actions separated by ';' or lines.
                std::ifstream file(v.substr(1));
                std::stringstream text;
                if (!(file && text << file.rdbuf()))
                    return fail("--script " + v + ": cannot read the file, or it is empty");
                o.script = text.str();
                for (char& c : o.script)
                    if (c == '\n') c = ';';
            } else if (a == "--script")
                o.script = v;
            else if (a == "--soak-report")
                o.soakReport = v;
            else if (a == "--frames") {
                if (!cli::parseInt(v, o.frames))
                    return usageError("--frames: \"" + v + "\" is not an integer");
                if (o.frames < 1) return fail("--frames " + v + ": must be at least 1");
                framesGiven = true;
            } else if (a == "--dt") {
                float dt = 0.0f;
                if (!cli::parseFloat(v, dt)) return usageError("--dt: \"" + v + "\" is not a number");
                if (!(dt >= 0.0f && dt <= 60.0f)) return fail("--dt " + v + ": must be in [0, 60] seconds");
                o.dt = dt;
            } else if (a == "--res") {
                if (Status ok = cli::parseResolutionValue(v, o.resolutionRequest); !ok) return fail(ok.error().message);
                if (o.resolutionRequest.fixed > 0) o.resolution = o.resolutionRequest.fixed;
                o.resolutionGiven = o.resolutionRequest.fixed > 0;
            } else if (a == "--budget-ms") {
                if (Status ok = cli::parseBudgetValue(v, o.resolutionRequest); !ok) return fail(ok.error().message);
            } else if (a == "--size") {
                if (!cli::parseSize(v, o.size.x, o.size.y))
                    return usageError("--size: expected WxH, got \"" + v + "\"");
                if (o.size.x < 16 || o.size.y < 16 || o.size.x > 16384 || o.size.y > 16384)
                    return fail("--size " + v + ": width and height must be in 16..16384");
                o.sizeGiven = true;
            }
        } else if (!a.empty() && a[0] == '-')
            return usageError("unknown option " + a);
        else if (o.scenePath.empty())
            o.scenePath = a;
        else
            return usageError("more than one scene file given (" + o.scenePath + ", " + a + ")");
    }
    if (Status ok = cli::checkResolutionRequest(o.resolutionRequest); !ok) return usageError(ok.error().message);
    if (o.headless) {
        if (!framesGiven) o.frames = 30;
        if (o.outDir.empty()) o.outDir = "stepmap-viewer-frames";
        if (!o.screenshot.empty())
            return usageError("--screenshot is for the window; --headless writes every frame to --out");
    } else if (!o.outDir.empty()) {
        return usageError("--out is for --headless; in a window use --screenshot FILE");
    } else if (!o.soakReport.empty()) {
        return usageError("--soak-report is for --headless");
    }
    return -1;
}

} // namespace stepmap::viewer
