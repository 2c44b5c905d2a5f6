// What is alive: the Vulkan objects engine/gpu has created and not destroyed, by kind, the device
// memory it has allocated, the driver's own memory figures (VK_EXT_memory_budget) and the process's
// resident memory and open files. The soak test (tests/soak_test.py) samples these every cycle to
// show that nothing grows over hundreds of scene changes.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include <vulkan/vulkan.h>

#include "gpu/context.h"

namespace stepmap::gpu {

// The kinds counted. engine/gpu's functions count what they make (buffers, images, views,
// pipelines and layouts, command buffers, fences, query pools: gpu/resources.h, gpu/pipeline.h,
// gpu/context.h, gpu/graph_vulkan.h); objects made elsewhere by direct Vulkan calls count where
// they call countCreated / countDestroyed (the viewer's window counts its swapchain, the
// swapchain's images, views, framebuffers and semaphores, its render pass, its frames' command
// buffer, fence and semaphore and Dear ImGui's descriptor pool). Code that makes objects with no
// place to count them (Dear ImGui's Vulkan backend) passes countingHostCallbacks() below, and
// what the driver holds for those objects is counted instead.
enum class ObjectKind : uint8_t {
    Buffer,
    BufferView,
    Image,
    ImageView,
    DeviceMemory,
    Pipeline,
    PipelineLayout,
    DescriptorSetLayout,
    DescriptorPool,
    DescriptorSet,
    CommandBuffer,
    Fence,
    Semaphore,
    QueryPool,
    Swapchain,
    SwapchainImage, // the images a swapchain owns (vkGetSwapchainImagesKHR)
    Framebuffer,
    RenderPass,
};
inline constexpr size_t kObjectKindCount = size_t(ObjectKind::RenderPass) + 1;
// "buffer", "buffer_view", ... (the JSON keys of the soak report).
const char* objectKindName(ObjectKind kind);

// Record that `n` objects of `kind` were created or destroyed (thread-safe, process-wide: every
// context's objects together).
void countCreated(ObjectKind kind, int64_t n = 1);
void countDestroyed(ObjectKind kind, int64_t n = 1);
// Record a vkAllocateMemory of `bytes` as `memory` / its vkFreeMemory (also counts DeviceMemory).
void countAllocated(VkDeviceMemory memory, VkDeviceSize bytes);
void countFreed(VkDeviceMemory memory);

struct LiveObjects {
    std::array<int64_t, kObjectKindCount> counts{}; // indexed by ObjectKind
    uint64_t deviceMemoryBytes = 0;                 // the sum of the live allocations' sizes
    int64_t of(ObjectKind kind) const { return counts[size_t(kind)]; }
    int64_t total() const;
    bool operator==(const LiveObjects&) const = default;
};
// The counts now.
LiveObjects liveObjects();
// How many objects of `kind` were made since the process started (destroyed or not).
int64_t createdCount(ObjectKind kind);

// Host-memory callbacks (VkAllocationCallbacks) that count what the driver allocates through
// them and has not freed: the viewer gives them to Dear ImGui's Vulkan backend, whose vkCreate*
// calls engine/gpu does not see, so that an object it leaves alive shows as an allocation that
// stays. Thread-safe; alignment as the driver asks.
const VkAllocationCallbacks* countingHostCallbacks();
struct HostAllocations {
    int64_t count = 0; // allocations made through countingHostCallbacks() and not freed
    int64_t bytes = 0; // their sizes, summed
};
HostAllocations countedHostAllocations();

// VK_EXT_memory_budget's figures, summed over the device-local heaps: what this process uses and
// what the driver says it may use. available is false on a device without the extension.
struct MemoryBudget {
    bool available = false;
    uint64_t usageBytes = 0;
    uint64_t budgetBytes = 0;
};
MemoryBudget memoryBudget(const Context& context);

// The process as the kernel sees it (Linux /proc/self): resident memory, the part of it backed by
// files (the program, the libraries, the driver's), and open file descriptors; and the C heap as
// glibc's malloc sees it (mallinfo2, all arenas): the bytes handed out and not freed, and the freed
// bytes malloc keeps in its arenas. Resident memory that grows while the heap in use does not is
// freed memory the allocator keeps, not live allocations. -1 where a figure cannot be read.
struct ProcessUsage {
    int64_t residentBytes = -1;
    int64_t residentFileBytes = -1;
    // Resident anonymous executable memory (/proc/self/smaps): code made at run time. On lavapipe
    // that is llvmpipe's machine code for the shaders it compiled.
    int64_t residentJitBytes = -1;
    int64_t openFiles = -1;
    int64_t heapInUseBytes = -1;
    int64_t heapFreeBytes = -1;
};
ProcessUsage processUsage();

// One JSON object with every figure above: {"objects": {"buffer": 12, ...}, "device_bytes": ...,
// "budget_usage_bytes": ... (only when available), "rss_bytes": ..., "rss_file_bytes": ...,
// "rss_jit_bytes": ..., "heap_in_use_bytes": ..., "heap_free_bytes": ..., "fds": ...,
// "pipelines_created": ...}, no newline.
std::string usageJson(const LiveObjects& objects, const MemoryBudget& budget, const ProcessUsage& process);

} // namespace stepmap::gpu
