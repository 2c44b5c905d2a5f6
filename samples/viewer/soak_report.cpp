#include "soak_report.h"

#include "gpu/allocation.h"
#include "gpu/live_objects.h"

namespace stepmap::viewer {

namespace {

const char* propagationName(PropagationMethod m) {
    switch (m) {
    case PropagationMethod::Softmin: return "softmin";
    case PropagationMethod::Multi: return "multi";
    case PropagationMethod::Fluence: return "fluence";
    default: return "exact";
    }
}

} // namespace

void writeSoakSample(std::FILE* report, int frame, double syncMs, double frameMs, const ViewerState& state,
                     Session& session, const WindowSample* window) {
    const Settings& s = state.settings;
    std::fprintf(report,
                 "{\"frame\": %d, \"sync_ms\": %.3f, \"frame_ms\": %.3f, \"model\": \"%s\", \"n\": %d, "
                 "\"propagation\": \"%s\", \"calibration\": \"%s\", \"density\": \"%s\", \"lights\": %zu, "
                 "\"deform\": \"%s\", \"rgb\": %s, \"validation\": %u, \"allocations\": %llu, ",
                 frame, syncMs, frameMs, session.models()[size_t(s.model)].name.c_str(), s.resolution,
                 propagationName(s.propagation), calibrationName(s.calibration),
                 densityKindName(s.density.kind),
                 s.lights.size(), deformKindName(s.motion.deform.kind), s.rgb ? "true" : "false",
                 gpu::validationMessageCount(), static_cast<unsigned long long>(gpu::allocationCount()));
    if (window)
        std::fprintf(report,
                     "\"window\": {\"width\": %u, \"height\": %u, \"present_mode\": \"%s\", "
                     "\"minimised\": %d, \"imgui_driver_allocations\": %lld, \"imgui_driver_bytes\": %lld}, ",
                     window->width, window->height, window->presentMode, window->minimised,
                     static_cast<long long>(window->imgui.count), static_cast<long long>(window->imgui.bytes));
    std::fprintf(report, "\"usage\": %s}\n",
                 gpu::usageJson(gpu::liveObjects(), gpu::memoryBudget(session.rendererContext()),
                                gpu::processUsage())
                     .c_str());
    std::fflush(report);
}

} // namespace stepmap::viewer
