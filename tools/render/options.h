// stepmap-render's command line: the shared options (tools/common/command_line.h) and its own.
#pragma once

#include <string>

#include "command_line.h"
#include "scene/animation.h"

namespace stepmap::render {

struct Command {
    std::string scenePath; // empty: the default scene
    std::string outPath = "stepmap.png";
    std::string meshPath, gridDumpDir, sceneDumpDir;
    std::string materialName; // "list": print the presets
    double sizeMm = -1.0;     // --size-mm; < 0 when not given
    cli::ExposureChoice exposure;
    cli::TonemapChoice tonemap;
    cli::ImageSize size;
    ResolutionRequest resolution;
    cli::MethodChoice method;
    cli::DrawChoices draw;
    cli::DeviceChoice device;
    int msaa = 1;
    bool cpuReference = false, stats = false, printKind = false;
    std::string deformKind; // --deform; empty when not given
    double time = -1.0;
    float amplitude = 0.0f, speed = 0.0f;
    bool timeGiven = false, amplitudeGiven = false, speedGiven = false;
};

// Defines stepmap-render's options on `line`, bound to `command`.
void addOptions(cli::CommandLine& line, Command& command);

// The checks of options against each other once all are read; the message of a usage error.
Status checkCommand(const Command& command);

} // namespace stepmap::render
