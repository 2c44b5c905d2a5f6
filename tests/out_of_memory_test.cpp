// Out of memory is an error, not a crash (issue 28). The fault hook (gpu/allocation.h) fails one
// chosen allocation as a real out-of-memory would. For creating a renderer and for each way of
// growing one (a larger N, a bigger mesh, more lights, a larger image), the test first traces every
// allocation the operation makes, then fails them one at a time: each failure must come back as an
// OutOfMemory error whose one line names what could not be allocated, leave no Vulkan object or
// device memory behind (gpu/live_objects.h), and, when growing, leave the renderer that was there
// drawing the same image as before.
//
// Every allocation site (the Vulkan call: buffer, its memory, its mapping, texel view, image, its
// memory and view, shader module, set layout, pipeline layout, compute and graphics pipeline,
// command buffer, fence, query pool) is failed at its first use; a few more allocations are
// sampled evenly, so that the file runs in seconds (each failure after the first pipeline costs
// lavapipe's compiles up to it).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <functional>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "gpu/allocation.h"
#include "gpu/live_objects.h"
#include "gpu_fixture.h"
#include "render/renderer.h"
#include "scene/mesh_io.h"

namespace stepmap {
namespace {

// Every site creating a renderer (with MSAA and the pass timer) reaches.
const std::set<std::string> kCreationSites = {
    "vkCreateBuffer",          "vkAllocateMemory (buffer)",   "vkBindBufferMemory",
    "vkMapMemory",             "vkCreateBufferView",          "vkCreateImage",
    "vkAllocateMemory (image)", "vkBindImageMemory",          "vkCreateImageView",
    "vkCreateShaderModule",    "vkCreateDescriptorSetLayout",
    "vkCreatePipelineLayout",  "vkCreateComputePipelines",    "vkCreateGraphicsPipelines",
    "vkAllocateCommandBuffers", "vkCreateFence",              "vkCreateQueryPool",
};

std::vector<gpu::TracedAllocation> traceOf(const std::function<void()>& operation) {
    std::vector<gpu::TracedAllocation> trace;
    gpu::traceAllocations(&trace);
    operation();
    gpu::traceAllocations(nullptr);
    return trace;
}

std::set<std::string> sitesOf(const std::vector<gpu::TracedAllocation>& trace) {
    std::set<std::string> sites;
    for (const gpu::TracedAllocation& a : trace) sites.insert(a.site);
    return sites;
}

// The allocations to fail (0-based indices into `trace`): the first of every site, and `sampled`
// more spread evenly over the rest (Renderer::create makes its buffers first, so most of those
// fail before any pipeline is compiled).
std::vector<size_t> failuresToTry(const std::vector<gpu::TracedAllocation>& trace, size_t sampled) {
    std::set<size_t> chosen;
    std::set<std::string> seen;
    for (size_t i = 0; i < trace.size(); ++i)
        if (seen.insert(trace[i].site).second) chosen.insert(i);
    if (sampled > 0) {
        const size_t step = std::max<size_t>(1, trace.size() / sampled);
        for (size_t i = step / 2; i < trace.size(); i += step) chosen.insert(i);
    }
    return {chosen.begin(), chosen.end()};
}

// Runs `operation` with the `k`-th allocation from now on failing; returns the allocation that
// failed (the k-th it made, as the trace saw it).
gpu::TracedAllocation failing(size_t k, const std::function<void()>& operation) {
    std::vector<gpu::TracedAllocation> trace;
    gpu::traceAllocations(&trace);
    gpu::injectOutOfMemory(k);
    operation();
    gpu::injectOutOfMemory(0);
    gpu::traceAllocations(nullptr);
    EXPECT_EQ(trace.size(), k) << "the operation went on after the failed allocation, or failed before it";
    return trace.size() >= k ? trace[k - 1] : gpu::TracedAllocation{"(none)", "(none)"};
}

// What an injected failure must look like: of kind OutOfMemory, one line, naming the allocation.
void expectNamesTheAllocation(const Error& e, const gpu::TracedAllocation& failed) {
    EXPECT_EQ(e.kind, ErrorKind::OutOfMemory) << e.message;
    EXPECT_EQ(e.message.find('\n'), std::string::npos) << e.message;
    EXPECT_NE(e.message.find("out of GPU memory"), std::string::npos) << e.message;
    EXPECT_NE(e.message.find(failed.what), std::string::npos) << "the message does not name \"" << failed.what << "\": " << e.message;
}

class OutOfMemory : public test::GpuTest {
  protected:
    void TearDown() override {
        gpu::injectOutOfMemory(0);
        gpu::traceAllocations(nullptr);
        GpuTest::TearDown();
    }

