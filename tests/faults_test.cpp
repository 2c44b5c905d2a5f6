// Faults during a frame become errors the tools report, never a hang: a wait that runs out of
// time names what it waited for and how long. A mesh or grid too large for the device's texel
// views is refused with a message that names which of them is too large.
#include <gtest/gtest.h>

#include "gpu/context.h"
#include "passes/frame_resources.h"

namespace stepmap {
namespace {

TEST(Faults, AFenceThatNeverSignalsTimesOutWithAMessage) {
    auto ctx = gpu::createContext(gpu::ContextOptions{});
    if (!ctx) GTEST_SKIP() << "no Vulkan device: " << ctx.error().message;
    VkFenceCreateInfo fci{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    VkFence fence = VK_NULL_HANDLE;
    ASSERT_EQ(vkCreateFence((*ctx)->device, &fci, nullptr, &fence), VK_SUCCESS);
    // Never submitted, so never signalled: the wait must come back after the timeout.
    Status s = gpu::waitForFence(**ctx, fence, 0.05, "the test frame");
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.error().message, "the test frame: the GPU did not finish within 0.05 s");
    vkDestroyFence((*ctx)->device, fence, nullptr);
    gpu::destroyContext(*ctx);
    EXPECT_EQ(gpu::validationMessageCount(), 0u) << gpu::validationMessages();
}

// createFrameBuffers checks every texel view's count before it creates anything, so a context with
// only a lowered limit (no device) is enough. Each view names itself and its count.
TEST(Faults, TooManyElementsForTheMeshViewsNameWhichView) {
    gpu::Context ctx;
    ctx.properties.limits.maxTexelBufferElements = 1000;
    auto refuse = [&](uint64_t indices, uint64_t vertices, uint64_t renderVertices, uint64_t words) {
        passes::BufferSizes sizes;
        sizes.litIndices = indices;
        sizes.weldedVertices = vertices;
        sizes.renderVertices = renderVertices;
        sizes.columnWords = words;
        passes::FrameResources r;
        auto made = passes::createFrameBuffers(ctx, sizes, r);
        EXPECT_EQ(r.buffer(passes::Res::weldedPositions).buffer, VkBuffer(VK_NULL_HANDLE));
        return made ? std::string("(accepted)") : made.error().message;
    };
    std::string m = refuse(1001, 10, 10, 10);
    EXPECT_NE(m.find("triangle corners (indices), 1001 elements"), std::string::npos) << m;
    EXPECT_NE(m.find("limit of 1000"), std::string::npos) << m;
    m = refuse(10, 1001, 10, 10);
    EXPECT_NE(m.find("welded vertices, 1001 elements"), std::string::npos) << m;
    EXPECT_NE(m.find("use a smaller mesh"), std::string::npos) << m;
    // The deform pass's rest normals hold one element per render vertex.
    m = refuse(10, 10, 1001, 10);
    EXPECT_NE(m.find("render vertices, 1001 elements"), std::string::npos) << m;
    m = refuse(10, 10, 10, 1001);
    EXPECT_NE(m.find("surface bit words, 1001 elements"), std::string::npos) << m;
    EXPECT_NE(m.find("lower the resolution"), std::string::npos) << m;
}

} // namespace
} // namespace stepmap
