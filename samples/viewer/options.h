// stepmap-viewer's command line.
#pragma once

#include <optional>
#include <string>

#include <glm/glm.hpp>

#include "command_line.h"
#include "render/auto_res.h"

namespace stepmap::viewer {

struct Options {
    bool headless = false;
    int frames = -1;        // quit after this many frames (windowed: -1 = run until closed)
    double dt = 1.0 / 30.0; // headless: animation seconds per frame
    std::string outDir;     // headless: where frame_0000.png ... go
    std::string screenshot; // windowed: write the window here (after a few frames, then quit)
    std::string mesh;       // a glTF file to add to the models and start on
    std::string model;      // start on this model (see --help)
    std::string device;
    std::string script;    // input actions to replay, "FRAME:ACTION;..." (controls.h)
    std::string scenePath; // a scene file (docs/scene-format.md) to add to the models and start on
    int resolution = 32;
    bool resolutionGiven = false;
    ResolutionRequest resolutionRequest; // --res auto, --budget-ms
    glm::ivec2 size{960, 640}; // window (or headless image) size
    bool sizeGiven = false;
    bool vsync = true;
    bool validation = false;
    bool cpuReference = false;
    std::optional<Technique> technique; // --technique: overrides the scene file's
    int vertexLighting = 0; // --vertex-lighting (RenderOptions::vertexLighting)
    int litMesh = 0;        // --lit-mesh (RenderOptions::litMesh)
    int drawMesh = 0;       // --draw-mesh (RenderOptions::drawMesh)
    int devices = 1;        // --devices: renderers on devices of their own, taking the frames in turn
    std::string soakReport; // one JSON line a frame of live objects and memory (--soak-report)
    // --exposure EV|auto and --tonemap none|neutral|aces: the look of the displayed image, as in
    // stepmap-render (cli::imageLook).
    cli::ExposureChoice exposure;
    cli::TonemapChoice tonemap;
};

// Parse argv. Returns -1 to go on, or the exit status to quit with (0 after --help, 2 after a usage
// error: an unknown option, a bad or missing value, options that conflict), having printed the message.
int parseOptions(int argc, char** argv, Options& options);

// The keyboard and mouse controls, one per line (for --help and the on-screen list).
const char* controlsText();

} // namespace stepmap::viewer
