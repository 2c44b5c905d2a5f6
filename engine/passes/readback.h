// readback (transfer, every frame): the colour image into the host-visible readback buffer, which
// Renderer::readImage reads after the frame's fence. The graph makes the copy visible to the host
// (readback is marked read by the host, frame_resources.h), with the frame's other results.
// Reads: colour. Writes: readback.
#pragma once

#include "passes/pass_graph.h"

namespace stepmap::passes {

// Declares the pass (always run) and records the copy.
graph::PassId addReadbackPass(PassGraph& graph);

} // namespace stepmap::passes
