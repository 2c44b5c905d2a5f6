// Passes declared against the frame's resource table (passes/frame_resources.h). Each pass unit
// has an add<Pass>Pass(PassGraph&, ...) that declares, next to the code that records it, what the
// pass reads and writes and the steps of its dispatches, all by Res; its record code gets a
// RecordContext that hands out only what the current step (or the pass) declared, and begins each
// step, which places the barriers the graph derived before it. The renderer registers a pass with
// one line (Renderer::Impl::buildGraph).
#pragma once

#include <functional>
#include <initializer_list>
#include <string>
#include <vector>

#include "gpu/graph_vulkan.h"
#include "graph/framegraph.h"
#include "passes/frame_resources.h"

namespace stepmap::passes {

using graph::Usage;

inline graph::ResourceId graphId(Res r) { return graph::ResourceId{uint32_t(r)}; }

// What a pass's record code gets: the device, the command buffer, the frame's scalars, and the
// resources its declaration names. Asking for one the current step (or the pass, without steps)
// does not declare is a bug: the frame fails with a message naming the pass, the step and the
// resource (graph::PassContext::use); the handle still comes back, so the recording stays valid
// until the renderer drops it.
class RecordContext {
  public:
    RecordContext(graph::PassContext& pass, const gpu::Context& ctx, const FrameResources& resources)
        : pass_(pass), ctx_(ctx), resources_(resources) {}
    const gpu::Context& ctx() const { return ctx_; }
    VkCommandBuffer cmd() const { return pass_.userAs<VkCommandBuffer>(); }
    const FrameInfo& info() const { return resources_.info; }
    // Begins `step` (from PassDeclaration::step), after the barriers it needs.
    void step(graph::StepId step) { pass_.step(step); }
    const gpu::Buffer& buffer(Res r);
    VkBufferView texels(Res r); // the buffer's texel view (frame_resources.h's texel column)
    const gpu::Image& image(Res r);

  private:
    graph::PassContext& pass_;
    const gpu::Context& ctx_;
    const FrameResources& resources_;
};

// A step's accesses, by Res (graph::StepBuilder).
class StepDeclaration {
  public:
    explicit StepDeclaration(graph::StepBuilder step) : step_(step) {}
    StepDeclaration& read(Res r, Usage usage);
    StepDeclaration& read(std::initializer_list<Res> resources, Usage usage);
    StepDeclaration& write(Res r, Usage usage);
    StepDeclaration& write(std::initializer_list<Res> resources, Usage usage);
    operator graph::StepId() const { return step_.id(); }

  private:
    graph::StepBuilder step_;
};

// A pass's declaration, by Res (graph::PassBuilder).
class PassDeclaration {
  public:
    explicit PassDeclaration(graph::PassBuilder pass) : pass_(pass) {}
    PassDeclaration& read(Res r, Usage usage);
    PassDeclaration& read(std::initializer_list<Res> resources, Usage usage);
    PassDeclaration& write(Res r, Usage usage);
    PassDeclaration& write(std::initializer_list<Res> resources, Usage usage);
    PassDeclaration& alwaysRun();
    StepDeclaration step(std::string name) { return StepDeclaration(pass_.step(std::move(name))); }
    graph::PassId id() const { return pass_.id(); }
    operator graph::PassId() const { return pass_.id(); }

  private:
    graph::PassBuilder pass_;
};

// The frame graph with the frame's resources registered in it (registerFrameResources).
class PassGraph {
  public:
    using RecordFn = std::function<void(RecordContext&)>;
    PassGraph(graph::FrameGraph& graph, const gpu::Context& ctx, const FrameResources& resources)
        : graph_(graph), ctx_(ctx), resources_(resources) {}
    // Adds a pass whose callback records through a RecordContext.
    PassDeclaration addPass(std::string name, RecordFn record);
    const FrameInfo& info() const { return resources_.info; }

  private:
    graph::FrameGraph& graph_;
    const gpu::Context& ctx_;
    const FrameResources& resources_;
};

// Adds every row of the resource table to `graph`, in Res order (so graphId(r) is its handle), with
// what the host does with each buffer: an upload or host writes import it, host reads mark it read
// after the frame. `cpuPath`: the CPU reference path, which uploads vertexRadiance and
// drawRadiance itself. Returns the Vulkan objects for gpu::VulkanExecutor, indexed by handle.
std::vector<gpu::GraphResource> registerFrameResources(graph::FrameGraph& graph, const FrameResources& resources,
                                                       bool cpuPath);

} // namespace stepmap::passes
