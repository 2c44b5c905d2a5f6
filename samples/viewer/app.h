// The two ways to run the viewer. Both drive a Session from a ViewerState.
#pragma once

#include <vector>

#include "gpu/context.h"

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

// `devices` Vulkan contexts for the frames (--devices N, or "devices N" live), each a device of its
// own (on lavapipe, its own threads), without a surface. An error names the count asked for
// ("--devices N", or "devices N" for a live change) and the device that could not be made, except
// for the one device of a plain run; none is left behind.
Expected<std::vector<gpu::Context*>> createRenderContexts(const Options& options, int devices);

// Whether any of `contexts` lost its device (gpu::deviceLost).
bool anyDeviceLost(const std::vector<gpu::Context*>& contexts);

// How many times in a row both runs recreate a lost device before they give up.
constexpr int kMaxDeviceRecoveries = 3;

} // namespace stepmap::viewer
