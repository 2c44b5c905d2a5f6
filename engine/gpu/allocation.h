// Allocations: every Vulkan object the engine creates and every device memory allocation or
// mapping it makes goes through allocationFault first, so that a test can make any one of them fail
// as a real out-of-memory would (the out-of-memory fault hook), and every failure becomes the same
// one-line Error, of kind ErrorKind::OutOfMemory, naming what could not be allocated.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "core/error.h"

namespace stepmap::gpu {

// The fault hook for tests: the `nth` allocation from now on (1-based, every context's counted
// together) fails with VK_ERROR_OUT_OF_DEVICE_MEMORY before the real call is made; the ones after
// it succeed. 0 turns it off. $STEPMAP_FAULT_OOM=N sets it when the first context is created, so
// N counts from there.
void injectOutOfMemory(uint64_t nth);

// The allocations counted since the process started (the soak report's "allocations").
uint64_t allocationCount();

// One allocation as the trace records it: the call and what it is for, e.g. site
// "vkAllocateMemory (buffer)", what "memory for buffer voxelFlags" (the failure's message names
// `what`).
struct TracedAllocation {
    std::string site;
    std::string what;
};
// While `trace` is set (not null), every allocation is appended to it; nullptr stops. For tests
// that find every allocation of an operation and then fail each in turn.
void traceAllocations(std::vector<TracedAllocation>* trace);

// For the code that creates Vulkan objects: call just before the create or allocate call, and make
// that call only when this returns VK_SUCCESS. Returns VK_ERROR_OUT_OF_DEVICE_MEMORY when this
// allocation is the one the hook fails. `site` is a string literal naming the call.
VkResult allocationFault(const char* site, const std::string& what);

// The Error of a failed allocation: "out of GPU memory: cannot allocate <what> (<bytes> bytes):
// VK_ERROR_OUT_OF_DEVICE_MEMORY" ("out of host memory" for VK_ERROR_OUT_OF_HOST_MEMORY; no byte
// count when `bytes` is 0), of kind ErrorKind::OutOfMemory; a result that is not about memory
// gives "cannot allocate <what>: <result>" of kind ErrorKind::Other.
Error allocationError(const std::string& what, VkResult result, uint64_t bytes = 0);

} // namespace stepmap::gpu
