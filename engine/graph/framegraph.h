// A compact frame graph. Passes declare which resources they read and write and with which usage,
// and a pass of several dependent commands declares its steps; compile() orders the passes by their
// data dependencies, culls the ones no output needs and reports misuse as readable errors;
// execute() derives every barrier from the declared usages (between passes, between the steps of a
// pass, and before the host reads a result), hands each pass only the resources it declared, and
// skips the passes whose inputs did not change since they last ran. No Vulkan types: the backend
// maps a Usage to stage, access and layout in one table and implements Executor. After
// skaarj1989/FrameGraph and Granite's render graph; without Vulkan types it is unit-tested on the
// CPU with a mock executor (tests/graph_test.cpp).
#pragma once

#include "core/error.h"

#include <cassert>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace stepmap::graph {

inline constexpr uint32_t kInvalidIndex = UINT32_MAX;

// Handles are indices into the graph that made them; a default-constructed one is invalid.
struct ResourceId {
    uint32_t index = kInvalidIndex;
    bool operator==(const ResourceId&) const = default;
};
struct PassId {
    uint32_t index = kInvalidIndex;
    bool operator==(const PassId&) const = default;
};
// A step of a pass: its index among the pass's steps, in declaration order.
struct StepId {
    uint32_t index = kInvalidIndex;
    bool operator==(const StepId&) const = default;
};

// Parameters are host-side inputs (light, material, time, mesh): no GPU usage and no barriers, but
// touching one re-runs the passes that read it.
enum class ResourceKind : uint8_t { Buffer, Image, Parameter };

enum class Usage : uint8_t {
    Undefined, // never declared; only Barrier::before uses it: "nothing accessed this resource yet"
    StorageRead,
    StorageWrite,
    StorageReadWrite,
    UniformRead,
    IndirectRead,
    VertexInput,
    IndexInput,
    ColorAttachment, // reads and writes: blending and load ops see the previous content
    DepthAttachment, // reads and writes: the depth test sees the previous content
    TransferSrc,
    TransferDst,
    HostRead,
    HostWrite,
    Present,
    ParameterRead, // the only usage of a Parameter
};

// Whether an access with this usage reads / writes the resource's content. StorageReadWrite and the
// attachments do both; Undefined does neither.
bool usageReads(Usage usage);
bool usageWrites(Usage usage);
// The enumerator's name ("StorageRead"); stable, for logs, debug labels and error messages.
const char* usageName(Usage usage);
const char* resourceKindName(ResourceKind kind);

struct Access {
    ResourceId resource;
    Usage usage = Usage::Undefined;
};

// One dependency the backend must insert: accesses with `before` finish (and their writes become
// visible) before accesses with `after` start; for images also the layout change before -> after.
struct Barrier {
    ResourceId resource;
    std::string resourceName;
    ResourceKind kind = ResourceKind::Buffer; // Buffer or Image, never Parameter
    Usage before = Usage::Undefined;
    Usage after = Usage::Undefined;
};

struct PassInfo {
    PassId id;
    std::string_view name;
    std::span<const Access> accesses; // one per resource, as declared
};

class Executor;
class FrameGraph;

// What a pass's record callback receives: the pass, `user` (Executor::userData(), e.g. the
// backend's command buffer; the graph never looks at it), the pass's steps and the check that it
// uses only what it declared. Valid during the callback only.
class PassContext {
  public:
    const PassInfo& pass;
    void* user = nullptr;
    template <class T> T& userAs() const {
        assert(user != nullptr);
        return *static_cast<T*>(user);
    }
    // Begins `step` (one of this pass's, from PassBuilder::step): the executor receives, in one
    // barrier() call, the barriers its accesses need against the pass's earlier steps and earlier
    // passes (none if nothing conflicts). A step may begin again (a loop of rounds).
    void step(StepId step);
    // Whether the pass declared `resource` (a pass with steps: whether the current step did, or it
    // is an input no step names). If not, the access is a bug: execute() fails, naming the pass, the
    // step and the resource. Backends call it wherever they hand a resource to the record code.
    bool use(ResourceId resource);

  private:
    friend class FrameGraph;
    PassContext(const PassInfo& info, void* userData, FrameGraph& graph, Executor& executor)
        : pass(info), user(userData), graph_(&graph), executor_(&executor) {}
    FrameGraph* graph_;
    Executor* executor_;
    StepId current_;
    std::vector<Barrier> pendingInputs_; // the inputs' barriers, which come with the first step
};

