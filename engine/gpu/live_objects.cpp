#include "gpu/live_objects.h"

#include <atomic>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <unordered_map>

#include <unistd.h>

namespace stepmap::gpu {

namespace {

std::array<std::atomic<int64_t>, kObjectKindCount> gCounts{};
std::mutex gMemoryMutex;
std::unordered_map<uint64_t, VkDeviceSize> gAllocations; // by the VkDeviceMemory handle
uint64_t gAllocatedBytes = 0;

} // namespace

const char* objectKindName(ObjectKind kind) {
    switch (kind) {
    case ObjectKind::Buffer: return "buffer";
    case ObjectKind::BufferView: return "buffer_view";
    case ObjectKind::Image: return "image";
    case ObjectKind::ImageView: return "image_view";
    case ObjectKind::DeviceMemory: return "device_memory";
    case ObjectKind::Pipeline: return "pipeline";
    case ObjectKind::PipelineLayout: return "pipeline_layout";
    case ObjectKind::DescriptorSetLayout: return "descriptor_set_layout";
    case ObjectKind::DescriptorPool: return "descriptor_pool";
    case ObjectKind::DescriptorSet: return "descriptor_set";
    case ObjectKind::CommandBuffer: return "command_buffer";
    case ObjectKind::Fence: return "fence";
    case ObjectKind::Semaphore: return "semaphore";
    case ObjectKind::QueryPool: return "query_pool";
    }
    return "unknown";
}

void countCreated(ObjectKind kind, int64_t n) { gCounts[size_t(kind)].fetch_add(n, std::memory_order_relaxed); }

void countDestroyed(ObjectKind kind, int64_t n) { gCounts[size_t(kind)].fetch_sub(n, std::memory_order_relaxed); }

void countAllocated(VkDeviceMemory memory, VkDeviceSize bytes) {
    countCreated(ObjectKind::DeviceMemory);
    std::lock_guard<std::mutex> lock(gMemoryMutex);
    gAllocations[uint64_t(memory)] = bytes;
    gAllocatedBytes += bytes;
}

void countFreed(VkDeviceMemory memory) {
    if (!memory) return;
    countDestroyed(ObjectKind::DeviceMemory);
    std::lock_guard<std::mutex> lock(gMemoryMutex);
    auto it = gAllocations.find(uint64_t(memory));
    if (it == gAllocations.end()) return;
    gAllocatedBytes -= it->second;
    gAllocations.erase(it);
}

int64_t LiveObjects::total() const {
    int64_t sum = 0;
    for (int64_t c : counts)
        sum += c;
    return sum;
}

LiveObjects liveObjects() {
    LiveObjects o;
    for (size_t i = 0; i < kObjectKindCount; ++i)
        o.counts[i] = gCounts[i].load(std::memory_order_relaxed);
    std::lock_guard<std::mutex> lock(gMemoryMutex);
    o.deviceMemoryBytes = gAllocatedBytes;
    return o;
}

MemoryBudget memoryBudget(const Context& context) {
    MemoryBudget m;
    if (!context.memoryBudget) return m;
    VkPhysicalDeviceMemoryBudgetPropertiesEXT budget{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MEMORY_BUDGET_PROPERTIES_EXT};
    VkPhysicalDeviceMemoryProperties2 props{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MEMORY_PROPERTIES_2, &budget};
    vkGetPhysicalDeviceMemoryProperties2(context.physicalDevice, &props);
    for (uint32_t i = 0; i < props.memoryProperties.memoryHeapCount; ++i) {
        if (!(props.memoryProperties.memoryHeaps[i].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT)) continue;
        m.usageBytes += budget.heapUsage[i];
        m.budgetBytes += budget.heapBudget[i];
    }
    m.available = true;
    return m;
}

ProcessUsage processUsage() {
    ProcessUsage p;
    // statm: size resident shared ... in pages.
    std::ifstream statm("/proc/self/statm");
    int64_t sizePages = 0, residentPages = 0;
    if (statm >> sizePages >> residentPages) p.residentBytes = residentPages * int64_t(sysconf(_SC_PAGESIZE));
    std::error_code ec;
    int64_t files = 0;
    for (std::filesystem::directory_iterator it("/proc/self/fd", ec), end; !ec && it != end; it.increment(ec))
        ++files;
    // The iterator's own descriptor on /proc/self/fd is one of those listed.
    if (!ec) p.openFiles = files - 1;
    return p;
}

std::string usageJson(const LiveObjects& objects, const MemoryBudget& budget, const ProcessUsage& process) {
    std::string s = "{\"objects\": {";
    for (size_t i = 0; i < kObjectKindCount; ++i) {
        if (i) s += ", ";
        s += std::string("\"") + objectKindName(ObjectKind(i)) + "\": " + std::to_string(objects.counts[i]);
    }
    s += "}, \"objects_total\": " + std::to_string(objects.total());
    s += ", \"device_bytes\": " + std::to_string(objects.deviceMemoryBytes);
    if (budget.available) {
        s += ", \"budget_usage_bytes\": " + std::to_string(budget.usageBytes);
        s += ", \"budget_bytes\": " + std::to_string(budget.budgetBytes);
    }
    s += ", \"rss_bytes\": " + std::to_string(process.residentBytes);
    s += ", \"fds\": " + std::to_string(process.openFiles) + "}";
    return s;
}

} // namespace stepmap::gpu
