#include "swapchain.h"

#include <algorithm>

#include "gpu/live_objects.h"
#include "gpu/vk_check.h"

namespace stepmap::viewer {

Expected<VkSurfaceFormatKHR> chooseSurfaceFormat(const gpu::Context& ctx) {
    uint32_t n = 0;
    VK_CHECK(vkGetPhysicalDeviceSurfaceFormatsKHR(ctx.physicalDevice, ctx.surface, &n, nullptr));
    std::vector<VkSurfaceFormatKHR> formats(n);
    VK_CHECK(vkGetPhysicalDeviceSurfaceFormatsKHR(ctx.physicalDevice, ctx.surface, &n, formats.data()));
    for (VkFormat want : {VK_FORMAT_B8G8R8A8_SRGB, VK_FORMAT_R8G8B8A8_SRGB}) {
        for (const VkSurfaceFormatKHR& f : formats) {
            if (f.format != want || f.colorSpace != VK_COLOR_SPACE_SRGB_NONLINEAR_KHR) continue;
            VkFormatProperties props;
            vkGetPhysicalDeviceFormatProperties(ctx.physicalDevice, f.format, &props);
            if (props.optimalTilingFeatures & VK_FORMAT_FEATURE_BLIT_DST_BIT) return f;
        }
    }
    return makeError(std::string("the window's surface on ") + ctx.properties.deviceName +
                     " offers no 8-bit sRGB format that can be a blit destination");
}

VkRenderPass createPanelRenderPass(const gpu::Context& ctx, VkFormat format) {
    VkAttachmentDescription colour{};
    colour.format = format;
    colour.samples = VK_SAMPLE_COUNT_1_BIT;
    colour.loadOp = VK_ATTACHMENT_LOAD_OP_LOAD;
    colour.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    colour.stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
    colour.stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    colour.initialLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
    colour.finalLayout = VK_IMAGE_LAYOUT_PRESENT_SRC_KHR;
    VkAttachmentReference ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
    VkSubpassDescription subpass{};
    subpass.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
    subpass.colorAttachmentCount = 1;
    subpass.pColorAttachments = &ref;
    // The blit (transfer write) must finish before the panel loads and blends over it.
    VkSubpassDependency dep{};
    dep.srcSubpass = VK_SUBPASS_EXTERNAL;
    dep.dstSubpass = 0;
    dep.srcStageMask = VK_PIPELINE_STAGE_TRANSFER_BIT;
    dep.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    dep.dstStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
    dep.dstAccessMask = VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
    VkRenderPassCreateInfo info{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
    info.attachmentCount = 1;
    info.pAttachments = &colour;
    info.subpassCount = 1;
    info.pSubpasses = &subpass;
    info.dependencyCount = 1;
    info.pDependencies = &dep;
    VkRenderPass pass = VK_NULL_HANDLE;
    VK_CHECK(vkCreateRenderPass(ctx.device, &info, nullptr, &pass));
    gpu::countCreated(gpu::ObjectKind::RenderPass);
    gpu::setName(ctx, VK_OBJECT_TYPE_RENDER_PASS, uint64_t(pass), "panel");
    return pass;
}

namespace {

void destroyImageObjects(const gpu::Context& ctx, Swapchain& sc) {
    gpu::countDestroyed(gpu::ObjectKind::Framebuffer, int64_t(sc.framebuffers.size()));
    gpu::countDestroyed(gpu::ObjectKind::ImageView, int64_t(sc.views.size()));
    gpu::countDestroyed(gpu::ObjectKind::Semaphore, int64_t(sc.renderDone.size()));
    gpu::countDestroyed(gpu::ObjectKind::SwapchainImage, int64_t(sc.images.size()));
    for (VkFramebuffer f : sc.framebuffers)
        vkDestroyFramebuffer(ctx.device, f, nullptr);
    for (VkImageView v : sc.views)
        vkDestroyImageView(ctx.device, v, nullptr);
    for (VkSemaphore s : sc.renderDone)
        vkDestroySemaphore(ctx.device, s, nullptr);
    sc.framebuffers.clear();
    sc.views.clear();
    sc.renderDone.clear();
    sc.images.clear();
}

VkPresentModeKHR pickPresentMode(const gpu::Context& ctx, bool vsync) {
    if (vsync) return VK_PRESENT_MODE_FIFO_KHR; // always supported
    uint32_t n = 0;
    VK_CHECK(vkGetPhysicalDeviceSurfacePresentModesKHR(ctx.physicalDevice, ctx.surface, &n, nullptr));
    std::vector<VkPresentModeKHR> modes(n);
    VK_CHECK(vkGetPhysicalDeviceSurfacePresentModesKHR(ctx.physicalDevice, ctx.surface, &n, modes.data()));
    for (VkPresentModeKHR want : {VK_PRESENT_MODE_MAILBOX_KHR, VK_PRESENT_MODE_IMMEDIATE_KHR})
        if (std::find(modes.begin(), modes.end(), want) != modes.end()) return want;
    return VK_PRESENT_MODE_FIFO_KHR;
}

} // namespace

const char* presentModeName(VkPresentModeKHR mode) {
    switch (mode) {
    case VK_PRESENT_MODE_FIFO_KHR:
        return "FIFO (vsync)";
    case VK_PRESENT_MODE_MAILBOX_KHR:
        return "mailbox";
    case VK_PRESENT_MODE_IMMEDIATE_KHR:
        return "immediate";
    case VK_PRESENT_MODE_FIFO_RELAXED_KHR:
        return "FIFO relaxed";
    default:
        return "other";
    }
}

Status createSwapchain(const gpu::Context& ctx, Swapchain& sc, VkExtent2D size, bool vsync,
                       VkSurfaceFormatKHR format, VkRenderPass renderPass) {
    vkDeviceWaitIdle(ctx.device);
    VkSurfaceCapabilitiesKHR caps;
    VkResult r = vkGetPhysicalDeviceSurfaceCapabilitiesKHR(ctx.physicalDevice, ctx.surface, &caps);
    if (r != VK_SUCCESS)
        return makeError(std::string("querying the window surface failed with ") + gpu::resultName(r));
    if (!(caps.supportedUsageFlags & VK_IMAGE_USAGE_TRANSFER_DST_BIT))
        return makeError("the window's swapchain images cannot be a transfer destination on this device");
    VkExtent2D extent = caps.currentExtent;
    if (extent.width == 0xFFFFFFFFu) {
        extent.width = std::clamp(size.width, caps.minImageExtent.width, caps.maxImageExtent.width);
        extent.height = std::clamp(size.height, caps.minImageExtent.height, caps.maxImageExtent.height);
    }
    uint32_t images = std::max(caps.minImageCount, 2u);
    if (caps.maxImageCount > 0)
        images = std::min(images + 1, caps.maxImageCount);
    else
        images += 1;

    VkSwapchainKHR old = sc.swapchain;
    destroyImageObjects(ctx, sc);
    sc.format = format;
    sc.extent = extent;
    sc.vsync = vsync;
    sc.presentMode = pickPresentMode(ctx, vsync);
    sc.minImageCount = std::max(caps.minImageCount, 2u);
    sc.canReadBack = (caps.supportedUsageFlags & VK_IMAGE_USAGE_TRANSFER_SRC_BIT) != 0;

    VkSwapchainCreateInfoKHR info{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
    info.surface = ctx.surface;
    info.minImageCount = images;
    info.imageFormat = format.format;
    info.imageColorSpace = format.colorSpace;
    info.imageExtent = extent;
    info.imageArrayLayers = 1;
    info.imageUsage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT |
                      (sc.canReadBack ? VK_IMAGE_USAGE_TRANSFER_SRC_BIT : 0);
    info.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
    info.preTransform = (caps.supportedTransforms & VK_SURFACE_TRANSFORM_IDENTITY_BIT_KHR)
                            ? VK_SURFACE_TRANSFORM_IDENTITY_BIT_KHR
                            : caps.currentTransform;
    info.compositeAlpha =
        (caps.supportedCompositeAlpha & VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR)
            ? VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR
            : VkCompositeAlphaFlagBitsKHR(caps.supportedCompositeAlpha & -caps.supportedCompositeAlpha);
    info.presentMode = sc.presentMode;
    info.clipped = VK_TRUE;
    info.oldSwapchain = old;
    r = vkCreateSwapchainKHR(ctx.device, &info, nullptr, &sc.swapchain);
    if (r == VK_SUCCESS) gpu::countCreated(gpu::ObjectKind::Swapchain);
    if (old) {
        vkDestroySwapchainKHR(ctx.device, old, nullptr);
        gpu::countDestroyed(gpu::ObjectKind::Swapchain);
    }
    if (r != VK_SUCCESS) {
        sc.swapchain = VK_NULL_HANDLE;
        return makeError(std::string("creating the window's swapchain failed with ") + gpu::resultName(r));
    }
    uint32_t n = 0;
    VK_CHECK(vkGetSwapchainImagesKHR(ctx.device, sc.swapchain, &n, nullptr));
    sc.images.resize(n);
    VK_CHECK(vkGetSwapchainImagesKHR(ctx.device, sc.swapchain, &n, sc.images.data()));
    gpu::countCreated(gpu::ObjectKind::SwapchainImage, n);
    for (uint32_t i = 0; i < n; ++i) {
        VkImageViewCreateInfo vi{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
        vi.image = sc.images[i];
        vi.viewType = VK_IMAGE_VIEW_TYPE_2D;
        vi.format = format.format;
        vi.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
        VkImageView view;
        VK_CHECK(vkCreateImageView(ctx.device, &vi, nullptr, &view));
        gpu::countCreated(gpu::ObjectKind::ImageView);
        sc.views.push_back(view);
        VkFramebufferCreateInfo fi{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
        fi.renderPass = renderPass;
        fi.attachmentCount = 1;
        fi.pAttachments = &view;
        fi.width = extent.width;
        fi.height = extent.height;
        fi.layers = 1;
        VkFramebuffer fb;
        VK_CHECK(vkCreateFramebuffer(ctx.device, &fi, nullptr, &fb));
        gpu::countCreated(gpu::ObjectKind::Framebuffer);
        sc.framebuffers.push_back(fb);
        VkSemaphoreCreateInfo si{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
        VkSemaphore sem;
        VK_CHECK(vkCreateSemaphore(ctx.device, &si, nullptr, &sem));
        gpu::countCreated(gpu::ObjectKind::Semaphore);
        sc.renderDone.push_back(sem);
        gpu::setName(ctx, VK_OBJECT_TYPE_IMAGE, uint64_t(sc.images[i]),
                     "swapchain image " + std::to_string(i));
    }
    return {};
}

void destroySwapchain(const gpu::Context& ctx, Swapchain& sc) {
    vkDeviceWaitIdle(ctx.device);
    destroyImageObjects(ctx, sc);
    if (sc.swapchain) {
        vkDestroySwapchainKHR(ctx.device, sc.swapchain, nullptr);
        gpu::countDestroyed(gpu::ObjectKind::Swapchain);
    }
    sc.swapchain = VK_NULL_HANDLE;
}

} // namespace stepmap::viewer
