// gpu/live_objects.h: the engine counts what it creates and destroys, so the soak test
// (tests/soak_test.py) can show that nothing grows. A buffer, an image and a pipeline each move
// their kinds' counts and the device memory by what they made, and back; a Renderer made and
// destroyed leaves every count as it found them, and makes the same objects every time.
#include <cstdint>
#include <cstring>

#include <gtest/gtest.h>

#include "gpu/live_objects.h"
#include "gpu/pipeline.h"
#include "gpu/resources.h"
#include "gpu_fixture.h"
#include "render/renderer.h"
#include "scene/mesh_io.h"

namespace stepmap {
namespace {

using gpu::ObjectKind;

class LiveObjects : public test::GpuTest {};

TEST_F(LiveObjects, ABufferAndItsViewCountWhileTheyLive) {
    const gpu::LiveObjects before = gpu::liveObjects();
    auto b = gpu::createBuffer(ctx(), 1000, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT,
                               gpu::MemoryKind::DeviceLocal, "live_objects.buffer");
    ASSERT_TRUE(b.ok()) << b.error().message;
    auto made = gpu::createTexelView(ctx(), *b, VK_FORMAT_R32_UINT, "live_objects.view");
    ASSERT_TRUE(made.ok()) << made.error().message;
    VkBufferView view = *made;
    const gpu::LiveObjects alive = gpu::liveObjects();
    EXPECT_EQ(alive.of(ObjectKind::Buffer), before.of(ObjectKind::Buffer) + 1);
    EXPECT_EQ(alive.of(ObjectKind::BufferView), before.of(ObjectKind::BufferView) + 1);
    EXPECT_EQ(alive.of(ObjectKind::DeviceMemory), before.of(ObjectKind::DeviceMemory) + 1);
    EXPECT_GE(alive.deviceMemoryBytes, before.deviceMemoryBytes + 1008); // the size rounded up to 16
    gpu::destroyTexelView(ctx(), view);
    gpu::destroyBuffer(ctx(), *b);
    EXPECT_EQ(gpu::liveObjects(), before);
}

TEST_F(LiveObjects, AnImageAndItsViewCountWhileTheyLive) {
    const gpu::LiveObjects before = gpu::liveObjects();
    auto image = gpu::createImage(ctx(), {32, 16}, VK_FORMAT_R8G8B8A8_UNORM, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT,
                                  VK_IMAGE_ASPECT_COLOR_BIT, VK_SAMPLE_COUNT_1_BIT, "live_objects.image");
    ASSERT_TRUE(image.ok()) << image.error().message;
    const gpu::LiveObjects alive = gpu::liveObjects();
    EXPECT_EQ(alive.of(ObjectKind::Image), before.of(ObjectKind::Image) + 1);
    EXPECT_EQ(alive.of(ObjectKind::ImageView), before.of(ObjectKind::ImageView) + 1);
    EXPECT_GE(alive.deviceMemoryBytes, before.deviceMemoryBytes + 32 * 16 * 4);
    gpu::destroyImage(ctx(), *image);
    EXPECT_EQ(gpu::liveObjects(), before);
}

TEST_F(LiveObjects, AComputePipelineCountsItsLayouts) {
    const gpu::LiveObjects before = gpu::liveObjects();
    constexpr VkDescriptorType SB = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    auto p = gpu::createComputePipeline(ctx(), {"voxelize_vote.comp", {SB, SB, SB, SB}, 0}); // as passes/voxelize.cpp
    ASSERT_TRUE(p.ok()) << p.error().message;
    const gpu::LiveObjects alive = gpu::liveObjects();
    EXPECT_EQ(alive.of(ObjectKind::Pipeline), before.of(ObjectKind::Pipeline) + 1);
    EXPECT_EQ(alive.of(ObjectKind::PipelineLayout), before.of(ObjectKind::PipelineLayout) + 1);
    EXPECT_EQ(alive.of(ObjectKind::DescriptorSetLayout), before.of(ObjectKind::DescriptorSetLayout) + 1);
    gpu::destroyComputePipeline(ctx(), *p);
    EXPECT_EQ(gpu::liveObjects(), before);
}

TEST_F(LiveObjects, ARendererLeavesNothingBehindAndMakesTheSameObjectsEachTime) {
    Scene scene = test::makeTestScene(makeTorus(), 16, defaultScene().material, {0.3f, -0.5f, -1.0f});
    const gpu::LiveObjects before = gpu::liveObjects();
    gpu::LiveObjects alive[2];
    for (int i = 0; i < 2; ++i) {
        auto r = Renderer::create(ctx(), scene, {});
        ASSERT_TRUE(r.ok()) << r.error().message;
        ASSERT_TRUE((*r)->renderFrame().ok());
        std::vector<float> rgba;
        ASSERT_TRUE((*r)->readImage(rgba).ok());
        alive[i] = gpu::liveObjects();
    }
    EXPECT_EQ(gpu::liveObjects(), before);
    EXPECT_EQ(alive[0], alive[1]);
    EXPECT_GT(alive[0].of(ObjectKind::Buffer), before.of(ObjectKind::Buffer));
    EXPECT_GT(alive[0].of(ObjectKind::Pipeline), before.of(ObjectKind::Pipeline));
    EXPECT_GT(alive[0].deviceMemoryBytes, before.deviceMemoryBytes);
}

// What a driver allocates through the counting callbacks for an object made by a direct Vulkan
// call (as Dear ImGui's backend makes its own) stays counted while the object lives, and is freed
// with it; the blocks it hands out have the alignment asked for and keep their bytes on reallocation.
TEST_F(LiveObjects, TheCountingCallbacksCountWhatADriverHoldsForAnObject) {
    const VkAllocationCallbacks* callbacks = gpu::countingHostCallbacks();
    const gpu::HostAllocations before = gpu::countedHostAllocations();
    VkBufferCreateInfo bi{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    bi.size = 256;
    bi.usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
    VkBuffer buffer = VK_NULL_HANDLE;
    ASSERT_EQ(vkCreateBuffer(ctx().device, &bi, callbacks, &buffer), VK_SUCCESS);
    const gpu::HostAllocations alive = gpu::countedHostAllocations();
    EXPECT_GT(alive.count, before.count);
    EXPECT_GT(alive.bytes, before.bytes);
    vkDestroyBuffer(ctx().device, buffer, callbacks);
    EXPECT_EQ(gpu::countedHostAllocations().count, before.count);
    EXPECT_EQ(gpu::countedHostAllocations().bytes, before.bytes);

    void* a = callbacks->pfnAllocation(nullptr, 24, 256, VK_SYSTEM_ALLOCATION_SCOPE_OBJECT);
    ASSERT_NE(a, nullptr);
    EXPECT_EQ(reinterpret_cast<uintptr_t>(a) % 256, 0u);
    std::memset(a, 0x5a, 24);
    EXPECT_EQ(gpu::countedHostAllocations().bytes, before.bytes + 24);
    void* b = callbacks->pfnReallocation(nullptr, a, 4096, 64, VK_SYSTEM_ALLOCATION_SCOPE_OBJECT);
    ASSERT_NE(b, nullptr);
    EXPECT_EQ(reinterpret_cast<uintptr_t>(b) % 64, 0u);
    for (int i = 0; i < 24; ++i)
        EXPECT_EQ(static_cast<unsigned char*>(b)[i], 0x5a);
    EXPECT_EQ(gpu::countedHostAllocations().count, before.count + 1);
    EXPECT_EQ(gpu::countedHostAllocations().bytes, before.bytes + 4096);
    EXPECT_EQ(callbacks->pfnReallocation(nullptr, b, 0, 64, VK_SYSTEM_ALLOCATION_SCOPE_OBJECT), nullptr);
    EXPECT_EQ(gpu::countedHostAllocations().count, before.count);
    EXPECT_EQ(gpu::countedHostAllocations().bytes, before.bytes);
}

TEST(ProcessUsage, ReadsResidentMemoryAndOpenFiles) {
    const gpu::ProcessUsage p = gpu::processUsage();
    EXPECT_GT(p.residentBytes, 1 << 20);
    EXPECT_GE(p.openFiles, 3); // stdin, stdout, stderr
    std::FILE* f = std::tmpfile();
    ASSERT_NE(f, nullptr);
    EXPECT_EQ(gpu::processUsage().openFiles, p.openFiles + 1);
    std::fclose(f);
    EXPECT_EQ(gpu::processUsage().openFiles, p.openFiles);
}

} // namespace
} // namespace stepmap
