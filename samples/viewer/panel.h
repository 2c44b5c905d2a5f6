// The Dear ImGui panel: model, resolution, material, motion, method, debug views, timings.
#pragma once

#include <string>

#include "controls.h"
#include "session.h"

namespace stepmap::viewer {

struct PanelInfo {
    double fps = 0.0;
    double frameMs = 0.0;
    const char* presentMode = "";
    const char* device = "";
    std::string error; // the last change that failed, shown until the next one
};

// The panel's horizontal span in the window, in pixels (right <= left: hidden or collapsed to its title).
struct PanelSpan {
    float left = 0.0f;
    float right = 0.0f;
};

// Build the panel for this frame (between ImGui::NewFrame and ImGui::Render). Edits go into `state`;
// the next Session::sync applies them. With the panel hidden only a one-line hint is drawn. Returns
// where the panel is, for framingShift.
PanelSpan drawPanel(ViewerState& state, Session& session, const PanelInfo& info);

} // namespace stepmap::viewer
