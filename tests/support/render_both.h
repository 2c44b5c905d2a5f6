// Shared helpers for the GPU-vs-CPU tests of whole frames: one scene rendered by the GPU passes and
// by the CPU reference path (RenderOptions::cpuReference), and questions about which passes ran.
#pragma once

#include <memory>
#include <string>

#include "core/error.h"
#include "gpu/context.h"
#include "render/renderer.h"
#include "scene/scene.h"

namespace stepmap::test {

// The two renderers of one scene, each after one frame.
struct RenderedBoth {
    std::unique_ptr<Renderer> gpu; // the GPU passes, with the options given to renderBoth
    std::unique_ptr<Renderer> cpu; // the CPU reference path: the same options with cpuReference set
};

// Creates a GPU renderer of `scene` with `gpuOptions` and a CPU-reference renderer with the same
// options and cpuReference set (the options only the GPU passes read change nothing there; the lit
// mesh is the same for both), and renders one frame with each (GPU first). An error says which of the four steps failed.
// In a test: `auto both = test::renderBoth(ctx(), scene); ASSERT_TRUE(both) << both.error().message;`
inline Expected<RenderedBoth> renderBoth(gpu::Context& ctx, const Scene& scene, const RenderOptions& gpuOptions = {}) {
    auto gpu = Renderer::create(ctx, scene, gpuOptions);
    if (!gpu) return makeError("GPU renderer: " + gpu.error().message);
    RenderOptions cpuOptions = gpuOptions;
    cpuOptions.cpuReference = true;
    auto cpu = Renderer::create(ctx, scene, cpuOptions);
    if (!cpu) return makeError("CPU reference renderer: " + cpu.error().message);
    if (Status s = (*gpu)->renderFrame(); !s) return makeError("GPU frame: " + s.error().message);
    if (Status s = (*cpu)->renderFrame(); !s) return makeError("CPU reference frame: " + s.error().message);
    return RenderedBoth{std::move(*gpu), std::move(*cpu)};
}

// Whether the last frame ran the pass `name` (false when the frame graph has no such pass).
inline bool passRan(const FrameStats& stats, const std::string& name) {
    for (const PassTiming& p : stats.passes)
        if (p.name == name && p.ran) return true;
    return false;
}

// Whether the frame graph has a pass `name` at all (run or not in the last frame).
inline bool hasPass(const FrameStats& stats, const std::string& name) {
    for (const PassTiming& p : stats.passes)
        if (p.name == name) return true;
    return false;
}

} // namespace stepmap::test