// The backend side of execute(): for each pass that runs, barrier() (only if it needs any, all of
// its barriers in one call; for a pass with steps, none here but one per step inside the pass, the
// first with the barriers of the inputs no step names), then beginPass(), the pass's record
// callback (during which a step's barriers come), endPass(); after the last pass, barrier() once
// more with what the host reads (markHostRead) if it needs it.
class Executor {
  public:
    virtual ~Executor() = default;
    virtual void barrier(const std::vector<Barrier>& barriers) = 0;
    virtual void beginPass(const PassInfo& pass) = 0;
    virtual void endPass(const PassInfo& pass) = 0;
    virtual void* userData() { return nullptr; }
};

// What the last execute() did, by pass name: `ran` in execution order, `skipped` (inputs unchanged)
// in execution order, `culled` (no output needs them) in declaration order.
struct FrameReport {
    std::vector<std::string> ran;
    std::vector<std::string> skipped;
    std::vector<std::string> culled;
};

using RecordFn = std::function<void(PassContext&)>;

// Declares a step's accesses; returned by PassBuilder::step. Each must be of a resource the pass
// declares, and a step writes only what the pass writes (a step may read what the pass only
// writes: its own earlier output). A step may name a resource with several reading usages (an
// indirect dispatch reading its arguments and its list) and at most one writing usage.
class StepBuilder {
  public:
    StepBuilder& read(ResourceId resource, Usage usage);
    StepBuilder& write(ResourceId resource, Usage usage);
    StepId id() const { return id_; }
    operator StepId() const { return id_; }

  private:
    friend class PassBuilder;
    StepBuilder(FrameGraph& graph, PassId pass, StepId id) : graph_(&graph), pass_(pass), id_(id) {}
    FrameGraph* graph_;
    PassId pass_;
    StepId id_;
};

// Declares a pass's accesses; returned by FrameGraph::addPass and valid while the graph lives and
// is not moved. Mistakes (unknown id, wrong usage, conflicting duplicate) are reported by compile().
class PassBuilder {
  public:
    // The pass reads `resource`; `usage` must not write (use write() for StorageReadWrite).
    PassBuilder& read(ResourceId resource, Usage usage);
    // The pass writes `resource` (and reads it too if the usage reads, like StorageReadWrite).
    PassBuilder& write(ResourceId resource, Usage usage);
    // The pass runs every frame and is never culled (presentation, readback).
    PassBuilder& alwaysRun(bool enabled = true);
    // Declares a step of the pass: commands with no dependency between them (one dispatch, or
    // several independent ones, or the fills and copies that start a pass) and the accesses they
    // make. Each PassContext::step() gets the barriers its step needs, so those between a pass's own
    // dispatches come from the graph too. A resource the pass only reads may be left out of its
    // steps: it is then an input of every step, with its barriers before the first step; everything
    // the pass writes must be named by the steps that access it. The pass's own declaration (read,
    // write) still decides order, culling and skipping.
    StepBuilder step(std::string name);
    PassId id() const { return id_; }
    operator PassId() const { return id_; }

  private:
    friend class FrameGraph;
    PassBuilder(FrameGraph& graph, PassId id) : graph_(&graph), id_(id) {}
    FrameGraph* graph_;
    PassId id_;
};

class FrameGraph {
  public:
    // Resources persist across frames and compiles; names appear in errors and barriers and must
    // be unique.
    ResourceId addBuffer(std::string name);
    ResourceId addImage(std::string name);
    ResourceId addParameter(std::string name);

    // The frame must produce this resource: its writers, and transitively everything they read,
    // are never culled.
    void markOutput(ResourceId resource);
    // The host fills this buffer or image (vertex data, uploaded textures), so reading it without a
    // writer pass is fine. `hostUsage` is how the host last accessed it (TransferDst after a staging
    // copy): the first pass to use it gets a barrier from that usage.
    void markImported(ResourceId resource, Usage hostUsage = Usage::Undefined);
    // The host changed the content of a parameter or imported resource: bumps its version so every
    // pass reading it (and everything downstream) runs next frame. For an imported resource whose
    // hostUsage is not Undefined, the last access becomes hostUsage again.
    Status touch(ResourceId resource);
    // The host reads this buffer after the frame (a mapped control block, counters, the image's
    // readback): execute() ends with the barriers that make the passes' last writes visible to it.
    void markHostRead(ResourceId resource);

    // Adds a pass; `record` (may be empty) is called between Executor::beginPass and endPass.
    // Declaration order breaks ties between independent passes. Pass names must be unique.
    PassBuilder addPass(std::string name, RecordFn record);

    // Validates the declarations and computes the execution order: writers before readers, ties in
    // declaration order, passes that reach no output and are not alwaysRun culled. Errors name the
    // passes and resources involved: unknown ids, usages that do not fit the resource or call,
    // conflicting duplicate declarations, reads nothing writes, cycles, and writers of one resource
    // that no dependency orders. Every pass runs in the next frame. Access state (last usage of
    // each resource) and versions survive recompiles.
    Status compile();

