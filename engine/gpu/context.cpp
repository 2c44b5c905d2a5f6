#include "gpu/context.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>

#include "gpu/allocation.h"
#include "gpu/live_objects.h"
#include "gpu/vk_check.h"

namespace stepmap::gpu {

const char* resultName(VkResult r) {
    switch (r) {
#define NAME(x) case x: return #x;
        NAME(VK_SUCCESS) NAME(VK_NOT_READY) NAME(VK_TIMEOUT) NAME(VK_EVENT_SET) NAME(VK_EVENT_RESET)
        NAME(VK_INCOMPLETE) NAME(VK_ERROR_OUT_OF_HOST_MEMORY) NAME(VK_ERROR_OUT_OF_DEVICE_MEMORY)
        NAME(VK_ERROR_INITIALIZATION_FAILED) NAME(VK_ERROR_DEVICE_LOST) NAME(VK_ERROR_MEMORY_MAP_FAILED)
        NAME(VK_ERROR_LAYER_NOT_PRESENT) NAME(VK_ERROR_EXTENSION_NOT_PRESENT) NAME(VK_ERROR_FEATURE_NOT_PRESENT)
        NAME(VK_ERROR_INCOMPATIBLE_DRIVER) NAME(VK_ERROR_TOO_MANY_OBJECTS) NAME(VK_ERROR_FORMAT_NOT_SUPPORTED)
        NAME(VK_ERROR_FRAGMENTED_POOL) NAME(VK_ERROR_OUT_OF_POOL_MEMORY) NAME(VK_ERROR_SURFACE_LOST_KHR)
        NAME(VK_ERROR_NATIVE_WINDOW_IN_USE_KHR) NAME(VK_SUBOPTIMAL_KHR) NAME(VK_ERROR_OUT_OF_DATE_KHR)
#undef NAME
    default: return "VK_ERROR_(unknown)";
    }
}

void vkCheckFailed(const char* call, const char* file, int line, VkResult result) {
    std::fprintf(stderr, "stepmap: Vulkan call failed: %s returned %s (%s:%d)\n", call, resultName(result), file, line);
    std::fflush(stderr);
    std::abort();
}

namespace {

std::atomic<uint32_t> gValidationCount{0};
std::atomic<uint64_t> gWaitsUntilLost{0}; // the fault hook: 0 off, else waits left until the lost one
std::once_flag gFaultFromEnvironment;
std::mutex gValidationMutex;
std::string gValidationLog;

bool envFlag(const char* name) {
    const char* v = std::getenv(name);
    return v && *v && std::strcmp(v, "0") != 0;
}

VKAPI_ATTR VkBool32 VKAPI_CALL debugCallback(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                             VkDebugUtilsMessageTypeFlagsEXT, const VkDebugUtilsMessengerCallbackDataEXT* data,
                                             void*) {
    if (severity < VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT) return VK_FALSE;
    gValidationCount.fetch_add(1);
    const char* msg = data && data->pMessage ? data->pMessage : "(no message)";
    std::fprintf(stderr, "stepmap: validation: %s\n", msg);
    std::lock_guard<std::mutex> lock(gValidationMutex);
    gValidationLog += msg;
    gValidationLog += "\n";
    if (gValidationLog.size() > 16384) gValidationLog.erase(0, gValidationLog.size() - 16384);
    return VK_FALSE;
}

bool hasLayer(const char* name) {
    uint32_t n = 0;
    vkEnumerateInstanceLayerProperties(&n, nullptr);
    std::vector<VkLayerProperties> layers(n);
    vkEnumerateInstanceLayerProperties(&n, layers.data());
    for (auto& l : layers)
        if (std::strcmp(l.layerName, name) == 0) return true;
    return false;
}

bool hasInstanceExtension(const char* name) {
    uint32_t n = 0;
    vkEnumerateInstanceExtensionProperties(nullptr, &n, nullptr);
    std::vector<VkExtensionProperties> exts(n);
    vkEnumerateInstanceExtensionProperties(nullptr, &n, exts.data());
    for (auto& e : exts)
        if (std::strcmp(e.extensionName, name) == 0) return true;
    return false;
}

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return s;
}

const char* typeName(VkPhysicalDeviceType t) {
    switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return "discrete GPU";
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return "integrated GPU";
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return "virtual GPU";
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return "CPU";
    default: return "other";
    }
}

