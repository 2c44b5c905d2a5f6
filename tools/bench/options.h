// stepmap-bench's command line: the shared options (tools/common/command_line.h) and its own.
#pragma once

#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "command_line.h"

namespace stepmap::bench {

// What every row is measured with.
struct Settings {
    int frames = 20, warmup = 3, dijkstraRuns = 3;
    cli::ImageSize size{{800, 600}, false}; // given: it overrides a --scene file's image size
    bool deform = false;
    std::string density = "none";
    cli::MethodChoice method;
    bool rgbTogether = false;
    cli::DrawChoices draw;
    int devices = 2; // --devices: renderers taking the full frames in turn (1: none)
    bool devicesGiven =
        false; // --devices was given: a device or renderer that cannot be made is an error, else a warning
    // --exposure and --tonemap: the look of a displayed image. The bench writes no image, so it
    // changes nothing measured; it is taken so that a command line means the same in each program.
    cli::ExposureChoice exposure;
    cli::TonemapChoice tonemap;
};

struct Command {
    Settings set;
    std::vector<std::string> modelNames, sceneFiles;
    std::vector<int> resolutions = {16, 32, 64}; // 0: "auto"
    bool resGiven = false;
    ResolutionRequest autoRequest; // what an "auto" entry asks for
    std::string jsonPath, csvPath;
    cli::DeviceChoice device;
};

// Defines stepmap-bench's options on `line`, bound to `command`.
void addOptions(cli::CommandLine& line, Command& command);

// The checks of options against each other once all are read (a usage error's message), and the
// resolutions --budget-ms alone implies.
Status finishCommand(Command& command);

} // namespace stepmap::bench
