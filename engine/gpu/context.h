// The Vulkan instance, the chosen physical device, one queue and the debug messenger.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <type_traits>
#include <vector>

#include <vulkan/vulkan.h>

#include "core/error.h"

namespace stepmap::gpu {

struct ContextOptions {
    // Pick the first device whose name contains this (case-insensitive); empty = automatic:
    // a discrete GPU, else an integrated one, else any other (lavapipe). $STEPMAP_DEVICE overrides
    // an empty value.
    std::string deviceSubstring;
    // Enable VK_LAYER_KHRONOS_validation and count its messages. Also on when $STEPMAP_VALIDATION=1.
    bool validation = false;
    // Synchronization validation (slower); also on when $STEPMAP_SYNC_VALIDATION=1.
    bool syncValidation = false;
    // Windowed programs: creates the window's surface once the instance exists (e.g. with
    // glfwCreateWindowSurface). When set, only devices with VK_KHR_swapchain and a graphics+compute
    // queue family that can present to that surface are usable, and the context owns the surface.
    // The window system's instance extensions go in createContext's `instanceExtensions`.
    std::function<VkResult(VkInstance, VkSurfaceKHR*)> createSurface;
};

struct Context {
    VkInstance instance = VK_NULL_HANDLE;
    VkDebugUtilsMessengerEXT messenger = VK_NULL_HANDLE;
    VkPhysicalDevice physicalDevice = VK_NULL_HANDLE;
    VkDevice device = VK_NULL_HANDLE;
    VkQueue queue = VK_NULL_HANDLE;
    uint32_t queueFamily = 0;
    VkCommandPool commandPool = VK_NULL_HANDLE;
    VkSurfaceKHR surface = VK_NULL_HANDLE; // only with ContextOptions::createSurface; the queue can present to it
    VkPhysicalDeviceProperties properties{};
    VkPhysicalDeviceMemoryProperties memoryProperties{};
    uint64_t deviceMemoryBytes = 0; // size of the largest device-local heap
    bool validation = false;
    bool debugUtils = false;
    bool hasTimestamps = false;
    bool memoryBudget = false; // VK_EXT_memory_budget is enabled (gpu/live_objects.h: memoryBudget)
    // A wait saw VK_ERROR_DEVICE_LOST (or the fault hook made one): every later wait fails at once,
    // and the only way on is a new context (deviceLost).
    mutable bool lost = false;
    PFN_vkCmdPushDescriptorSetKHR cmdPushDescriptorSet = nullptr;
    PFN_vkCmdPipelineBarrier2 cmdPipelineBarrier2 = nullptr;
    PFN_vkSetDebugUtilsObjectNameEXT setObjectName = nullptr;
    PFN_vkCmdBeginDebugUtilsLabelEXT cmdBeginLabel = nullptr;
    PFN_vkCmdEndDebugUtilsLabelEXT cmdEndLabel = nullptr;
};

// Create the instance and device. When no device is usable, the error lists every device found
// and why each was rejected (API version, missing extension or feature, no compute queue).
// Instance extensions the window system needs (e.g. from GLFW) can be added in `instanceExtensions`;
// with `needSwapchain` (implied by ContextOptions::createSurface) the chosen device must also support
// VK_KHR_swapchain, which is then enabled.
Expected<Context*> createContext(const ContextOptions& options, const std::vector<const char*>& instanceExtensions = {},
                                 bool needSwapchain = false);
void destroyContext(Context* context);

// Validation messages (warnings and errors) seen since the context was created; tests assert 0.
uint32_t validationMessageCount();
// The last few messages, for test failure output.
std::string validationMessages();

// Name an object for debuggers and validation messages.
void setName(const Context& context, VkObjectType type, uint64_t handle, const std::string& name);

// Record and submit a one-off command buffer, then wait for it (at most timeoutSeconds). A lost
// device or a timeout is an Error, so tools can report it and exit cleanly.
Status submitAndWaitImpl(const Context& context, void (*record)(VkCommandBuffer, void*), void* user,
                         double timeoutSeconds);

template <class F> Status submitAndWait(const Context& context, F&& record, double timeoutSeconds = 120.0) {
    return submitAndWaitImpl(
        context, [](VkCommandBuffer cmd, void* user) { (*static_cast<std::remove_reference_t<F>*>(user))(cmd); },
        static_cast<void*>(&record), timeoutSeconds);
}

// A primary command buffer from the context's pool, and a fence (unsignalled unless `signalled`),
// named `name` and counted (gpu/live_objects.h); an Error naming them when they cannot be had
// (gpu/allocation.h). The free and destroy functions do nothing for null and set it to null.
Expected<VkCommandBuffer> allocateCommandBuffer(const Context& context, const std::string& name);
void freeCommandBuffer(const Context& context, VkCommandBuffer& cmd);
Expected<VkFence> createFence(const Context& context, const std::string& name, bool signalled = false);
void destroyFence(const Context& context, VkFence& fence);

// Wait for a fence; a lost device or a timeout becomes an Error naming `what`.
Status waitForFence(const Context& context, VkFence fence, double timeoutSeconds, const char* what);

// Whether the context's device was lost (a wait returned VK_ERROR_DEVICE_LOST, or the fault hook
// said so). Its objects may still be destroyed; a program that goes on makes a new context.
bool deviceLost(const Context& context);
// Marks the context lost when a call on its queue or swapchain (vkQueueSubmit, vkQueuePresentKHR,
// vkAcquireNextImageKHR) returned VK_ERROR_DEVICE_LOST; returns `result`.
VkResult noteDeviceLost(const Context& context, VkResult result);

// The fault hook for tests: the `nth` fence wait from now on (1-based, every context's counted
// together) reports VK_ERROR_DEVICE_LOST, and so does every later wait on that context; contexts
// made afterwards are healthy. 0 turns it off. $STEPMAP_FAULT_DEVICE_LOST=N sets it when the
// first context is created. The GPU work itself still runs, so everything stays valid to destroy.
void injectDeviceLost(uint64_t nth);

} // namespace stepmap::gpu
