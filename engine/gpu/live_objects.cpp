#include "gpu/live_objects.h"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <unordered_map>

#include <unistd.h>
#ifdef __GLIBC__
#include <malloc.h>
#endif

namespace stepmap::gpu {

namespace {

std::array<std::atomic<int64_t>, kObjectKindCount> gCounts{};
std::array<std::atomic<int64_t>, kObjectKindCount> gCreated{};
std::mutex gMemoryMutex;
std::unordered_map<uint64_t, VkDeviceSize> gAllocations; // by the VkDeviceMemory handle
uint64_t gAllocatedBytes = 0;

std::atomic<int64_t> gHostCount{0}, gHostBytes{0};

// Each block starts `header` bytes before the pointer handed out: the header is the alignment
// asked for (at least 16 bytes), and its last 16 bytes hold the block's size and the header's.
struct BlockInfo {
    size_t size;
    size_t header;
};

BlockInfo* infoOf(void* memory) { return static_cast<BlockInfo*>(memory) - 1; }

void* VKAPI_CALL countedAllocation(void*, size_t size, size_t alignment, VkSystemAllocationScope) {
    const size_t header = std::max<size_t>(alignment, sizeof(BlockInfo));
    if (size > SIZE_MAX - 2 * header) return nullptr;
    const size_t total = (header + size + header - 1) / header * header; // aligned_alloc: a multiple
    char* block = static_cast<char*>(std::aligned_alloc(header, total));
    if (!block) return nullptr;
    void* memory = block + header;
    *infoOf(memory) = {size, header};
    gHostCount.fetch_add(1, std::memory_order_relaxed);
    gHostBytes.fetch_add(int64_t(size), std::memory_order_relaxed);
    return memory;
}

void VKAPI_CALL countedFree(void*, void* memory) {
    if (!memory) return;
    const BlockInfo info = *infoOf(memory);
    gHostCount.fetch_sub(1, std::memory_order_relaxed);
    gHostBytes.fetch_sub(int64_t(info.size), std::memory_order_relaxed);
    std::free(static_cast<char*>(memory) - info.header);
}

void* VKAPI_CALL countedReallocation(void* user, void* original, size_t size, size_t alignment,
                                     VkSystemAllocationScope scope) {
    if (!original) return countedAllocation(user, size, alignment, scope);
    if (size == 0) {
        countedFree(user, original);
        return nullptr;
    }
    void* memory = countedAllocation(user, size, alignment, scope);
    if (!memory) return nullptr; // the original stays valid, as the specification asks
    std::memcpy(memory, original, std::min(size, infoOf(original)->size));
    countedFree(user, original);
    return memory;
}

const VkAllocationCallbacks kCountingCallbacks{nullptr, countedAllocation, countedReallocation, countedFree,
                                               nullptr, nullptr};

} // namespace

const VkAllocationCallbacks* countingHostCallbacks() { return &kCountingCallbacks; }

HostAllocations countedHostAllocations() {
    return {gHostCount.load(std::memory_order_relaxed), gHostBytes.load(std::memory_order_relaxed)};
}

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
    case ObjectKind::Swapchain: return "swapchain";
    case ObjectKind::SwapchainImage: return "swapchain_image";
    case ObjectKind::Framebuffer: return "framebuffer";
    case ObjectKind::RenderPass: return "render_pass";
    }
    return "unknown";
}

void countCreated(ObjectKind kind, int64_t n) {
    gCounts[size_t(kind)].fetch_add(n, std::memory_order_relaxed);
    gCreated[size_t(kind)].fetch_add(n, std::memory_order_relaxed);
}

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

int64_t createdCount(ObjectKind kind) { return gCreated[size_t(kind)].load(std::memory_order_relaxed); }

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
    // statm: size resident shared (resident and file-backed) ... in pages.
    std::ifstream statm("/proc/self/statm");
    int64_t sizePages = 0, residentPages = 0, sharedPages = 0;
    if (statm >> sizePages >> residentPages >> sharedPages) {
        p.residentBytes = residentPages * int64_t(sysconf(_SC_PAGESIZE));
        p.residentFileBytes = sharedPages * int64_t(sysconf(_SC_PAGESIZE));
    }
    // smaps: a header line per mapping ("start-end perms offset dev inode [path]"), then its
    // figures ("Rss:  12 kB"); anonymous mappings have inode 0 and no path.
    std::ifstream smaps("/proc/self/smaps");
    bool jit = false;
    int64_t jitKiB = 0;
    for (std::string line; smaps && std::getline(smaps, line);) {
        const bool mapping = !line.empty() && std::isxdigit(static_cast<unsigned char>(line[0])) &&
                             line.find('-') < line.find(' ');
        if (mapping) {
            std::istringstream header(line);
            std::string range, perms, offset, dev, inode, path;
            header >> range >> perms >> offset >> dev >> inode >> path;
            jit = perms.size() > 2 && perms[2] == 'x' && inode == "0" && path.empty();
        } else if (jit && line.rfind("Rss:", 0) == 0) {
            jitKiB += std::strtoll(line.c_str() + 4, nullptr, 10);
        }
    }
    if (smaps.eof()) p.residentJitBytes = jitKiB * 1024;
#if defined(__GLIBC__) && (__GLIBC__ > 2 || (__GLIBC__ == 2 && __GLIBC_MINOR__ >= 33))
    const struct mallinfo2 heap = mallinfo2();
    p.heapInUseBytes = int64_t(heap.uordblks + heap.hblkhd); // in arenas + mmapped blocks
    p.heapFreeBytes = int64_t(heap.fordblks);
#endif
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
    s += ", \"rss_file_bytes\": " + std::to_string(process.residentFileBytes);
    s += ", \"rss_jit_bytes\": " + std::to_string(process.residentJitBytes);
    s += ", \"heap_in_use_bytes\": " + std::to_string(process.heapInUseBytes);
    s += ", \"heap_free_bytes\": " + std::to_string(process.heapFreeBytes);
    s += ", \"fds\": " + std::to_string(process.openFiles);
    s += ", \"pipelines_created\": " + std::to_string(createdCount(ObjectKind::Pipeline)) + "}";
    return s;
}

} // namespace stepmap::gpu
