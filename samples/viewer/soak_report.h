// --soak-report: one JSON line a frame of what is alive, for tools/soak/soak.py.
#pragma once

#include <cstdio>

#include "controls.h"
#include "gpu/live_objects.h"
#include "session.h"

namespace stepmap::viewer {

// The window's side of a windowed frame: its swapchain's size and present mode, and how many times
// the window was minimised so far, and what the driver holds for Dear ImGui's objects.
struct WindowSample {
    unsigned width = 0, height = 0;
    const char* presentMode = "";
    int minimised = 0;
    // What the driver holds for Dear ImGui's own Vulkan objects (gpu::countingHostCallbacks).
    gpu::HostAllocations imgui;
};

// One line: the frame, its times (bringing the session in line, rendering), the scene as the
// settings have it, the validation messages and allocations so far, the live objects and memory
// (gpu::usageJson) and, for a windowed frame, `window`.
void writeSoakSample(std::FILE* report, int frame, double syncMs, double frameMs, const ViewerState& state,
                     Session& session, const WindowSample* window = nullptr);

} // namespace stepmap::viewer