    static Scene torus(int n) {
        return test::makeTestScene(makeTorus(), n, defaultScene().material, {0.3f, -0.5f, -1.0f});
    }

    static std::vector<float> frame(Renderer& r) {
        Status s = r.renderFrame();
        EXPECT_TRUE(s.ok()) << s.error().message;
        std::vector<float> rgba;
        EXPECT_TRUE(r.readImage(rgba).ok());
        return rgba;
    }

    // Growing: with `previous` alive (made from `scene` and drawing `before`), a new renderer for
    // `bigger` fails at each chosen allocation; each time nothing new stays alive and `previous`,
    // its light set again (so that every pass after voxelize runs again), draws `before`.
    void expectGrowthFailsCleanly(Renderer& previous, const Scene& scene, const std::vector<float>& before,
                                  const Scene& bigger, size_t sampled, const std::string& what) {
        const auto trace = traceOf([&] {
            auto made = Renderer::create(ctx(), bigger, {});
            ASSERT_TRUE(made.ok()) << made.error().message;
        });
        const gpu::LiveObjects alive = gpu::liveObjects();
        for (size_t k : failuresToTry(trace, sampled)) {
            SCOPED_TRACE(what + ": failing allocation " + std::to_string(k + 1) + " of " + std::to_string(trace.size()) +
                         ", " + trace[k].what + " (" + trace[k].site + ")");
            Expected<std::unique_ptr<Renderer>> made = makeError("not run");
            const gpu::TracedAllocation failed = failing(k + 1, [&] { made = Renderer::create(ctx(), bigger, {}); });
            ASSERT_FALSE(made.ok());
            expectNamesTheAllocation(made.error(), failed);
            EXPECT_EQ(gpu::liveObjects(), alive) << "something the failed creation made is still alive";
            previous.setLight(scene.light);
            EXPECT_EQ(frame(previous), before) << what << ": the renderer that was there draws another image";
        }
    }
};

TEST_F(OutOfMemory, CreatingARendererFailsAtEveryAllocationSiteWithAnErrorAndLeavesNothing) {
    Scene scene = torus(16);
    scene.deform.kind = DeformKind::Twist; // the deform pass's pipelines and buffers too
    RenderOptions options;
    options.msaaSamples = 4; // the MSAA colour image too
    const gpu::LiveObjects before = gpu::liveObjects();
    const auto trace = traceOf([&] {
        auto made = Renderer::create(ctx(), scene, options);
        ASSERT_TRUE(made.ok()) << made.error().message;
    });
    const std::set<std::string> sites = sitesOf(trace);
    for (const std::string& site : kCreationSites) EXPECT_TRUE(sites.count(site)) << "no allocation at " << site;
    const std::vector<size_t> tries = failuresToTry(trace, 8);
    std::printf("creating the renderer: %zu allocations at %zu sites; failing %zu of them\n", trace.size(), sites.size(),
                tries.size());
    for (size_t k : tries) {
        SCOPED_TRACE("failing allocation " + std::to_string(k + 1) + " of " + std::to_string(trace.size()) + ", " +
                     trace[k].what + " (" + trace[k].site + ")");
        Expected<std::unique_ptr<Renderer>> made = makeError("not run");
        const gpu::TracedAllocation failed = failing(k + 1, [&] { made = Renderer::create(ctx(), scene, options); });
        ASSERT_FALSE(made.ok());
        expectNamesTheAllocation(made.error(), failed);
        EXPECT_EQ(gpu::liveObjects(), before) << "something the failed creation made is still alive";
    }
}

TEST_F(OutOfMemory, GrowingToALargerGridBiggerMeshOrImageKeepsThePreviousRenderer) {
    const gpu::LiveObjects before = gpu::liveObjects();
    {
        const Scene scene = torus(16);
        auto previous = Renderer::create(ctx(), scene, {});
        ASSERT_TRUE(previous.ok()) << previous.error().message;
        const std::vector<float> image = frame(**previous);

        expectGrowthFailsCleanly(**previous, scene, image, torus(24), 4, "a larger N");
        Scene mesh = scene;
        mesh.mesh = makeTorus(0.35f, 0.15f, 128, 64); // four times the triangles
        expectGrowthFailsCleanly(**previous, scene, image, mesh, 0, "a bigger mesh");
        Scene resized = scene;
        resized.imageSize = {128, 96};
        expectGrowthFailsCleanly(**previous, scene, image, resized, 0, "a larger image");
    }
    EXPECT_EQ(gpu::liveObjects(), before);
}

TEST_F(OutOfMemory, MoreLightsFailTheFrameAndTheRendererGoesOnWithTheLightsItHad) {
    const gpu::LiveObjects before = gpu::liveObjects();
    {
        const Scene scene = torus(16);
        auto made = Renderer::create(ctx(), scene, {});
        ASSERT_TRUE(made.ok()) << made.error().message;
        Renderer& r = **made;
        const std::vector<float> image = frame(r);
        Light point = scene.light;
        point.type = LightType::Point;
        point.position = {0.8f, 0.6f, 0.9f};
        // The first frame with new lights makes their pipelines (the draw's, the light pass's
        // accumulate shader). Each try takes lights of other types, whose pipelines no earlier try
        // made: variant v's second and third lights are point or spot lights as its bits say, and
        // v >= 4 has a fourth.
        auto lightsFor = [&](int variant) {
            std::vector<Light> lights = {scene.light, point, point};
            if (variant & 1) lights[1].type = LightType::Spot;
            if (variant & 2) lights[2].type = LightType::Spot;
            if (variant & 4) lights.push_back(point);
            for (Light& l : lights) l.direction = l.type == LightType::Spot ? glm::normalize(-l.position) : l.direction;
            return lights;
        };
        const auto trace = traceOf([&] {
            ASSERT_TRUE(r.setLights(lightsFor(0)).ok());
            ASSERT_TRUE(r.renderFrame().ok());
        });
        const std::set<std::string> sites = sitesOf(trace);
        for (const char* site : {"vkCreateComputePipelines", "vkCreateGraphicsPipelines", "vkCreateShaderModule"})
            EXPECT_TRUE(sites.count(site)) << "no allocation at " << site;
        int variant = 1;
        for (size_t k = 0; k < trace.size() && variant < 8; ++k, ++variant) {
            SCOPED_TRACE("failing allocation " + std::to_string(k + 1) + " of " + std::to_string(trace.size()) + ", " +
                         trace[k].what + " (" + trace[k].site + ")");
            ASSERT_TRUE(r.setLights(lightsFor(variant)).ok());
            Status s;
            const gpu::TracedAllocation failed = failing(k + 1, [&] { s = r.renderFrame(); });
            ASSERT_FALSE(s.ok());
            expectNamesTheAllocation(s.error(), failed);
            ASSERT_TRUE(r.setLights({scene.light}).ok());
            EXPECT_EQ(frame(r), image) << "the renderer with its first light draws another image";
        }
    }
    EXPECT_EQ(gpu::liveObjects(), before);
}

} // namespace
} // namespace stepmap