int typeRank(VkPhysicalDeviceType t) {
    switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return 0;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return 1;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return 2;
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return 3;
    default: return 4;
    }
}

struct Candidate {
    VkPhysicalDevice device;
    VkPhysicalDeviceProperties props;
    uint32_t queueFamily;
};

// Why `pd` cannot run stepmap, or "" if it can.
std::string rejectReason(VkPhysicalDevice pd, const VkPhysicalDeviceProperties& props, bool needSwapchain,
                         VkSurfaceKHR surface, uint32_t& queueFamily) {
    if (VK_API_VERSION_MINOR(props.apiVersion) < 3 && VK_API_VERSION_MAJOR(props.apiVersion) == 1)
        return "supports Vulkan " + std::to_string(VK_API_VERSION_MAJOR(props.apiVersion)) + "." +
               std::to_string(VK_API_VERSION_MINOR(props.apiVersion)) +
               ", needs 1.3 (dynamic rendering and synchronization2)";
    uint32_t n = 0;
    vkEnumerateDeviceExtensionProperties(pd, nullptr, &n, nullptr);
    std::vector<VkExtensionProperties> exts(n);
    vkEnumerateDeviceExtensionProperties(pd, nullptr, &n, exts.data());
    auto has = [&](const char* name) {
        for (auto& e : exts)
            if (std::strcmp(e.extensionName, name) == 0) return true;
        return false;
    };
    if (!has(VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME)) return "lacks " VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME;
    if (needSwapchain && !has(VK_KHR_SWAPCHAIN_EXTENSION_NAME)) return "lacks " VK_KHR_SWAPCHAIN_EXTENSION_NAME;

    VkPhysicalDeviceVulkan13Features v13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
    VkPhysicalDeviceVulkan12Features v12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES, &v13};
    VkPhysicalDeviceFeatures2 features{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &v12};
    vkGetPhysicalDeviceFeatures2(pd, &features);
    if (!v13.synchronization2) return "lacks the synchronization2 feature";
    if (!features.features.shaderInt64) return "lacks the shaderInt64 feature";
    if (!v12.shaderBufferInt64Atomics) return "lacks the shaderBufferInt64Atomics feature (64-bit light sums)";
    if (!v13.dynamicRendering) return "lacks the dynamicRendering feature";
    if (!features.features.fragmentStoresAndAtomics) return "lacks fragmentStoresAndAtomics";

    uint32_t qn = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(pd, &qn, nullptr);
    std::vector<VkQueueFamilyProperties> qs(qn);
    vkGetPhysicalDeviceQueueFamilyProperties(pd, &qn, qs.data());
    bool computeGraphics = false;
    for (uint32_t i = 0; i < qn; ++i) {
        VkQueueFlags want = VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT;
        if ((qs[i].queueFlags & want) != want) continue;
        computeGraphics = true;
        VkBool32 present = VK_TRUE;
        if (surface && vkGetPhysicalDeviceSurfaceSupportKHR(pd, i, surface, &present) != VK_SUCCESS) present = VK_FALSE;
        if (present) {
            queueFamily = i;
            return "";
        }
    }
    if (computeGraphics) return "cannot present to the window (no graphics+compute queue family supports its surface)";
    return "has no queue family with both graphics and compute";
}

} // namespace

uint32_t validationMessageCount() { return gValidationCount.load(); }

std::string validationMessages() {
    std::lock_guard<std::mutex> lock(gValidationMutex);
    return gValidationLog;
}

void setName(const Context& context, VkObjectType type, uint64_t handle, const std::string& name) {
    if (!context.setObjectName || handle == 0) return;
    VkDebugUtilsObjectNameInfoEXT info{VK_STRUCTURE_TYPE_DEBUG_UTILS_OBJECT_NAME_INFO_EXT};
    info.objectType = type;
    info.objectHandle = handle;
    info.pObjectName = name.c_str();
    context.setObjectName(context.device, &info);
}

