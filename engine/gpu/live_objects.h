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
// gpu/context.h, gpu/graph_vulkan.h); objects made elsewhere by direct Vulkan calls (the
// viewer's swapchain and its frames' command buffers) count only where they call countCreated /
// countDestroyed.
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
};
inline constexpr size_t kObjectKindCount = size_t(ObjectKind::QueryPool) + 1;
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

// VK_EXT_memory_budget's figures, summed over the device-local heaps: what this process uses and
// what the driver says it may use. available is false on a device without the extension.
struct MemoryBudget {
    bool available = false;
    uint64_t usageBytes = 0;
    uint64_t budgetBytes = 0;
};
MemoryBudget memoryBudget(const Context& context);

// The process as the kernel sees it (Linux /proc/self): resident memory and open file descriptors;
// -1 where /proc cannot be read.
struct ProcessUsage {
    int64_t residentBytes = -1;
    int64_t openFiles = -1;
};
ProcessUsage processUsage();

// One JSON object with every figure above: {"objects": {"buffer": 12, ...}, "device_bytes": ...,
// "budget_usage_bytes": ... (only when available), "rss_bytes": ..., "fds": ...}, no newline.
std::string usageJson(const LiveObjects& objects, const MemoryBudget& budget, const ProcessUsage& process);

} // namespace stepmap::gpu
