#include "gpu/allocation.h"

#include <atomic>
#include <mutex>

#include "gpu/vk_check.h"

namespace stepmap::gpu {

namespace {

std::atomic<uint64_t> gAllocations{0};
std::atomic<uint64_t> gFailAt{0}; // the count of the allocation that fails; 0: none
std::mutex gTraceMutex;
std::vector<TracedAllocation>* gTrace = nullptr;

} // namespace

void injectOutOfMemory(uint64_t nth) { gFailAt.store(nth ? gAllocations.load() + nth : 0); }

uint64_t allocationCount() { return gAllocations.load(); }

void traceAllocations(std::vector<TracedAllocation>* trace) {
    std::lock_guard<std::mutex> lock(gTraceMutex);
    gTrace = trace;
}

VkResult allocationFault(const char* site, const std::string& what) {
    const uint64_t n = gAllocations.fetch_add(1) + 1;
    {
        std::lock_guard<std::mutex> lock(gTraceMutex);
        if (gTrace) gTrace->push_back({site, what});
    }
    uint64_t failAt = n;
    if (gFailAt.compare_exchange_strong(failAt, 0)) return VK_ERROR_OUT_OF_DEVICE_MEMORY;
    return VK_SUCCESS;
}

Error allocationError(const std::string& what, VkResult result, uint64_t bytes) {
    const bool host = result == VK_ERROR_OUT_OF_HOST_MEMORY;
    const bool memory = host || result == VK_ERROR_OUT_OF_DEVICE_MEMORY || result == VK_ERROR_OUT_OF_POOL_MEMORY ||
                        result == VK_ERROR_FRAGMENTED_POOL || result == VK_ERROR_MEMORY_MAP_FAILED ||
                        result == VK_ERROR_TOO_MANY_OBJECTS;
    std::string message = memory ? (host ? "out of host memory: " : "out of GPU memory: ") : "";
    message += "cannot allocate " + what;
    if (bytes) message += " (" + std::to_string(bytes) + " bytes)";
    message += std::string(": ") + resultName(result);
    return Error{std::move(message), memory ? ErrorKind::OutOfMemory : ErrorKind::Other};
}

} // namespace stepmap::gpu
