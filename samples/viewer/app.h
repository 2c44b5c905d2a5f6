// The two ways to run the viewer. Both drive a Session from a ViewerState.
#pragma once

#include <vector>

#include "controls.h"
#include "models.h"
#include "options.h"

namespace stepmap::viewer {

// Render options.frames frames offscreen and write options.outDir/frame_0000.png ...; no window
// system is touched. Returns the exit status.
int runHeadless(const Options& options, ViewerState& state, std::vector<ModelEntry> models,
                const std::vector<ScriptAction>& script);

// Open the window and run until it is closed (or options.frames, or a screenshot). Returns the exit
// status; no display is one error line.
int runWindowed(const Options& options, ViewerState& state, std::vector<ModelEntry> models,
                const std::vector<ScriptAction>& script);

} // namespace stepmap::viewer
