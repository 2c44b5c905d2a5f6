// Faults during a frame become errors the tools report, never a hang: a wait that runs out of
// time names what it waited for and how long.
#include <gtest/gtest.h>

#include "gpu/context.h"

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

} // namespace
} // namespace stepmap
