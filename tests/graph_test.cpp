// The frame graph core on the CPU: ordering, culling, skipping, barrier derivation and misuse errors,
// observed through a mock executor that records every call.
#include "graph/framegraph.h"

#include <gtest/gtest.h>

#include "passes/pass_graph.h"

#include <map>
#include <string>
#include <vector>

namespace stepmap::graph {
namespace {

std::string describe(const Barrier& b) {
    return b.resourceName + ":" + usageName(b.before) + "->" + usageName(b.after);
}

// Records the call sequence as text ("barrier x:StorageWrite->StorageRead", "begin a", "record a",
// "end a") and, per pass of the last frame, the barriers emitted right before it; barriers inside a
// pass (its steps') and after the last pass (the host's reads) are in `calls` only.
class RecordingExecutor : public Executor {
  public:
    std::vector<std::string> calls;
    std::vector<std::string> passOrder;
    std::map<std::string, std::vector<Barrier>> barriersBefore;
    int userToken = 42;

    void barrier(const std::vector<Barrier>& barriers) override {
        EXPECT_FALSE(barriers.empty()) << "barrier() must not be called with nothing to do";
        std::string line = "barrier";
        for (const Barrier& b : barriers)
            line += " " + describe(b);
        calls.push_back(line);
        if (inPass_) return;
        EXPECT_TRUE(pending_.empty()) << "a pass's barriers must come in one barrier() call";
        pending_ = barriers;
    }
    void beginPass(const PassInfo& pass) override {
        const std::string name(pass.name);
        calls.push_back("begin " + name);
        passOrder.push_back(name);
        barriersBefore[name] = pending_;
        pending_.clear();
        inPass_ = true;
    }
    void endPass(const PassInfo& pass) override {
        calls.push_back("end " + std::string(pass.name));
        inPass_ = false;
    }
    void* userData() override { return &userToken; }

    // Forget the previous frame.
    void reset() {
        calls.clear();
        passOrder.clear();
        barriersBefore.clear();
        pending_.clear();
    }
    std::vector<std::string> barriersOf(const std::string& pass) const {
        std::vector<std::string> out;
        auto it = barriersBefore.find(pass);
        if (it != barriersBefore.end())
            for (const Barrier& b : it->second)
                out.push_back(describe(b));
        return out;
    }

