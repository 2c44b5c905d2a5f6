// VK_CHECK: for Vulkan calls that cannot fail in a correct program. On failure it prints the
// call, file, line and the VkResult's name, then aborts. Anything a user can cause goes through
// stepmap::Error instead (core/error.h).
#pragma once

#include <cstdio>
#include <cstdlib>

#include <vulkan/vulkan.h>

namespace stepmap::gpu {
const char* resultName(VkResult result);
[[noreturn]] void vkCheckFailed(const char* call, const char* file, int line, VkResult result);
} // namespace stepmap::gpu

#define VK_CHECK(call)                                                                                      \
    do {                                                                                                    \
        VkResult vkCheckResult_ = (call);                                                                   \
        if (vkCheckResult_ != VK_SUCCESS) ::stepmap::gpu::vkCheckFailed(#call, __FILE__, __LINE__, vkCheckResult_); \
    } while (0)