    // Runs one frame on `executor` (see Executor). A pass runs if it is alwaysRun or forced, never
    // ran, the graph was (re)compiled or invalidated, a resource it reads changed since it last ran,
    // or a later running pass needs its output and another pass overwrote it since. Otherwise it is
    // skipped: no barrier, no callback, its outputs keep their content and last access. Barriers
    // compare each access with the resource's last one (from this or an earlier frame). Fails if
    // the graph changed since the last successful compile().
    Status execute(Executor& executor);

    // Every compiled pass runs in the next frame (after a device reset, a resize, a shader reload).
    void invalidateAll();
    // `pass` (and whatever reads its outputs) runs in the next frame, once.
    Status forceRun(PassId pass);

    const FrameReport& lastReport() const { return lastReport_; }
    // Passes that execute() visits, in order; culled passes are not in it. Empty until compiled.
    std::span<const PassId> executionOrder() const { return order_; }
    std::string_view resourceName(ResourceId resource) const;
    std::string_view passName(PassId pass) const;
    // Increments each time a pass writes the resource or the host touches it.
    uint64_t resourceVersion(ResourceId resource) const;
    // Whether `pass` has recorded at least once since the graph was made.
    bool hasRun(PassId pass) const { return validPass(pass) && passes_[pass.index].hasRun; }
    // Whether, in the next execute() as things stand (what changed, what is forced), a pass that runs
    // before `pass` writes `resource`. For the host's choices before a frame: a forced continuation
    // of an iterative pass starts afresh when its input is written again.
    bool rewrittenBefore(PassId pass, ResourceId resource) const;

  private:
    friend class PassBuilder;
    friend class StepBuilder;
    friend class PassContext;

    // What barriers need to know about past accesses of a buffer or image.
    struct AccessState {
        Usage lastWrite = Usage::Undefined;
        std::vector<Usage> readsSinceWrite; // distinct usages; for images at most one (the layout)
        Usage last = Usage::Undefined;
        void setHostAccess(Usage usage); // as if the host had just accessed it with `usage`
    };
    struct Resource {
        std::string name;
        ResourceKind kind = ResourceKind::Buffer;
        bool output = false;
        bool imported = false;
        bool hostRead = false;
        Usage hostUsage = Usage::Undefined;
        uint64_t version = 0;
        PassId lastWriter; // invalid until a pass writes it
        AccessState state;
    };
    struct Step {
        std::string name;
        std::vector<Access> accesses; // a resource may appear with several reading usages
    };
    struct Pass {
        std::string name;
        RecordFn record;
        std::vector<Access> accesses;
        std::vector<Step> steps;
        std::vector<char> inputOfEveryStep; // per access: barriers before the pass (no steps, or a read no step names)
        bool alwaysRun = false;
        bool forced = false;
        bool hasRun = false;
        std::vector<uint64_t> seenVersions; // per access: the resource's version after this pass last ran
    };
    struct Edge {
        uint32_t to;
        ResourceId via;
    };

    ResourceId addResource(std::string name, ResourceKind kind);
    void declare(PassId pass, ResourceId resource, Usage usage, bool viaWrite);
    void declareStep(PassId pass, StepId step, ResourceId resource, Usage usage, bool viaWrite);
    std::string checkUsage(const Resource& r, Usage usage, bool viaWrite, const std::string& call) const;
    void checkSteps(const Pass& pass, std::vector<std::string>& problems) const;
    bool validResource(ResourceId resource) const { return resource.index < resources_.size(); }
    bool validPass(PassId pass) const { return pass.index < passes_.size(); }
    Usage usageIn(const Pass& pass, ResourceId resource) const;
    void buildEdges();
    std::string describeCycle(const std::vector<uint32_t>& inDegree) const;
    std::vector<char> passesToRun() const;
    void appendBarriers(ResourceId resource, std::span<const Usage> usages, std::vector<Barrier>& barriers);
    void stepBarriers(const Step& step, std::vector<Barrier>& barriers);
    void hostReadBarriers(std::vector<Barrier>& barriers);

    std::vector<Resource> resources_;
    std::vector<Pass> passes_;
    std::vector<std::string> declarationProblems_; // found while declaring, reported by compile()
    std::vector<std::string> recordProblems_;      // found while recording, reported by execute()
    std::vector<std::vector<Edge>> successors_;    // per pass: passes reading what it writes
    std::vector<PassId> order_;
    std::vector<std::string> culled_;
    bool compiled_ = false;
    bool invalidated_ = true;
    FrameReport lastReport_;
};

} // namespace stepmap::graph
