// Debug views drawn over the image with ImGui draw lists, from the grid the renderer read back:
// voxel centres as points or boxes, a slice of the step map w, the surface voxels.
#pragma once

#include "controls.h"
#include "frame_record.h"
#include "session.h"

struct ImDrawList;

namespace stepmap::viewer {

// Draw state.settings.debugView (nothing for DebugView::None or without a grid) into `list`, for the
// renderer's image shown at `view` in the window.
void drawDebugOverlay(ImDrawList* list, const Session& session, const ViewerState& state,
                      const ViewRect& view);

} // namespace stepmap::viewer