  private:
    std::vector<Barrier> pending_;
    bool inPass_ = false;
};

using Names = std::vector<std::string>;

void expectContains(const std::string& text, const std::string& part) {
    EXPECT_NE(text.find(part), std::string::npos) << "expected \"" << part << "\" in:\n" << text;
}

// Compiles, expecting failure, and returns the message.
std::string compileError(FrameGraph& graph) {
    Status status = graph.compile();
    EXPECT_FALSE(status.ok()) << "compile() should have failed";
    return status.ok() ? std::string() : status.error().message;
}

void runFrame(FrameGraph& graph, RecordingExecutor& executor) {
    executor.reset();
    Status status = graph.execute(executor);
    ASSERT_TRUE(status.ok()) << status.error().message;
}

TEST(GraphUsage, ReadsWritesAndNames) {
    EXPECT_TRUE(usageReads(Usage::StorageRead));
    EXPECT_FALSE(usageWrites(Usage::StorageRead));
    EXPECT_FALSE(usageReads(Usage::StorageWrite));
    EXPECT_TRUE(usageWrites(Usage::StorageWrite));
    EXPECT_TRUE(usageReads(Usage::StorageReadWrite));
    EXPECT_TRUE(usageWrites(Usage::StorageReadWrite));
    EXPECT_TRUE(usageWrites(Usage::ColorAttachment));
    EXPECT_TRUE(usageWrites(Usage::TransferDst));
    EXPECT_FALSE(usageWrites(Usage::Present));
    EXPECT_TRUE(usageReads(Usage::ParameterRead));
    EXPECT_FALSE(usageReads(Usage::Undefined));
    EXPECT_FALSE(usageWrites(Usage::Undefined));
    EXPECT_STREQ(usageName(Usage::StorageReadWrite), "StorageReadWrite");
    EXPECT_STREQ(usageName(Usage::VertexInput), "VertexInput");
    EXPECT_STREQ(usageName(Usage::ParameterRead), "ParameterRead");
    EXPECT_STREQ(usageName(Usage::Undefined), "Undefined");
}

TEST(GraphOrder, PassesDeclaredOutOfOrderAreSorted) {
    FrameGraph graph;
    ResourceId a = graph.addBuffer("a"), b = graph.addBuffer("b"), image = graph.addImage("image");
    graph.markOutput(image);
    graph.addPass("composite", {}).read(b, Usage::StorageRead).write(image, Usage::StorageWrite);
    graph.addPass("middle", {}).read(a, Usage::StorageRead).write(b, Usage::StorageWrite);
    graph.addPass("first", {}).write(a, Usage::StorageWrite);
    ASSERT_TRUE(graph.compile().ok());
    RecordingExecutor executor;
    runFrame(graph, executor);
    EXPECT_EQ(executor.passOrder, (Names{"first", "middle", "composite"}));
    EXPECT_EQ(graph.lastReport().ran, (Names{"first", "middle", "composite"}));
    ASSERT_EQ(graph.executionOrder().size(), 3u);
    EXPECT_EQ(graph.passName(graph.executionOrder()[0]), "first");
}

TEST(GraphOrder, IndependentPassesKeepDeclarationOrder) {
    FrameGraph graph;
    ResourceId x = graph.addBuffer("x"), y = graph.addBuffer("y");
    graph.markOutput(x);
    graph.markOutput(y);
    graph.addPass("writeY", {}).write(y, Usage::StorageWrite);
    graph.addPass("writeX", {}).write(x, Usage::StorageWrite);
    ASSERT_TRUE(graph.compile().ok());
    RecordingExecutor executor;
    runFrame(graph, executor);
    EXPECT_EQ(executor.passOrder, (Names{"writeY", "writeX"}));
}

TEST(GraphOrder, RecordRunsBetweenBeginAndEndWithUserData) {
    FrameGraph graph;
    ResourceId out = graph.addBuffer("out");
    graph.markOutput(out);
    RecordingExecutor executor;
    int seenToken = 0;
    graph
        .addPass("fill",
                 [&](PassContext& context) {
                     executor.calls.push_back("record " + std::string(context.pass.name));
                     seenToken = context.userAs<int>();
                     EXPECT_EQ(context.pass.accesses.size(), 1u);
                 })
        .write(out, Usage::TransferDst);
    ASSERT_TRUE(graph.compile().ok());
    runFrame(graph, executor);
    EXPECT_EQ(executor.calls, (Names{"begin fill", "record fill", "end fill"}));
    EXPECT_EQ(seenToken, 42);
}

TEST(GraphCull, PassWhoseOutputNobodyUsesDoesNotRun) {
    FrameGraph graph;
    ResourceId used = graph.addBuffer("used"), debug = graph.addBuffer("debug"),
               debugView = graph.addBuffer("debugView"), image = graph.addImage("image");
    graph.markOutput(image);
    graph.addPass("produce", {}).write(used, Usage::StorageWrite);
    graph.addPass("debugDump", {}).write(debug, Usage::StorageWrite);
    graph.addPass("debugVisualize", {}).read(debug, Usage::StorageRead).write(debugView, Usage::StorageWrite);
    graph.addPass("shade", {}).read(used, Usage::StorageRead).write(image, Usage::StorageWrite);
    ASSERT_TRUE(graph.compile().ok());
    RecordingExecutor executor;
    runFrame(graph, executor);
    EXPECT_EQ(executor.passOrder, (Names{"produce", "shade"}));
    EXPECT_EQ(graph.lastReport().culled, (Names{"debugDump", "debugVisualize"}));
    EXPECT_EQ(graph.executionOrder().size(), 2u);
}

TEST(GraphCull, AlwaysRunPassIsKeptAndRunsEveryFrame) {
    FrameGraph graph;
    ResourceId image = graph.addImage("swapchain");
    graph.addPass("draw", {}).write(image, Usage::ColorAttachment);
    graph.addPass("present", {}).read(image, Usage::Present).alwaysRun();
    ASSERT_TRUE(graph.compile().ok());
    RecordingExecutor executor;
    runFrame(graph, executor);
    EXPECT_EQ(executor.passOrder, (Names{"draw", "present"})); // draw feeds an alwaysRun pass
    runFrame(graph, executor);
    EXPECT_EQ(executor.passOrder, (Names{"present"}));
    EXPECT_EQ(graph.lastReport().skipped, (Names{"draw"}));
}

// voxelize <- mesh; injectLight <- light, voxels; propagate; composite <- camera; present (alwaysRun).
struct StaticMeshScene {
    FrameGraph graph;
    ResourceId mesh = graph.addParameter("mesh");
    ResourceId light = graph.addParameter("light");
    ResourceId camera = graph.addParameter("camera");
    ResourceId voxels = graph.addBuffer("voxels");
    ResourceId radiance = graph.addImage("radiance");
    ResourceId propagated = graph.addImage("propagated");
    ResourceId frame = graph.addImage("frame");
    ResourceId unused = graph.addBuffer("unused");
    StaticMeshScene() {
        graph.markOutput(frame);
        graph.addPass("present", {}).read(frame, Usage::TransferSrc).alwaysRun();
        graph.addPass("composite", {})
            .read(propagated, Usage::StorageRead)
            .read(camera, Usage::ParameterRead)
            .write(frame, Usage::StorageWrite);
        graph.addPass("voxelize", {}).read(mesh, Usage::ParameterRead).write(voxels, Usage::StorageWrite);
        graph.addPass("injectLight", {})
            .read(light, Usage::ParameterRead)
            .read(voxels, Usage::StorageRead)
            .write(radiance, Usage::StorageWrite);
        graph.addPass("propagate", {})
            .read(radiance, Usage::StorageRead)
            .write(propagated, Usage::StorageWrite);
        graph.addPass("statistics", {}).read(voxels, Usage::StorageRead).write(unused, Usage::StorageWrite);
    }
};

TEST(GraphSkip, SecondFrameWithNothingTouchedRunsOnlyAlwaysRun) {
    StaticMeshScene scene;
    ASSERT_TRUE(scene.graph.compile().ok());
    RecordingExecutor executor;
    runFrame(scene.graph, executor);
    EXPECT_EQ(executor.passOrder, (Names{"voxelize", "injectLight", "propagate", "composite", "present"}));
    EXPECT_EQ(scene.graph.lastReport().culled, (Names{"statistics"}));
    runFrame(scene.graph, executor);
    EXPECT_EQ(executor.passOrder, (Names{"present"}));
    EXPECT_EQ(scene.graph.lastReport().ran, (Names{"present"}));
    EXPECT_EQ(scene.graph.lastReport().skipped, (Names{"voxelize", "injectLight", "propagate", "composite"}));
}

TEST(GraphSkip, TouchingLightRerunsItsReadersAndDownstreamButNotVoxelize) {
    StaticMeshScene scene;
    ASSERT_TRUE(scene.graph.compile().ok());
    RecordingExecutor executor;
    runFrame(scene.graph, executor);
    const uint64_t voxelsVersion = scene.graph.resourceVersion(scene.voxels);
    ASSERT_TRUE(scene.graph.touch(scene.light).ok());
    runFrame(scene.graph, executor);
    EXPECT_EQ(executor.passOrder, (Names{"injectLight", "propagate", "composite", "present"}));
    EXPECT_EQ(scene.graph.lastReport().skipped, (Names{"voxelize"}));
    EXPECT_EQ(scene.graph.resourceVersion(scene.voxels), voxelsVersion);

    ASSERT_TRUE(scene.graph.touch(scene.camera).ok());
    runFrame(scene.graph, executor);
    EXPECT_EQ(executor.passOrder, (Names{"composite", "present"}));

    ASSERT_TRUE(scene.graph.touch(scene.mesh).ok());
    runFrame(scene.graph, executor);
    EXPECT_EQ(executor.passOrder, (Names{"voxelize", "injectLight", "propagate", "composite", "present"}));
}

TEST(GraphSkip, InvalidateRecompileAndForceRun) {
    StaticMeshScene scene;
    ASSERT_TRUE(scene.graph.compile().ok());
    RecordingExecutor executor;
    runFrame(scene.graph, executor);

    scene.graph.invalidateAll();
    runFrame(scene.graph, executor);
    EXPECT_EQ(executor.passOrder.size(), 5u);

    ASSERT_TRUE(scene.graph.compile().ok());
    runFrame(scene.graph, executor);
    EXPECT_EQ(executor.passOrder.size(), 5u);

    PassId propagate = scene.graph.executionOrder()[2];
    ASSERT_EQ(scene.graph.passName(propagate), "propagate");
    ASSERT_TRUE(scene.graph.forceRun(propagate).ok());
    runFrame(scene.graph, executor);
    EXPECT_EQ(executor.passOrder, (Names{"propagate", "composite", "present"}));
    runFrame(scene.graph, executor); // forcing lasts one frame
    EXPECT_EQ(executor.passOrder, (Names{"present"}));
}

// A clear followed by an accumulation into the same buffer: when only the accumulation's input
// changes, the clear must run again too, or the accumulation would add onto last frame's result.
TEST(GraphSkip, OverwrittenOutputIsProducedAgainForAReaderThatReruns) {
    FrameGraph graph;
    ResourceId weight = graph.addParameter("weight");
    ResourceId sum = graph.addBuffer("sum"), result = graph.addBuffer("result");
    graph.markOutput(result);
    graph.addPass("clear", {}).write(sum, Usage::TransferDst);
    graph.addPass("accumulate", {}).read(weight, Usage::ParameterRead).write(sum, Usage::StorageReadWrite);
    graph.addPass("resolve", {}).read(sum, Usage::StorageRead).write(result, Usage::StorageWrite);
    ASSERT_TRUE(graph.compile().ok());
    RecordingExecutor executor;
    runFrame(graph, executor);
    EXPECT_EQ(executor.passOrder, (Names{"clear", "accumulate", "resolve"}));
    runFrame(graph, executor);
    EXPECT_TRUE(executor.passOrder.empty());
    ASSERT_TRUE(graph.touch(weight).ok());
    runFrame(graph, executor);
    EXPECT_EQ(executor.passOrder, (Names{"clear", "accumulate", "resolve"}));
}

TEST(GraphBarrier, WriteThenReadEmitsOneBarrierWithBothUsages) {
    FrameGraph graph;
    ResourceId data = graph.addBuffer("data"), out = graph.addBuffer("out");
    graph.markOutput(out);
    graph.addPass("produce", {}).write(data, Usage::StorageWrite);
    graph.addPass("consume", {}).read(data, Usage::StorageRead).write(out, Usage::StorageWrite);
    ASSERT_TRUE(graph.compile().ok());
    RecordingExecutor executor;
    runFrame(graph, executor);
    EXPECT_TRUE(executor.barriersOf("produce").empty()); // a buffer's first use waits on nothing
    ASSERT_EQ(executor.barriersBefore["consume"].size(), 1u);
    const Barrier& b = executor.barriersBefore["consume"][0];
    EXPECT_EQ(b.resource, data);
    EXPECT_EQ(b.resourceName, "data");
    EXPECT_EQ(b.kind, ResourceKind::Buffer);
    EXPECT_EQ(b.before, Usage::StorageWrite);
    EXPECT_EQ(b.after, Usage::StorageRead);
    EXPECT_EQ(executor.calls, (Names{"begin produce", "end produce", "barrier data:StorageWrite->StorageRead",
                                     "begin consume", "end consume"}));
}

TEST(GraphBarrier, ReadAfterReadOfSameUsageEmitsNone) {
    FrameGraph graph;
    ResourceId data = graph.addBuffer("data"), outA = graph.addBuffer("outA"), outB = graph.addBuffer("outB");
    graph.markOutput(outA);
    graph.markOutput(outB);
    graph.addPass("produce", {}).write(data, Usage::StorageWrite);
    graph.addPass("readA", {}).read(data, Usage::StorageRead).write(outA, Usage::StorageWrite);
    graph.addPass("readB", {}).read(data, Usage::StorageRead).write(outB, Usage::StorageWrite);
    graph.addPass("drawArgs", {})
        .read(data, Usage::IndirectRead)
        .read(outB, Usage::StorageRead)
        .write(outA, Usage::StorageReadWrite);
    ASSERT_TRUE(graph.compile().ok());
    RecordingExecutor executor;
    runFrame(graph, executor);
    EXPECT_EQ(executor.barriersOf("readA"), (Names{"data:StorageWrite->StorageRead"}));
    EXPECT_TRUE(executor.barriersOf("readB").empty());
    // A read with a new usage (another stage) still waits for the write; several in one call.
    EXPECT_EQ(executor.barriersOf("drawArgs"),
              (Names{"data:StorageWrite->IndirectRead", "outB:StorageWrite->StorageRead",
                     "outA:StorageWrite->StorageReadWrite"}));
}

TEST(GraphBarrier, ImageFirstUseTransitionsFromUndefinedAndLayoutChangesEmit) {
    FrameGraph graph;
    ResourceId image = graph.addImage("color"), copy = graph.addBuffer("copy");
    graph.markOutput(copy);
    graph.addPass("clear", {}).write(image, Usage::TransferDst);
    graph.addPass("draw", {}).write(image, Usage::ColorAttachment);
    graph.addPass("readback", {}).read(image, Usage::TransferSrc).write(copy, Usage::TransferDst);
    ASSERT_TRUE(graph.compile().ok());
    RecordingExecutor executor;
    runFrame(graph, executor);
    ASSERT_EQ(executor.barriersBefore["clear"].size(), 1u);
    EXPECT_EQ(executor.barriersBefore["clear"][0].kind, ResourceKind::Image);
    EXPECT_EQ(executor.barriersOf("clear"), (Names{"color:Undefined->TransferDst"}));
    EXPECT_EQ(executor.barriersOf("draw"), (Names{"color:TransferDst->ColorAttachment"})); // write -> write
    EXPECT_EQ(executor.barriersOf("readback"), (Names{"color:ColorAttachment->TransferSrc"}));
}

TEST(GraphBarrier, ImageReadsShareALayoutUntilTheUsageChanges) {
    FrameGraph graph;
    ResourceId image = graph.addImage("result"), viewA = graph.addBuffer("viewA"),
               viewB = graph.addBuffer("viewB"), copy = graph.addBuffer("copy");
    graph.markOutput(copy);
    graph.addPass("compute", {}).write(image, Usage::StorageWrite);
    graph.addPass("filter", {}).read(image, Usage::StorageRead).write(viewA, Usage::StorageWrite);
    graph.addPass("filterAgain", {})
        .read(image, Usage::StorageRead)
        .read(viewA, Usage::StorageRead)
        .write(viewB, Usage::StorageWrite);
    graph.addPass("download", {})
        .read(image, Usage::TransferSrc)
        .read(viewB, Usage::StorageRead)
        .write(copy, Usage::TransferDst);
    ASSERT_TRUE(graph.compile().ok());
    RecordingExecutor executor;
    runFrame(graph, executor);
    EXPECT_EQ(executor.passOrder, (Names{"compute", "filter", "filterAgain", "download"}));
    EXPECT_EQ(executor.barriersOf("compute"), (Names{"result:Undefined->StorageWrite"}));
    EXPECT_EQ(executor.barriersOf("filter"), (Names{"result:StorageWrite->StorageRead"}));
    EXPECT_EQ(executor.barriersOf("filterAgain"), (Names{"viewA:StorageWrite->StorageRead"}));
    EXPECT_EQ(executor.barriersOf("download"),
              (Names{"result:StorageRead->TransferSrc", "viewB:StorageWrite->StorageRead"}));
}

TEST(GraphBarrier, LastAccessCarriesOverFrames) {
    FrameGraph graph;
    ResourceId exposure = graph.addParameter("exposure"), scale = graph.addParameter("scale");
    ResourceId data = graph.addBuffer("data"), out = graph.addImage("out");
    graph.markOutput(out);
    graph.addPass("produce", {}).read(scale, Usage::ParameterRead).write(data, Usage::StorageWrite);
    graph.addPass("consume", {})
        .read(data, Usage::StorageRead)
        .read(exposure, Usage::ParameterRead)
        .write(out, Usage::StorageWrite);
    ASSERT_TRUE(graph.compile().ok());
    RecordingExecutor executor;
    runFrame(graph, executor);
    EXPECT_EQ(executor.barriersOf("consume"),
              (Names{"data:StorageWrite->StorageRead", "out:Undefined->StorageWrite"}));

    // Frame 2 skips the writer: the reader's previous access was the same read, so data needs no
    // barrier; out was last written by the reader itself in frame 1 (write after write).
    ASSERT_TRUE(graph.touch(exposure).ok());
    runFrame(graph, executor);
    EXPECT_EQ(executor.passOrder, (Names{"consume"}));
    EXPECT_EQ(executor.barriersOf("consume"), (Names{"out:StorageWrite->StorageWrite"}));

    // Frame 3 reruns the writer: it must wait for frame 2's read (write after read).
    ASSERT_TRUE(graph.touch(scale).ok());
    runFrame(graph, executor);
    EXPECT_EQ(executor.passOrder, (Names{"produce", "consume"}));
    EXPECT_EQ(executor.barriersOf("produce"), (Names{"data:StorageRead->StorageWrite"}));
    EXPECT_EQ(executor.barriersOf("consume"),
              (Names{"data:StorageWrite->StorageRead", "out:StorageWrite->StorageWrite"}));
}

TEST(GraphBarrier, WriteWaitsForEveryReadUsageSinceTheLastWrite) {
    FrameGraph graph;
    ResourceId seed = graph.addParameter("seed");
    ResourceId args = graph.addBuffer("args"), a = graph.addBuffer("a"), b = graph.addBuffer("b");
    graph.markOutput(a);
    graph.markOutput(b);
    graph.addPass("build", {}).read(seed, Usage::ParameterRead).write(args, Usage::StorageWrite);
    graph.addPass("useUniform", {}).read(args, Usage::UniformRead).write(a, Usage::StorageWrite);
    graph.addPass("useIndirect", {}).read(args, Usage::IndirectRead).write(b, Usage::StorageWrite);
    ASSERT_TRUE(graph.compile().ok());
    RecordingExecutor executor;
    runFrame(graph, executor);
    EXPECT_EQ(executor.barriersOf("useIndirect"), (Names{"args:StorageWrite->IndirectRead"}));
    ASSERT_TRUE(graph.touch(seed).ok());
    runFrame(graph, executor);
    EXPECT_EQ(executor.barriersOf("build"),
              (Names{"args:UniformRead->StorageWrite", "args:IndirectRead->StorageWrite"}));
}

TEST(GraphBarrier, ImportedBufferWaitsForTheHostUpload) {
    FrameGraph graph;
    ResourceId vertices = graph.addBuffer("vertices"), image = graph.addImage("image");
    graph.markImported(vertices, Usage::TransferDst);
    graph.markOutput(image);
    graph.addPass("draw", {}).read(vertices, Usage::VertexInput).write(image, Usage::ColorAttachment);
    ASSERT_TRUE(graph.compile().ok());
    RecordingExecutor executor;
    runFrame(graph, executor);
    EXPECT_EQ(executor.barriersOf("draw"),
              (Names{"vertices:TransferDst->VertexInput", "image:Undefined->ColorAttachment"}));
    runFrame(graph, executor);
    EXPECT_TRUE(executor.passOrder.empty());
    ASSERT_TRUE(graph.touch(vertices).ok()); // re-uploaded
    runFrame(graph, executor);
    EXPECT_EQ(executor.barriersOf("draw"),
              (Names{"vertices:TransferDst->VertexInput", "image:ColorAttachment->ColorAttachment"}));
}

// A pass of several dependent dispatches declares its steps; the graph places the barriers between
// them, and before the first from the earlier passes, when the record code begins each step.
TEST(GraphSteps, BarriersBetweenStepsComeFromTheirDeclarations) {
    FrameGraph graph;
    ResourceId input = graph.addBuffer("input"), sums = graph.addBuffer("sums"), out = graph.addBuffer("out");
    graph.markOutput(out);
    graph.addPass("produce", {}).write(input, Usage::StorageWrite);
    StepId clear, accumulate, finish;
    RecordingExecutor executor;
    auto pass = graph.addPass("reduce", [&](PassContext& context) {
        context.step(clear);
        executor.calls.push_back("fill sums");
        context.step(accumulate);
        executor.calls.push_back("accumulate");
        context.step(finish);
        executor.calls.push_back("finish");
    });
    pass.read(input, Usage::StorageRead).write(sums, Usage::StorageWrite).write(out, Usage::StorageWrite);
    clear = pass.step("clear").write(sums, Usage::TransferDst);
    accumulate = pass.step("accumulate").read(input, Usage::StorageRead).write(sums, Usage::StorageReadWrite);
    finish = pass.step("finish").read(sums, Usage::StorageRead).write(out, Usage::StorageWrite);
    ASSERT_TRUE(graph.compile().ok());
    runFrame(graph, executor);
    EXPECT_EQ(executor.calls, (Names{"begin produce", "end produce", "begin reduce", "fill sums",
                                     "barrier input:StorageWrite->StorageRead sums:TransferDst->StorageReadWrite",
                                     "accumulate", "barrier sums:StorageReadWrite->StorageRead", "finish",
                                     "end reduce"}));
    EXPECT_TRUE(executor.barriersOf("reduce").empty()) << "a pass with steps gets its barriers at each step";
}

// What a pass only reads may be left out of its steps: an input of every step, ready with the first
// step. What it writes must be named by its steps.
TEST(GraphSteps, AnInputNoStepNamesIsReadyAtTheFirstStep) {
    FrameGraph graph;
    ResourceId params = graph.addBuffer("params"), input = graph.addBuffer("input"), out = graph.addBuffer("out");
    graph.markImported(params);
    graph.markOutput(out);
    graph.addPass("produce", {}).write(input, Usage::StorageWrite);
    StepId clear, compute;
    std::vector<bool> results;
    auto pass = graph.addPass("consume", [&](PassContext& context) {
        context.step(clear);
        context.step(compute);
        results.push_back(context.use(params));
        results.push_back(context.use(input));
        results.push_back(context.use(out));
    });
    pass.read(params, Usage::UniformRead).read(input, Usage::StorageRead).write(out, Usage::StorageWrite);
    clear = pass.step("clear").write(out, Usage::TransferDst);
    compute = pass.step("compute").write(out, Usage::StorageWrite);
    ASSERT_TRUE(graph.compile().ok());
    RecordingExecutor executor;
    runFrame(graph, executor);
    EXPECT_EQ(results, (std::vector<bool>{true, true, true}));
    EXPECT_EQ(executor.calls, (Names{"begin produce", "end produce", "begin consume",
                                     "barrier input:StorageWrite->StorageRead", // with the first step
                                     "barrier out:TransferDst->StorageWrite", "end consume"}));

    FrameGraph wrong;
    ResourceId x = wrong.addBuffer("x"), y = wrong.addBuffer("y");
    wrong.markOutput(x);
    wrong.markOutput(y);
    auto p = wrong.addPass("p", {});
    p.write(x, Usage::StorageWrite).write(y, Usage::StorageWrite);
    p.step("only").write(x, Usage::StorageWrite);
    expectContains(compileError(wrong), "pass 'p' writes 'y', but none of its steps does");
}

// A step that begins again (a loop of rounds) waits for its own last round.
TEST(GraphSteps, ARepeatedStepWaitsForItsPreviousRound) {
    FrameGraph graph;
    ResourceId control = graph.addBuffer("control"), map = graph.addBuffer("map");
    graph.markOutput(map);
    StepId round;
    RecordingExecutor executor;
    auto pass = graph.addPass("propagate", [&](PassContext& context) {
        for (int k = 0; k < 3; ++k) context.step(round);
    });
    pass.write(control, Usage::StorageReadWrite).write(map, Usage::StorageReadWrite);
    // The round's indirect dispatch reads its arguments, which the round before wrote.
    round = pass.step("round")
                .read(control, Usage::IndirectRead)
                .write(control, Usage::StorageReadWrite)
                .write(map, Usage::StorageReadWrite);
    ASSERT_TRUE(graph.compile().ok());
    runFrame(graph, executor);
    const std::string between = "barrier control:StorageReadWrite->IndirectRead control:StorageReadWrite->StorageReadWrite "
                                "map:StorageReadWrite->StorageReadWrite";
    EXPECT_EQ(executor.calls, (Names{"begin propagate", between, between, "end propagate"}));
}

// The record code gets only what its pass declared: anything else fails the frame with a message
// that names the pass (and the step) and the resource.
TEST(GraphSteps, UsingAnUndeclaredResourceFailsTheFrame) {
    FrameGraph graph;
    ResourceId declared = graph.addBuffer("declared"), other = graph.addBuffer("other");
    graph.markOutput(declared);
    graph.markImported(other);
    bool declaredOk = false, otherOk = true, misbehave = true;
    graph
        .addPass("plain",
                 [&](PassContext& context) {
                     declaredOk = context.use(declared);
                     if (misbehave) otherOk = context.use(other);
                 })
        .write(declared, Usage::StorageWrite)
        .alwaysRun();
    ASSERT_TRUE(graph.compile().ok());
    RecordingExecutor executor;
    Status status = graph.execute(executor);
    EXPECT_TRUE(declaredOk);
    EXPECT_FALSE(otherOk);
    ASSERT_FALSE(status.ok());
    expectContains(status.error().message, "pass 'plain' uses 'other', which it does not declare");
    // The next frame, with nothing wrong, succeeds: the problem is not kept.
    misbehave = false;
    EXPECT_TRUE(graph.execute(executor).ok());
}

TEST(GraphSteps, AStepHandsOutOnlyWhatTheStepDeclares) {
    FrameGraph graph;
    ResourceId a = graph.addBuffer("a"), b = graph.addBuffer("b");
    graph.markOutput(b);
    StepId first, second;
    std::vector<bool> results;
    auto pass = graph.addPass("twoSteps", [&](PassContext& context) {
        results.push_back(context.use(a)); // before any step
        context.step(first);
        results.push_back(context.use(a));
        results.push_back(context.use(b)); // b belongs to the second step
        context.step(second);
        results.push_back(context.use(b));
    });
    pass.write(a, Usage::StorageWrite).write(b, Usage::StorageWrite);
    first = pass.step("first").write(a, Usage::StorageWrite);
    second = pass.step("second").read(a, Usage::StorageRead).write(b, Usage::StorageWrite);
    ASSERT_TRUE(graph.compile().ok());
    RecordingExecutor executor;
    Status status = graph.execute(executor);
    EXPECT_EQ(results, (std::vector<bool>{false, true, false, true}));
    ASSERT_FALSE(status.ok());
    expectContains(status.error().message, "pass 'twoSteps' uses 'a' before its first step");
    expectContains(status.error().message, "pass 'twoSteps' uses 'b' in step 'first', which the step does not declare");
}

TEST(GraphSteps, StepDeclarationsMustFitThePass) {
    FrameGraph graph;
    ResourceId in = graph.addBuffer("in"), out = graph.addBuffer("out"), stray = graph.addBuffer("stray");
    ResourceId light = graph.addParameter("light");
    graph.markImported(in);
    graph.markImported(stray);
    graph.markOutput(out);
    auto pass = graph.addPass("p", {});
    pass.read(in, Usage::StorageRead).read(light, Usage::ParameterRead).write(out, Usage::StorageWrite);
    pass.step("s").write(in, Usage::StorageWrite).read(stray, Usage::StorageRead).write(out, Usage::StorageWrite);
    const std::string message = compileError(graph);
    expectContains(message, "pass 'p' step 's' writes 'in', which the pass declares as read only (StorageRead)");
    expectContains(message, "pass 'p' step 's' uses 'stray', which the pass does not declare");

    FrameGraph second;
    ResourceId x = second.addBuffer("x"), param = second.addParameter("param");
    second.markOutput(x);
    auto q = second.addPass("q", {});
    q.read(param, Usage::ParameterRead).write(x, Usage::StorageReadWrite);
    q.step("t").read(param, Usage::ParameterRead).write(x, Usage::TransferDst).write(x, Usage::StorageWrite);
    const std::string more = compileError(second);
    expectContains(more, "pass 'q' step 't' declares parameter 'param'");
    expectContains(more, "pass 'q' step 't' writes 'x' twice with different usages (TransferDst, then StorageWrite)");
}

// What the host reads after the frame gets one barrier at its end, only when a pass wrote it since
// the host last read it; a later GPU write waits for the last GPU access, not for the host.
TEST(GraphHostRead, TheFrameEndsWithTheBarriersTheHostNeeds) {
    FrameGraph graph;
    ResourceId seed = graph.addParameter("seed");
    ResourceId counters = graph.addBuffer("counters"), image = graph.addBuffer("image");
    graph.markOutput(image);
    graph.markHostRead(counters);
    graph.markHostRead(image);
    graph.addPass("count", {}).read(seed, Usage::ParameterRead).write(counters, Usage::StorageReadWrite);
    graph.addPass("copy", {}).read(counters, Usage::StorageRead).write(image, Usage::TransferDst).alwaysRun();
    ASSERT_TRUE(graph.compile().ok());
    RecordingExecutor executor;
    runFrame(graph, executor);
    EXPECT_EQ(executor.calls.back(), "barrier counters:StorageReadWrite->HostRead image:TransferDst->HostRead");
    runFrame(graph, executor); // only the copy runs: the counters did not change
    EXPECT_EQ(executor.calls.back(), "barrier image:TransferDst->HostRead");
    ASSERT_TRUE(graph.touch(seed).ok());
    runFrame(graph, executor);
    EXPECT_EQ(executor.barriersOf("count"), (Names{"counters:StorageRead->StorageReadWrite"}));

    FrameGraph wrong;
    ResourceId picture = wrong.addImage("picture");
    wrong.markHostRead(picture);
    expectContains(compileError(wrong), "markHostRead: 'picture' is an image; the host reads buffers only");
}

// The engine's passes ask for their resources through passes::RecordContext, which goes through
// the same check: with the real resource table registered, a pass that declared the step map and
// asks for the step cost fails the frame, and the message names both by the table's names. No
// device: the context only hands out handles.
TEST(GraphSteps, ThePassesRecordContextRefusesWhatThePassDidNotDeclare) {
    FrameGraph graph;
    gpu::Context ctx;
    passes::FrameResources resources;
    passes::registerFrameResources(graph, resources, /*cpuPath=*/false);
    passes::PassGraph passes(graph, ctx, resources);
    std::vector<std::string> asked;
    passes
        .addPass("propagateLike",
                 [&](passes::RecordContext& r) {
                     (void)r.buffer(passes::Res::stepMap);
                     (void)r.texels(passes::Res::stepCost);
                     asked.push_back("done");
                 })
        .write(passes::Res::stepMap, Usage::StorageReadWrite);
    graph.addPass("keep", {}).read(passes::graphId(passes::Res::stepMap), Usage::StorageRead)
        .write(passes::graphId(passes::Res::readback), Usage::TransferDst);
    ASSERT_TRUE(graph.compile().ok());
    RecordingExecutor executor;
    Status status = graph.execute(executor);
    EXPECT_EQ(asked, (Names{"done"}));
    ASSERT_FALSE(status.ok());
    expectContains(status.error().message, "pass 'propagateLike' uses 'stepCost', which it does not declare");
}

TEST(GraphErrors, CycleNamesPassesAndResources) {
    FrameGraph graph;
    ResourceId x = graph.addBuffer("x"), y = graph.addBuffer("y");
    graph.markOutput(x);
    graph.addPass("ping", {}).read(y, Usage::StorageRead).write(x, Usage::StorageWrite);
    graph.addPass("pong", {}).read(x, Usage::StorageRead).write(y, Usage::StorageWrite);
    const std::string message = compileError(graph);
    expectContains(message, "cycle");
    expectContains(message, "'ping' writes 'x' which 'pong' reads");
    expectContains(message, "'pong' writes 'y' which 'ping' reads");
}

TEST(GraphErrors, ReadOfUnwrittenResourceUnlessImported) {
    FrameGraph graph;
    ResourceId vertices = graph.addBuffer("vertices"), image = graph.addImage("image");
    graph.markOutput(image);
    graph.addPass("draw", {}).read(vertices, Usage::VertexInput).write(image, Usage::ColorAttachment);
    const std::string message = compileError(graph);
    expectContains(message, "pass 'draw' reads 'vertices' (VertexInput), but no pass writes it");
    expectContains(message, "markImported");
    graph.markImported(vertices);
    EXPECT_TRUE(graph.compile().ok());
}

TEST(GraphErrors, TwoUnorderedWritersAreAmbiguous) {
    FrameGraph graph;
    ResourceId shared = graph.addBuffer("shared");
    graph.markOutput(shared);
    graph.addPass("writerA", {}).write(shared, Usage::StorageWrite);
    graph.addPass("writerB", {}).write(shared, Usage::TransferDst);
    const std::string message = compileError(graph);
    expectContains(message, "'writerA' and 'writerB' both write 'shared'");
    expectContains(message, "no dependency orders them");
}

TEST(GraphErrors, WritersOrderedByADependencyAreFine) {
    FrameGraph graph;
    ResourceId sum = graph.addBuffer("sum");
    graph.markOutput(sum);
    graph.addPass("accumulate", {}).write(sum, Usage::StorageReadWrite);
    graph.addPass("clear", {}).write(sum, Usage::TransferDst);
    ASSERT_TRUE(graph.compile().ok());
    RecordingExecutor executor;
    runFrame(graph, executor);
    EXPECT_EQ(executor.passOrder, (Names{"clear", "accumulate"}));
    EXPECT_EQ(executor.barriersOf("accumulate"), (Names{"sum:TransferDst->StorageReadWrite"}));
}

TEST(GraphErrors, DuplicateDeclarationWithConflictingUsages) {
    FrameGraph graph;
    ResourceId data = graph.addBuffer("data");
    graph.markOutput(data);
    graph.addPass("update", {}).read(data, Usage::StorageRead).write(data, Usage::StorageWrite);
    const std::string message = compileError(graph);
    expectContains(message, "pass 'update' declares 'data' twice with different usages (StorageRead, then "
                            "StorageWrite)");
}

TEST(GraphErrors, RepeatedIdenticalDeclarationIsHarmless) {
    FrameGraph graph;
    ResourceId data = graph.addBuffer("data");
    graph.markOutput(data);
    graph.addPass("fill", {}).write(data, Usage::StorageWrite).write(data, Usage::StorageWrite);
    ASSERT_TRUE(graph.compile().ok());
    RecordingExecutor executor;
    runFrame(graph, executor);
    EXPECT_EQ(executor.passOrder, (Names{"fill"}));
}

TEST(GraphErrors, UnknownIdsAndMisusedUsages) {
    FrameGraph graph;
    ResourceId light = graph.addParameter("light"), mesh = graph.addImage("meshImage"),
               data = graph.addBuffer("data");
    graph.markOutput(data);
    graph.markOutput(ResourceId{77});
    graph.addPass("a", {}).read(ResourceId{}, Usage::StorageRead).write(data, Usage::StorageWrite);
    graph.addPass("b", {}).write(light, Usage::StorageWrite);
    graph.addPass("c", {}).read(data, Usage::StorageWrite);
    graph.addPass("d", {}).read(mesh, Usage::VertexInput);
    graph.addPass("e", {}).read(data, Usage::ParameterRead);
    graph.addPass("a", {});
    const std::string message = compileError(graph);
    expectContains(message, "markOutput: unknown resource #77");
    expectContains(message, "pass 'a' declares unknown resource #4294967295");
    expectContains(message, "pass 'b' writes parameter 'light'");
    expectContains(message,
                   "pass 'c' declares read(StorageWrite) of 'data', but StorageWrite writes; use write()");
    expectContains(message, "pass 'd' uses 'meshImage' as VertexInput, which does not apply to images");
    expectContains(message, "pass 'e' uses 'data' as ParameterRead, which does not apply to buffers");
    expectContains(message, "two passes are named 'a'");
    RecordingExecutor executor;
    Status executed = graph.execute(executor);
    ASSERT_FALSE(executed.ok());
    expectContains(executed.error().message, "call compile() first");
    EXPECT_TRUE(executor.calls.empty());
    EXPECT_FALSE(graph.forceRun(PassId{99}).ok());
    EXPECT_FALSE(graph.touch(ResourceId{99}).ok());
}

} // namespace
} // namespace stepmap::graph
