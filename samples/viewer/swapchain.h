// The window's swapchain: images the viewer blits the renderer's image into and draws the panel on.
#pragma once

#include <vector>

#include <vulkan/vulkan.h>

#include "core/error.h"
#include "gpu/context.h"

namespace stepmap::viewer {

struct Swapchain {
    VkSwapchainKHR swapchain = VK_NULL_HANDLE;
    VkSurfaceFormatKHR format{};
    VkExtent2D extent{};
    VkPresentModeKHR presentMode = VK_PRESENT_MODE_FIFO_KHR;
    uint32_t minImageCount = 2;
    bool vsync = true;
    bool canReadBack = false; // images can be a transfer source (screenshots)
    std::vector<VkImage> images;
    std::vector<VkImageView> views;
    std::vector<VkFramebuffer> framebuffers;
    std::vector<VkSemaphore> renderDone; // one per image: the submit that drew it signals, present waits
};

// An sRGB 8-bit format of ctx.surface that can be a blit destination (the renderer's linear image is
// blitted in, so the blit does the sRGB encoding), or an error naming what is missing.
Expected<VkSurfaceFormatKHR> chooseSurfaceFormat(const gpu::Context& ctx);

// The render pass the panel is drawn with: it loads the blitted image (transfer destination layout)
// and leaves it ready to present.
VkRenderPass createPanelRenderPass(const gpu::Context& ctx, VkFormat format);

// Create or recreate (passing the old one in `sc`) for a framebuffer of `size`. vsync picks FIFO;
// without it MAILBOX, else IMMEDIATE, else FIFO. Waits for the device to be idle first.
Status createSwapchain(const gpu::Context& ctx, Swapchain& sc, VkExtent2D size, bool vsync,
                       VkSurfaceFormatKHR format, VkRenderPass renderPass);
void destroySwapchain(const gpu::Context& ctx, Swapchain& sc);

const char* presentModeName(VkPresentModeKHR mode);

} // namespace stepmap::viewer
