// The synchronization-validation CI run (scripts/sync-validation.sh) is only worth something if the
// switch really turns the checks on: record a write-after-write hazard on purpose and expect the
// validation layer to report it. A separate test program, because the hazard's message would fail
// the "no validation messages over the run" checks of the other GPU tests.
#include <cstdlib>

#include <gtest/gtest.h>

#include "gpu/context.h"
#include "gpu/resources.h"

namespace stepmap {
namespace {

TEST(SyncValidation, ReportsAMissingBarrierWhenTurnedOn) {
    gpu::ContextOptions options;
    options.validation = true;
    options.syncValidation = true;
    auto ctx = gpu::createContext(options);
    if (!ctx) GTEST_SKIP() << "no Vulkan device: " << ctx.error().message;
    auto buffer = gpu::createBuffer(**ctx, 1024, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, gpu::MemoryKind::DeviceLocal, "hazard");
    ASSERT_TRUE(buffer) << buffer.error().message;
    uint32_t before = gpu::validationMessageCount();
    Status s = gpu::submitAndWait(**ctx, [&](VkCommandBuffer cmd) {
        // Two transfer writes to the same bytes with no barrier between them.
        vkCmdFillBuffer(cmd, buffer->buffer, 0, VK_WHOLE_SIZE, 1u);
        vkCmdFillBuffer(cmd, buffer->buffer, 0, VK_WHOLE_SIZE, 2u);
    });
    EXPECT_TRUE(s) << s.error().message;
    EXPECT_GT(gpu::validationMessageCount(), before) << "synchronization validation did not report the hazard";
    EXPECT_NE(gpu::validationMessages().find("SYNC-HAZARD-WRITE-AFTER-WRITE"), std::string::npos) << gpu::validationMessages();
    gpu::destroyBuffer(**ctx, *buffer);
    gpu::destroyContext(*ctx);
}

} // namespace
} // namespace stepmap
