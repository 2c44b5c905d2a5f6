#include "graph/framegraph.h"

#include <algorithm>
#include <functional>
#include <iterator>
#include <queue>
#include <string>

namespace stepmap::graph {

namespace {

struct UsageTraits {
    const char* name;
    bool reads, writes;
    bool onBuffer, onImage, onParameter;
};

// Indexed by Usage. Which stage, access mask and layout each one means is the backend's table.
// clang-format off
constexpr UsageTraits kUsageTraits[] = {
    // name               reads  writes buffer image  parameter
    {"Undefined",         false, false, false, false, false},
    {"StorageRead",       true,  false, true,  true,  false},
    {"StorageWrite",      false, true,  true,  true,  false},
    {"StorageReadWrite",  true,  true,  true,  true,  false},
    {"UniformRead",       true,  false, true,  false, false},
    {"IndirectRead",      true,  false, true,  false, false},
    {"VertexInput",       true,  false, true,  false, false},
    {"IndexInput",        true,  false, true,  false, false},
    {"ColorAttachment",   true,  true,  false, true,  false},
    {"DepthAttachment",   true,  true,  false, true,  false},
    {"TransferSrc",       true,  false, true,  true,  false},
    {"TransferDst",       false, true,  true,  true,  false},
    {"HostRead",          true,  false, true,  false, false},
    {"HostWrite",         false, true,  true,  false, false},
    {"Present",           true,  false, false, true,  false},
    {"ParameterRead",     true,  false, false, false, true},
};
// clang-format on
static_assert(std::size(kUsageTraits) == size_t(Usage::ParameterRead) + 1, "one row per Usage");

const UsageTraits& traits(Usage usage) {
    const size_t index = size_t(usage);
    return index < std::size(kUsageTraits) ? kUsageTraits[index] : kUsageTraits[0];
}

bool usageFits(Usage usage, ResourceKind kind) {
    const UsageTraits& t = traits(usage);
    switch (kind) {
    case ResourceKind::Buffer:
        return t.onBuffer;
    case ResourceKind::Image:
        return t.onImage;
    case ResourceKind::Parameter:
        return t.onParameter;
    }
    return false;
}

std::string quoted(std::string_view name) {
    return "'" + std::string(name) + "'";
}

Status failWith(const std::vector<std::string>& problems) {
    std::string message = "frame graph: " + problems.front();
    for (size_t i = 1; i < problems.size(); ++i)
        message += "\nframe graph: " + problems[i];
    return makeError(std::move(message));
}

bool contains(const std::vector<Usage>& usages, Usage usage) {
    return std::find(usages.begin(), usages.end(), usage) != usages.end();
}

} // namespace

bool usageReads(Usage usage) {
    return traits(usage).reads;
}
bool usageWrites(Usage usage) {
    return traits(usage).writes;
}
const char* usageName(Usage usage) {
    return traits(usage).name;
}

const char* resourceKindName(ResourceKind kind) {
    switch (kind) {
    case ResourceKind::Buffer:
        return "buffer";
    case ResourceKind::Image:
        return "image";
    case ResourceKind::Parameter:
        return "parameter";
    }
    return "unknown";
}

PassBuilder& PassBuilder::read(ResourceId resource, Usage usage) {
    graph_->declare(id_, resource, usage, /*viaWrite=*/false);
    return *this;
}

PassBuilder& PassBuilder::write(ResourceId resource, Usage usage) {
    graph_->declare(id_, resource, usage, /*viaWrite=*/true);
    return *this;
}

PassBuilder& PassBuilder::alwaysRun(bool enabled) {
    graph_->passes_[id_.index].alwaysRun = enabled;
    graph_->compiled_ = false;
    return *this;
}

StepBuilder PassBuilder::step(std::string name) {
    std::vector<FrameGraph::Step>& steps = graph_->passes_[id_.index].steps;
    for (const FrameGraph::Step& existing : steps)
        if (existing.name == name)
            graph_->declarationProblems_.push_back("pass " + quoted(graph_->passes_[id_.index].name) +
                                                   " has two steps named " + quoted(name));
    steps.push_back(FrameGraph::Step{std::move(name), {}});
    graph_->compiled_ = false;
    return StepBuilder(*graph_, id_, StepId{uint32_t(steps.size() - 1)});
}

StepBuilder& StepBuilder::read(ResourceId resource, Usage usage) {
    graph_->declareStep(pass_, id_, resource, usage, /*viaWrite=*/false);
    return *this;
}

StepBuilder& StepBuilder::write(ResourceId resource, Usage usage) {
    graph_->declareStep(pass_, id_, resource, usage, /*viaWrite=*/true);
    return *this;
}

void PassContext::step(StepId step) {
    FrameGraph::Pass& p = graph_->passes_[pass.id.index];
    if (step.index >= p.steps.size()) {
        graph_->recordProblems_.push_back("pass " + quoted(p.name) + " begins step #" + std::to_string(step.index) +
                                          ", which it does not declare");
        return;
    }
    current_ = step;
    std::vector<Barrier> barriers = std::move(pendingInputs_);
    pendingInputs_.clear();
    graph_->stepBarriers(p.steps[step.index], barriers);
    if (!barriers.empty()) executor_->barrier(barriers);
}

bool PassContext::use(ResourceId resource) {
    const FrameGraph::Pass& p = graph_->passes_[pass.id.index];
    auto name = [&] { return quoted(graph_->resourceName(resource)); }; // for the messages only
    auto declares = [&](const std::vector<Access>& accesses) {
        return std::any_of(accesses.begin(), accesses.end(), [&](const Access& a) { return a.resource == resource; });
    };
    if (p.steps.empty()) {
        if (declares(p.accesses)) return true;
        graph_->recordProblems_.push_back("pass " + quoted(p.name) + " uses " + name() +
                                          ", which it does not declare; add read() or write() to its declaration");
        return false;
    }
    for (size_t k = 0; k < p.accesses.size(); ++k)
        if (p.accesses[k].resource == resource && p.inputOfEveryStep[k]) return true;
    if (current_.index >= p.steps.size()) {
        graph_->recordProblems_.push_back("pass " + quoted(p.name) + " uses " + name() +
                                          " before its first step; begin a step first");
        return false;
    }
    const FrameGraph::Step& s = p.steps[current_.index];
    if (declares(s.accesses)) return true;
    graph_->recordProblems_.push_back("pass " + quoted(p.name) + " uses " + name() + " in step " + quoted(s.name) +
                                      ", which the step does not declare");
    return false;
}

ResourceId FrameGraph::addResource(std::string name, ResourceKind kind) {
    for (const Resource& r : resources_)
        if (r.name == name) declarationProblems_.push_back("two resources are named " + quoted(name));
    Resource resource;
    resource.name = std::move(name);
    resource.kind = kind;
    resources_.push_back(std::move(resource));
    return ResourceId{uint32_t(resources_.size() - 1)};
}

ResourceId FrameGraph::addBuffer(std::string name) {
    return addResource(std::move(name), ResourceKind::Buffer);
}
ResourceId FrameGraph::addImage(std::string name) {
    return addResource(std::move(name), ResourceKind::Image);
}
ResourceId FrameGraph::addParameter(std::string name) {
    return addResource(std::move(name), ResourceKind::Parameter);
}

void FrameGraph::markOutput(ResourceId resource) {
    compiled_ = false;
    if (!validResource(resource)) {
        declarationProblems_.push_back("markOutput: unknown resource #" + std::to_string(resource.index));
    } else if (resources_[resource.index].kind == ResourceKind::Parameter) {
        declarationProblems_.push_back("markOutput: " + quoted(resources_[resource.index].name) +
                                       " is a parameter; only buffers and images are produced by passes");
    } else {
        resources_[resource.index].output = true;
    }
}

void FrameGraph::AccessState::setHostAccess(Usage usage) {
    if (usageWrites(usage)) {
        lastWrite = usage;
        readsSinceWrite.clear();
    } else if (usage != Usage::Undefined) {
        readsSinceWrite = {usage};
    }
    last = usage;
}

void FrameGraph::markImported(ResourceId resource, Usage hostUsage) {
    compiled_ = false;
    if (!validResource(resource)) {
        declarationProblems_.push_back("markImported: unknown resource #" + std::to_string(resource.index));
        return;
    }
    Resource& r = resources_[resource.index];
    if (r.kind == ResourceKind::Parameter) {
        declarationProblems_.push_back("markImported: " + quoted(r.name) +
                                       " is a parameter, which needs no import");
        return;
    }
    r.imported = true;
    r.hostUsage = hostUsage;
    if (r.state.last == Usage::Undefined) r.state.setHostAccess(hostUsage);
}

Status FrameGraph::touch(ResourceId resource) {
    if (!validResource(resource))
        return makeError("frame graph: touch: unknown resource #" + std::to_string(resource.index));
    Resource& r = resources_[resource.index];
    ++r.version;
    if (r.imported && r.hostUsage != Usage::Undefined) r.state.setHostAccess(r.hostUsage);
    return {};
}

void FrameGraph::markHostRead(ResourceId resource) {
    compiled_ = false;
    if (!validResource(resource)) {
        declarationProblems_.push_back("markHostRead: unknown resource #" + std::to_string(resource.index));
    } else if (const Resource& r = resources_[resource.index]; r.kind != ResourceKind::Buffer) {
        declarationProblems_.push_back("markHostRead: " + quoted(r.name) + " is " +
                                       (r.kind == ResourceKind::Image ? "an image" : "a parameter") +
                                       "; the host reads buffers only");
    } else {
        resources_[resource.index].hostRead = true;
    }
}

PassBuilder FrameGraph::addPass(std::string name, RecordFn record) {
    for (const Pass& p : passes_)
        if (p.name == name) declarationProblems_.push_back("two passes are named " + quoted(name));
    Pass pass;
    pass.name = std::move(name);
    pass.record = std::move(record);
    passes_.push_back(std::move(pass));
    compiled_ = false;
    return PassBuilder(*this, PassId{uint32_t(passes_.size() - 1)});
}

// The checks every declaration shares; the problem, or "" if the usage fits.
std::string FrameGraph::checkUsage(const Resource& r, Usage usage, bool viaWrite, const std::string& call) const {
    if (&traits(usage) == &kUsageTraits[0]) // Undefined, or not a Usage at all
        return "declares " + quoted(r.name) + " with no usage (Undefined)";
    if (r.kind == ResourceKind::Parameter && viaWrite)
        return "writes parameter " + quoted(r.name) + "; parameters change only through touch()";
    if (viaWrite && !usageWrites(usage))
        return "declares " + call + " of " + quoted(r.name) + ", but " + usageName(usage) + " does not write; use read()";
    if (!viaWrite && usageWrites(usage))
        return "declares " + call + " of " + quoted(r.name) + ", but " + usageName(usage) + " writes; use write()";
    if (!usageFits(usage, r.kind))
        return "uses " + quoted(r.name) + " as " + usageName(usage) + ", which does not apply to " +
               resourceKindName(r.kind) + "s";
    return {};
}

void FrameGraph::declare(PassId passId, ResourceId resource, Usage usage, bool viaWrite) {
    compiled_ = false;
    Pass& pass = passes_[passId.index];
    const std::string call = std::string(viaWrite ? "write(" : "read(") + usageName(usage) + ")";
    auto problem = [&](const std::string& what) {
        declarationProblems_.push_back("pass " + quoted(pass.name) + " " + what);
    };
    if (!validResource(resource))
        return problem("declares unknown resource #" + std::to_string(resource.index));
    const Resource& r = resources_[resource.index];
    if (std::string bad = checkUsage(r, usage, viaWrite, call); !bad.empty()) return problem(bad);
    for (const Access& existing : pass.accesses) {
        if (existing.resource != resource) continue;
        if (existing.usage == usage) return; // a harmless repeat
        return problem("declares " + quoted(r.name) + " twice with different usages (" +
                       usageName(existing.usage) + ", then " + usageName(usage) +
                       "); declare it once with the usage covering both, e.g. StorageReadWrite");
    }
    pass.accesses.push_back(Access{resource, usage});
}

void FrameGraph::declareStep(PassId passId, StepId stepId, ResourceId resource, Usage usage, bool viaWrite) {
    compiled_ = false;
    Pass& pass = passes_[passId.index];
    Step& step = pass.steps[stepId.index];
    const std::string call = std::string(viaWrite ? "write(" : "read(") + usageName(usage) + ")";
    auto problem = [&](const std::string& what) {
        declarationProblems_.push_back("pass " + quoted(pass.name) + " step " + quoted(step.name) + " " + what);
    };
    if (!validResource(resource))
        return problem("declares unknown resource #" + std::to_string(resource.index));
    const Resource& r = resources_[resource.index];
    if (std::string bad = checkUsage(r, usage, viaWrite, call); !bad.empty()) return problem(bad);
    if (r.kind == ResourceKind::Parameter)
        return problem("declares parameter " + quoted(r.name) + "; parameters need no barriers: the pass reads them");
    for (const Access& existing : step.accesses) {
        if (existing.resource != resource) continue;
        if (existing.usage == usage) return; // a harmless repeat
        if (viaWrite && usageWrites(existing.usage))
            return problem("writes " + quoted(r.name) + " twice with different usages (" + usageName(existing.usage) +
                           ", then " + usageName(usage) + "); a step writes a resource one way");
        if (r.kind == ResourceKind::Image)
            return problem("uses image " + quoted(r.name) + " with two usages (" + usageName(existing.usage) + ", then " +
                           usageName(usage) + "); an image has one layout in a step");
    }
    step.accesses.push_back(Access{resource, usage});
}

// A step names only resources its pass declares, and writes only what the pass writes; what the
// pass writes, some step names.
void FrameGraph::checkSteps(const Pass& pass, std::vector<std::string>& problems) const {
    if (!pass.steps.empty())
        for (const Access& a : pass.accesses) {
            bool named = false;
            for (const Step& step : pass.steps)
                for (const Access& b : step.accesses)
                    named |= b.resource == a.resource;
            if (!named && usageWrites(a.usage))
                problems.push_back("pass " + quoted(pass.name) + " writes " + quoted(resources_[a.resource.index].name) +
                                   ", but none of its steps does; name it in the steps that access it");
        }
    for (const Step& step : pass.steps) {
        for (const Access& a : step.accesses) {
            const Usage declared = usageIn(pass, a.resource);
            const std::string where = "pass " + quoted(pass.name) + " step " + quoted(step.name) + " ";
            const std::string name = quoted(resources_[a.resource.index].name);
            if (declared == Usage::Undefined)
                problems.push_back(where + "uses " + name + ", which the pass does not declare");
            else if (usageWrites(a.usage) && !usageWrites(declared))
                problems.push_back(where + "writes " + name + ", which the pass declares as read only (" +
                                   usageName(declared) + ")");
        }
    }
}

Usage FrameGraph::usageIn(const Pass& pass, ResourceId resource) const {
    for (const Access& a : pass.accesses)
        if (a.resource == resource) return a.usage;
    return Usage::Undefined;
}

// A writer of r precedes every other pass that reads r, except between two passes that both read
// and write r (accumulating into it): their order must come from some other dependency.
void FrameGraph::buildEdges() {
    successors_.assign(passes_.size(), {});
    for (uint32_t w = 0; w < passes_.size(); ++w) {
        for (const Access& written : passes_[w].accesses) {
            if (!usageWrites(written.usage)) continue;
            for (uint32_t q = 0; q < passes_.size(); ++q) {
                const Usage readUsage = usageIn(passes_[q], written.resource);
                if (q == w || !usageReads(readUsage)) continue;
                if (usageReads(written.usage) && usageWrites(readUsage)) continue;
                std::vector<Edge>& out = successors_[w];
                if (std::none_of(out.begin(), out.end(), [&](const Edge& e) { return e.to == q; }))
                    out.push_back(Edge{q, written.resource});
            }
        }
    }
}

// Every pass left with a nonzero in-degree after Kahn's sort has a predecessor also left, so walking
// predecessors from any of them must come back to a pass already seen: that loop is a cycle.
std::string FrameGraph::describeCycle(const std::vector<uint32_t>& inDegree) const {
    auto leftPredecessor = [&](uint32_t pass) {
        for (uint32_t p = 0; p < passes_.size(); ++p)
            if (inDegree[p] > 0)
                for (const Edge& e : successors_[p])
                    if (e.to == pass) return p;
        return kInvalidIndex;
    };
    uint32_t start = 0;
    while (inDegree[start] == 0)
        ++start;
    std::vector<uint32_t> walk{start};
    for (;;) {
        const uint32_t pred = leftPredecessor(walk.back());
        assert(pred != kInvalidIndex);
        auto seen = std::find(walk.begin(), walk.end(), pred);
        if (seen != walk.end()) {
            walk.erase(walk.begin(), seen);
            break;
        }
        walk.push_back(pred);
    }
    std::reverse(walk.begin(), walk.end()); // walk[i] -> walk[i+1] -> ... -> walk[0]
    std::string text = "cycle between passes:";
    for (size_t i = 0; i < walk.size(); ++i) {
        const uint32_t from = walk[i], to = walk[(i + 1) % walk.size()];
        for (const Edge& e : successors_[from])
            if (e.to == to)
                text += std::string(i ? ";" : "") + " " + quoted(passes_[from].name) + " writes " +
                        quoted(resources_[e.via.index].name) + " which " + quoted(passes_[to].name) +
                        " reads";
    }
    return text;
}

Status FrameGraph::compile() {
    compiled_ = false;
    order_.clear();
    culled_.clear();
    std::vector<std::string> problems = declarationProblems_;
    if (!problems.empty()) return failWith(problems);
    for (const Pass& pass : passes_)
        checkSteps(pass, problems);
    if (!problems.empty()) return failWith(problems);

    std::vector<std::vector<uint32_t>> writers(resources_.size());
    for (uint32_t p = 0; p < passes_.size(); ++p)
        for (const Access& a : passes_[p].accesses)
            if (usageWrites(a.usage)) writers[a.resource.index].push_back(p);
    for (const Pass& pass : passes_) {
        for (const Access& a : pass.accesses) {
            const Resource& r = resources_[a.resource.index];
            if (usageReads(a.usage) && r.kind != ResourceKind::Parameter && !r.imported &&
                writers[a.resource.index].empty())
                problems.push_back("pass " + quoted(pass.name) + " reads " + quoted(r.name) + " (" +
                                   usageName(a.usage) + "), but no pass writes it; add a writer, or call " +
                                   "markImported() if the host fills it");
        }
    }
    for (uint32_t i = 0; i < resources_.size(); ++i)
        if (resources_[i].output && !resources_[i].imported && writers[i].empty())
            problems.push_back("output " + quoted(resources_[i].name) + " is written by no pass");
    if (!problems.empty()) return failWith(problems);

    // Kahn's sort, always taking the ready pass declared first.
    buildEdges();
    std::vector<uint32_t> inDegree(passes_.size(), 0);
    for (const auto& edges : successors_)
        for (const Edge& e : edges)
            ++inDegree[e.to];
    std::priority_queue<uint32_t, std::vector<uint32_t>, std::greater<>> ready;
    for (uint32_t p = 0; p < passes_.size(); ++p)
        if (inDegree[p] == 0) ready.push(p);
    std::vector<uint32_t> sorted;
    while (!ready.empty()) {
        const uint32_t p = ready.top();
        ready.pop();
        sorted.push_back(p);
        for (const Edge& e : successors_[p])
            if (--inDegree[e.to] == 0) ready.push(e.to);
    }
    if (sorted.size() < passes_.size()) return failWith({describeCycle(inDegree)});

    // reachable[a][b]: b depends on a, directly or transitively (visiting in sorted order reversed).
    std::vector<std::vector<char>> reachable(passes_.size(), std::vector<char>(passes_.size(), 0));
    for (auto it = sorted.rbegin(); it != sorted.rend(); ++it)
        for (const Edge& e : successors_[*it]) {
            reachable[*it][e.to] = 1;
            for (uint32_t b = 0; b < passes_.size(); ++b)
                reachable[*it][b] |= reachable[e.to][b];
        }
    for (uint32_t r = 0; r < resources_.size(); ++r)
        for (size_t i = 0; i < writers[r].size(); ++i)
            for (size_t j = i + 1; j < writers[r].size(); ++j) {
                const uint32_t a = writers[r][i], b = writers[r][j];
                if (!reachable[a][b] && !reachable[b][a])
                    problems.push_back("passes " + quoted(passes_[a].name) + " and " +
                                       quoted(passes_[b].name) + " both write " + quoted(resources_[r].name) +
                                       " and no dependency orders them; make one read what the other " +
                                       "writes, or merge them");
            }
    if (!problems.empty()) return failWith(problems);

    // Culling: keep alwaysRun passes, writers of outputs, and everything they depend on.
    std::vector<char> needed(passes_.size(), 0);
    for (uint32_t p = 0; p < passes_.size(); ++p) {
        needed[p] = passes_[p].alwaysRun;
        for (const Access& a : passes_[p].accesses)
            if (usageWrites(a.usage) && resources_[a.resource.index].output) needed[p] = 1;
    }
    for (uint32_t a = 0; a < passes_.size(); ++a)
        for (uint32_t b = 0; b < passes_.size(); ++b)
            if (needed[b] && reachable[a][b]) needed[a] = 1;
    for (uint32_t p : sorted)
        if (needed[p]) order_.push_back(PassId{p});
    for (uint32_t p = 0; p < passes_.size(); ++p)
        if (!needed[p]) culled_.push_back(passes_[p].name);

    for (Pass& pass : passes_) {
        pass.seenVersions.resize(pass.accesses.size(), 0);
        pass.inputOfEveryStep.assign(pass.accesses.size(), pass.steps.empty() ? 1 : 0);
        for (size_t k = 0; k < pass.accesses.size() && !pass.steps.empty(); ++k) {
            bool named = false;
            for (const Step& step : pass.steps)
                for (const Access& b : step.accesses)
                    named |= b.resource == pass.accesses[k].resource;
            pass.inputOfEveryStep[k] = !named;
        }
    }
    compiled_ = true;
    invalidated_ = true;
    return {};
}

void FrameGraph::invalidateAll() {
    invalidated_ = true;
}

Status FrameGraph::forceRun(PassId pass) {
    if (!validPass(pass))
        return makeError("frame graph: forceRun: unknown pass #" + std::to_string(pass.index));
    passes_[pass.index].forced = true;
    return {};
}

// Decides the frame's passes (positions in order_) before running any. Besides the passes dirty on
// their own, a pass runs if an earlier running pass writes what it reads, or if a later running pass
// reads the content it wrote and that content will not be there: another pass overwrote it since, or
// an earlier running pass will (the "clear" before an "accumulate" that re-runs). Iterated to a fixed
// point; graphs are small.
std::vector<char> FrameGraph::passesToRun() const {
    const size_t n = order_.size();
    auto at = [&](size_t position) -> const Pass& { return passes_[order_[position].index]; };
    std::vector<char> runs(n, 0);
    for (size_t i = 0; i < n; ++i) {
        const Pass& pass = at(i);
        bool inputChanged = false;
        for (size_t k = 0; k < pass.accesses.size(); ++k)
            if (usageReads(pass.accesses[k].usage) &&
                resources_[pass.accesses[k].resource.index].version != pass.seenVersions[k])
                inputChanged = true;
        runs[i] = invalidated_ || pass.alwaysRun || pass.forced || !pass.hasRun || inputChanged;
    }
    auto writes = [&](size_t position, ResourceId resource) {
        return usageWrites(usageIn(at(position), resource));
    };
    auto lastWriterBefore = [&](size_t position, ResourceId resource) {
        for (size_t k = position; k-- > 0;)
            if (writes(k, resource)) return k;
        return n;
    };
    // Whether, with pass i skipped, `resource` still holds what pass i wrote when pass i's turn ends.
    auto contentKept = [&](size_t i, ResourceId resource) {
        if (resources_[resource.index].lastWriter != order_[i]) return false;
        for (size_t k = 0; k < i; ++k)
            if (runs[k] && writes(k, resource)) return false;
        return true;
    };
    for (bool changed = true; changed;) {
        changed = false;
        for (size_t i = 0; i < n; ++i) {
            if (runs[i]) continue;
            for (const Access& a : at(i).accesses) {
                for (size_t j = 0; j < n && !runs[i]; ++j) {
                    if (!runs[j]) continue;
                    const Usage other = usageIn(at(j), a.resource);
                    const bool readsFreshOutput = j < i && usageReads(a.usage) && usageWrites(other);
                    const bool outputNeededAgain = j > i && usageWrites(a.usage) && usageReads(other) &&
                                                   lastWriterBefore(j, a.resource) == i &&
                                                   !contentKept(i, a.resource);
                    if (readsFreshOutput || outputNeededAgain) runs[i] = changed = true;
                }
            }
        }
    }
    return runs;
}

// Compares a pass's (or a step's) accesses of one resource with the resource's last ones. Writes
// wait for every read since the last write (or for that write); a buffer read waits for the last
// write unless a read with the same usage already did; an image read needs a barrier whenever the
// usage (so the layout) changes. The host's reads (markHostRead) come after the fence, before the
// next submit, so no GPU access waits for them. A step may name a buffer with several reads and a
// write: each waits as if it came first.
void FrameGraph::appendBarriers(ResourceId resource, std::span<const Usage> usages, std::vector<Barrier>& barriers) {
    Resource& r = resources_[resource.index];
    if (r.kind == ResourceKind::Parameter || usages.empty()) return;
    AccessState& s = r.state;
    const bool image = r.kind == ResourceKind::Image;
    std::vector<Usage> gpuReads;
    for (Usage read : s.readsSinceWrite)
        if (read != Usage::HostRead) gpuReads.push_back(read);
    auto wait = [&](Usage before, Usage after) {
        barriers.push_back(Barrier{resource, r.name, r.kind, before, after});
    };
    Usage written = Usage::Undefined;
    for (Usage usage : usages) {
        if (usageWrites(usage)) {
            written = usage;
            if (!gpuReads.empty())
                for (Usage before : gpuReads)
                    wait(before, usage);
            else if (image)
                wait(s.last, usage); // an image's first use: from Undefined
            else if (s.lastWrite != Usage::Undefined)
                wait(s.lastWrite, usage);
        } else if (image) {
            if (usage != s.last) wait(s.last, usage);
        } else if (!contains(s.readsSinceWrite, usage) && s.lastWrite != Usage::Undefined) {
            wait(s.lastWrite, usage);
        }
    }
    if (written != Usage::Undefined) {
        s.lastWrite = written;
        s.readsSinceWrite.clear();
        s.last = written;
        return;
    }
    for (Usage usage : usages) {
        if (image)
            s.readsSinceWrite = {usage};
        else if (!contains(s.readsSinceWrite, usage))
            s.readsSinceWrite.push_back(usage);
        s.last = usage;
    }
}

void FrameGraph::stepBarriers(const Step& step, std::vector<Barrier>& barriers) {
    std::vector<ResourceId> seen;
    for (const Access& a : step.accesses) {
        if (std::find(seen.begin(), seen.end(), a.resource) != seen.end()) continue;
        seen.push_back(a.resource);
        std::vector<Usage> usages;
        for (const Access& b : step.accesses)
            if (b.resource == a.resource) usages.push_back(b.usage);
        appendBarriers(a.resource, usages, barriers);
    }
}

void FrameGraph::hostReadBarriers(std::vector<Barrier>& barriers) {
    const Usage hostRead[] = {Usage::HostRead};
    for (uint32_t i = 0; i < resources_.size(); ++i)
        if (resources_[i].hostRead) appendBarriers(ResourceId{i}, hostRead, barriers);
}

Status FrameGraph::execute(Executor& executor) {
    if (!compiled_)
        return makeError("frame graph: execute: the graph changed since the last successful compile(); "
                         "call compile() first");
    const std::vector<char> runs = passesToRun();
    FrameReport report;
    void* user = executor.userData();
    std::vector<Barrier> barriers;
    for (size_t i = 0; i < order_.size(); ++i) {
        Pass& pass = passes_[order_[i].index];
        if (!runs[i]) {
            report.skipped.push_back(pass.name);
            continue;
        }
        barriers.clear();
        // A pass with steps: the inputs no step names, whose barriers come with the first step.
        for (size_t k = 0; k < pass.accesses.size(); ++k)
            if (pass.inputOfEveryStep[k])
                appendBarriers(pass.accesses[k].resource, std::span<const Usage>(&pass.accesses[k].usage, 1), barriers);
        const PassInfo info{order_[i], pass.name, pass.accesses};
        PassContext context(info, user, *this, executor);
        if (!pass.steps.empty()) context.pendingInputs_ = std::move(barriers);
        else if (!barriers.empty()) executor.barrier(barriers);
        executor.beginPass(info);
        if (pass.record) pass.record(context);
        // No step began: the inputs' barriers still order what comes after the pass.
        if (!context.pendingInputs_.empty()) executor.barrier(context.pendingInputs_);
        executor.endPass(info);

        for (const Access& a : pass.accesses)
            if (usageWrites(a.usage)) {
                ++resources_[a.resource.index].version;
                resources_[a.resource.index].lastWriter = order_[i];
            }
        // After the bump, so a pass's own writes do not make it dirty.
        for (size_t k = 0; k < pass.accesses.size(); ++k)
            pass.seenVersions[k] = resources_[pass.accesses[k].resource.index].version;
        pass.hasRun = true;
        report.ran.push_back(pass.name);
    }
    barriers.clear();
    hostReadBarriers(barriers);
    if (!barriers.empty()) executor.barrier(barriers);
    for (Pass& pass : passes_)
        pass.forced = false;
    invalidated_ = false;
    report.culled = culled_;
    lastReport_ = std::move(report);
    if (!recordProblems_.empty()) {
        Status failed = failWith(recordProblems_);
        recordProblems_.clear();
        return failed;
    }
    return {};
}

bool FrameGraph::rewrittenBefore(PassId pass, ResourceId resource) const {
    if (!compiled_ || !validPass(pass) || !validResource(resource)) return false;
    const std::vector<char> runs = passesToRun();
    for (size_t i = 0; i < order_.size() && order_[i] != pass; ++i)
        if (runs[i] && usageWrites(usageIn(passes_[order_[i].index], resource))) return true;
    return false;
}

std::string_view FrameGraph::resourceName(ResourceId resource) const {
    return validResource(resource) ? std::string_view(resources_[resource.index].name) : std::string_view();
}

std::string_view FrameGraph::passName(PassId pass) const {
    return validPass(pass) ? std::string_view(passes_[pass.index].name) : std::string_view();
}

uint64_t FrameGraph::resourceVersion(ResourceId resource) const {
    return validResource(resource) ? resources_[resource.index].version : 0;
}

} // namespace stepmap::graph