void injectDeviceLost(uint64_t nth) { gWaitsUntilLost.store(nth); }

bool deviceLost(const Context& context) { return context.lost; }

VkResult noteDeviceLost(const Context& context, VkResult result) {
    if (result == VK_ERROR_DEVICE_LOST) context.lost = true;
    return result;
}

Expected<Context*> createContext(const ContextOptions& options, const std::vector<const char*>& instanceExtensions,
                                 bool needSwapchain) {
    std::call_once(gFaultFromEnvironment, [] {
        if (const char* n = std::getenv("STEPMAP_FAULT_DEVICE_LOST"); n && *n) injectDeviceLost(std::strtoull(n, nullptr, 10));
        if (const char* n = std::getenv("STEPMAP_FAULT_OOM"); n && *n) injectOutOfMemory(std::strtoull(n, nullptr, 10));
    });
    auto* ctx = new Context();
    bool wantValidation = options.validation || envFlag("STEPMAP_VALIDATION");
    bool wantSync = options.syncValidation || envFlag("STEPMAP_SYNC_VALIDATION");
    if (wantValidation && !hasLayer("VK_LAYER_KHRONOS_validation")) {
        delete ctx;
        return makeError("validation was requested but VK_LAYER_KHRONOS_validation is not installed "
                         "(Debian: apt-get install vulkan-validationlayers)");
    }
    ctx->debugUtils = hasInstanceExtension(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);

    VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
    app.pApplicationName = "stepmap";
    app.pEngineName = "stepmap";
    app.apiVersion = VK_API_VERSION_1_3;

    std::vector<const char*> exts = instanceExtensions;
    if (ctx->debugUtils) exts.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    std::vector<const char*> layers;
    if (wantValidation) layers.push_back("VK_LAYER_KHRONOS_validation");

    VkValidationFeatureEnableEXT syncEnable = VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT;
    VkValidationFeaturesEXT validationFeatures{VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT};
    validationFeatures.enabledValidationFeatureCount = 1;
    validationFeatures.pEnabledValidationFeatures = &syncEnable;

    VkDebugUtilsMessengerCreateInfoEXT messengerInfo{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
    messengerInfo.messageSeverity =
        VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
    messengerInfo.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                                VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                                VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
    messengerInfo.pfnUserCallback = debugCallback;
    if (wantSync) messengerInfo.pNext = &validationFeatures;

    VkInstanceCreateInfo ici{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    ici.pApplicationInfo = &app;
    ici.enabledExtensionCount = uint32_t(exts.size());
    ici.ppEnabledExtensionNames = exts.data();
    ici.enabledLayerCount = uint32_t(layers.size());
    ici.ppEnabledLayerNames = layers.data();
    if (wantValidation && ctx->debugUtils) ici.pNext = &messengerInfo;
    VkResult r = vkCreateInstance(&ici, nullptr, &ctx->instance);
    if (r != VK_SUCCESS) {
        delete ctx;
        return makeError(std::string("no Vulkan: vkCreateInstance failed with ") + resultName(r) +
                         " (is a Vulkan driver installed? On Debian: apt-get install mesa-vulkan-drivers)");
    }
    ctx->validation = wantValidation;
    if (options.createSurface) {
        needSwapchain = true;
        r = options.createSurface(ctx->instance, &ctx->surface);
        if (r != VK_SUCCESS) {
            ctx->surface = VK_NULL_HANDLE;
            destroyContext(ctx);
            return makeError(std::string("could not create a Vulkan surface for the window: ") + resultName(r));
        }
    }
    if (wantValidation && ctx->debugUtils) {
        auto create = (PFN_vkCreateDebugUtilsMessengerEXT)vkGetInstanceProcAddr(ctx->instance, "vkCreateDebugUtilsMessengerEXT");
        messengerInfo.pNext = nullptr;
        if (create) VK_CHECK(create(ctx->instance, &messengerInfo, nullptr, &ctx->messenger));
    }

    uint32_t count = 0;
    vkEnumeratePhysicalDevices(ctx->instance, &count, nullptr);
    std::vector<VkPhysicalDevice> devices(count);
    vkEnumeratePhysicalDevices(ctx->instance, &count, devices.data());

    std::string wanted = options.deviceSubstring;
    if (wanted.empty())
        if (const char* env = std::getenv("STEPMAP_DEVICE")) wanted = env;
    wanted = lower(wanted);

    std::vector<Candidate> usable;
    std::string report;
    for (VkPhysicalDevice pd : devices) {
        VkPhysicalDeviceProperties props;
        vkGetPhysicalDeviceProperties(pd, &props);
        uint32_t family = 0;
        std::string why = rejectReason(pd, props, needSwapchain, ctx->surface, family);
        if (why.empty() && !wanted.empty() && lower(props.deviceName).find(wanted) == std::string::npos)
            why = "name does not contain \"" + wanted + "\" (--device / STEPMAP_DEVICE)";
        report += std::string(report.empty() ? " " : "; ") + props.deviceName + " (" + typeName(props.deviceType) +
                  "): " + (why.empty() ? "usable" : why);
        if (why.empty()) usable.push_back({pd, props, family});
    }
    if (usable.empty()) {
        destroyContext(ctx);
        if (devices.empty())
            return makeError("no Vulkan device found (on a machine without a GPU, install Mesa's lavapipe: "
                             "apt-get install mesa-vulkan-drivers)");
        return makeError("no usable Vulkan device; found" + report);
    }
    std::stable_sort(usable.begin(), usable.end(), [](const Candidate& a, const Candidate& b) {
        return typeRank(a.props.deviceType) < typeRank(b.props.deviceType);
    });
    const Candidate& pick = usable.front();
    ctx->physicalDevice = pick.device;
    ctx->properties = pick.props;
    ctx->queueFamily = pick.queueFamily;
    vkGetPhysicalDeviceMemoryProperties(pick.device, &ctx->memoryProperties);
    for (uint32_t i = 0; i < ctx->memoryProperties.memoryHeapCount; ++i)
        if (ctx->memoryProperties.memoryHeaps[i].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT)
            ctx->deviceMemoryBytes = std::max<uint64_t>(ctx->deviceMemoryBytes, ctx->memoryProperties.memoryHeaps[i].size);

    uint32_t qn = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(pick.device, &qn, nullptr);
    std::vector<VkQueueFamilyProperties> qs(qn);
    vkGetPhysicalDeviceQueueFamilyProperties(pick.device, &qn, qs.data());
    ctx->hasTimestamps = pick.props.limits.timestampComputeAndGraphics && qs[pick.queueFamily].timestampValidBits > 0;

    float priority = 1.0f;
    VkDeviceQueueCreateInfo qci{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    qci.queueFamilyIndex = pick.queueFamily;
    qci.queueCount = 1;
    qci.pQueuePriorities = &priority;

    std::vector<const char*> deviceExts = {VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME};
    if (needSwapchain) deviceExts.push_back(VK_KHR_SWAPCHAIN_EXTENSION_NAME);
    {
        uint32_t n = 0;
        vkEnumerateDeviceExtensionProperties(pick.device, nullptr, &n, nullptr);
        std::vector<VkExtensionProperties> available(n);
        vkEnumerateDeviceExtensionProperties(pick.device, nullptr, &n, available.data());
        for (const VkExtensionProperties& e : available)
            if (std::strcmp(e.extensionName, VK_EXT_MEMORY_BUDGET_EXTENSION_NAME) == 0) ctx->memoryBudget = true;
        if (ctx->memoryBudget) deviceExts.push_back(VK_EXT_MEMORY_BUDGET_EXTENSION_NAME);
    }

    VkPhysicalDeviceVulkan13Features v13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
    v13.synchronization2 = VK_TRUE;
    v13.dynamicRendering = VK_TRUE;
    VkPhysicalDeviceVulkan12Features v12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES, &v13};
    v12.shaderBufferInt64Atomics = VK_TRUE;
    VkPhysicalDeviceFeatures2 features{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &v12};
    features.features.fragmentStoresAndAtomics = VK_TRUE;
    features.features.shaderInt64 = VK_TRUE;

    VkDeviceCreateInfo dci{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO, &features};
    dci.queueCreateInfoCount = 1;
    dci.pQueueCreateInfos = &qci;
    dci.enabledExtensionCount = uint32_t(deviceExts.size());
    dci.ppEnabledExtensionNames = deviceExts.data();
    r = vkCreateDevice(pick.device, &dci, nullptr, &ctx->device);
    if (r != VK_SUCCESS) {
        std::string name = pick.props.deviceName;
        destroyContext(ctx);
        return makeError("could not create a Vulkan device on " + name + ": " + resultName(r));
    }
    vkGetDeviceQueue(ctx->device, pick.queueFamily, 0, &ctx->queue);

    ctx->cmdPushDescriptorSet = (PFN_vkCmdPushDescriptorSetKHR)vkGetDeviceProcAddr(ctx->device, "vkCmdPushDescriptorSetKHR");
    ctx->cmdPipelineBarrier2 = (PFN_vkCmdPipelineBarrier2)vkGetDeviceProcAddr(ctx->device, "vkCmdPipelineBarrier2");
    if (ctx->debugUtils) {
        ctx->setObjectName = (PFN_vkSetDebugUtilsObjectNameEXT)vkGetInstanceProcAddr(ctx->instance, "vkSetDebugUtilsObjectNameEXT");
        ctx->cmdBeginLabel = (PFN_vkCmdBeginDebugUtilsLabelEXT)vkGetInstanceProcAddr(ctx->instance, "vkCmdBeginDebugUtilsLabelEXT");
        ctx->cmdEndLabel = (PFN_vkCmdEndDebugUtilsLabelEXT)vkGetInstanceProcAddr(ctx->instance, "vkCmdEndDebugUtilsLabelEXT");
    }

    VkCommandPoolCreateInfo pci{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    pci.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    pci.queueFamilyIndex = pick.queueFamily;
    r = allocationFault("vkCreateCommandPool", "command pool");
    if (r == VK_SUCCESS) r = vkCreateCommandPool(ctx->device, &pci, nullptr, &ctx->commandPool);
    if (r != VK_SUCCESS) {
        ctx->commandPool = VK_NULL_HANDLE;
        destroyContext(ctx);
        return allocationError("command pool", r);
    }
    return ctx;
}

void destroyContext(Context* ctx) {
    if (!ctx) return;
    if (ctx->device) {
        vkDeviceWaitIdle(ctx->device);
        if (ctx->commandPool) vkDestroyCommandPool(ctx->device, ctx->commandPool, nullptr);
        vkDestroyDevice(ctx->device, nullptr);
    }
    if (ctx->surface) vkDestroySurfaceKHR(ctx->instance, ctx->surface, nullptr);
    if (ctx->messenger) {
        auto destroy = (PFN_vkDestroyDebugUtilsMessengerEXT)vkGetInstanceProcAddr(ctx->instance, "vkDestroyDebugUtilsMessengerEXT");
        if (destroy) destroy(ctx->instance, ctx->messenger, nullptr);
    }
    if (ctx->instance) vkDestroyInstance(ctx->instance, nullptr);
    delete ctx;
}

Status waitForFence(const Context& context, VkFence fence, double timeoutSeconds, const char* what) {
    VkResult r = vkWaitForFences(context.device, 1, &fence, VK_TRUE, uint64_t(timeoutSeconds * 1e9));
    // The fault hook, after the real wait (so that nothing the faked loss abandons is still in use
    // when it is destroyed): count this wait down, and the one that reaches zero is a lost device.
    if (context.lost) r = VK_ERROR_DEVICE_LOST;
    for (uint64_t left = gWaitsUntilLost.load(); left > 0 && r != VK_ERROR_DEVICE_LOST;)
        if (gWaitsUntilLost.compare_exchange_weak(left, left - 1)) {
            if (left == 1) r = VK_ERROR_DEVICE_LOST;
            break;
        }
    if (r == VK_ERROR_DEVICE_LOST) context.lost = true;
    if (r == VK_TIMEOUT) {
        char seconds[32];
        std::snprintf(seconds, sizeof seconds, "%g", timeoutSeconds);
        return makeError(std::string(what) + ": the GPU did not finish within " + seconds + " s");
    }
    if (r == VK_ERROR_DEVICE_LOST) return makeError(std::string(what) + ": the Vulkan device was lost");
    if (r != VK_SUCCESS) return makeError(std::string(what) + ": waiting for the GPU failed with " + resultName(r));
    return {};
}

Expected<VkCommandBuffer> allocateCommandBuffer(const Context& context, const std::string& name) {
    VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    ai.commandPool = context.commandPool;
    ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    ai.commandBufferCount = 1;
    VkCommandBuffer cmd = VK_NULL_HANDLE;
    VkResult r = allocationFault("vkAllocateCommandBuffers", "command buffer " + name);
    if (r == VK_SUCCESS) r = vkAllocateCommandBuffers(context.device, &ai, &cmd);
    if (r != VK_SUCCESS) return allocationError("command buffer " + name, r);
    countCreated(ObjectKind::CommandBuffer);
    setName(context, VK_OBJECT_TYPE_COMMAND_BUFFER, uint64_t(cmd), name);
    return cmd;
}

void freeCommandBuffer(const Context& context, VkCommandBuffer& cmd) {
    if (cmd) {
        vkFreeCommandBuffers(context.device, context.commandPool, 1, &cmd);
        countDestroyed(ObjectKind::CommandBuffer);
    }
    cmd = VK_NULL_HANDLE;
}

Expected<VkFence> createFence(const Context& context, const std::string& name, bool signalled) {
    VkFenceCreateInfo fci{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    if (signalled) fci.flags = VK_FENCE_CREATE_SIGNALED_BIT;
    VkFence fence = VK_NULL_HANDLE;
    VkResult r = allocationFault("vkCreateFence", "fence " + name);
    if (r == VK_SUCCESS) r = vkCreateFence(context.device, &fci, nullptr, &fence);
    if (r != VK_SUCCESS) return allocationError("fence " + name, r);
    countCreated(ObjectKind::Fence);
    setName(context, VK_OBJECT_TYPE_FENCE, uint64_t(fence), name);
    return fence;
}

void destroyFence(const Context& context, VkFence& fence) {
    if (fence) {
        vkDestroyFence(context.device, fence, nullptr);
        countDestroyed(ObjectKind::Fence);
    }
    fence = VK_NULL_HANDLE;
}

Status submitAndWaitImpl(const Context& context, void (*record)(VkCommandBuffer, void*), void* user, double timeoutSeconds) {
    auto allocated = allocateCommandBuffer(context, "one-off submit");
    if (!allocated) return allocated.error();
    VkCommandBuffer cmd = *allocated;
    auto created = createFence(context, "one-off submit");
    if (!created) {
        freeCommandBuffer(context, cmd);
        return created.error();
    }
    VkFence fence = *created;
    VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    VK_CHECK(vkBeginCommandBuffer(cmd, &bi));
    record(cmd, user);
    VK_CHECK(vkEndCommandBuffer(cmd));
    VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    si.commandBufferCount = 1;
    si.pCommandBuffers = &cmd;
    Status status;
    VkResult r = noteDeviceLost(context, vkQueueSubmit(context.queue, 1, &si, fence));
    if (r == VK_ERROR_DEVICE_LOST) status = makeError("submitting GPU work: the Vulkan device was lost");
    else if (r != VK_SUCCESS) status = makeError(std::string("submitting GPU work failed with ") + resultName(r));
    else status = waitForFence(context, fence, timeoutSeconds, "GPU work");
    destroyFence(context, fence);
    // After a failure the command buffer may still be pending; destroying the pool frees it.
    if (status.ok()) freeCommandBuffer(context, cmd);
    return status;
}

} // namespace stepmap::gpu
