#include "frame_record.h"

#include <algorithm>
#include <cmath>

#include <imgui.h>
#include <imgui_impl_vulkan.h>

#include "gpu/live_objects.h"
#include "gpu/pipeline.h"
#include "gpu/vk_check.h"
#include "passes/draw.h"
#include "render/image_io.h"

namespace stepmap::viewer {

ViewRect fitImage(glm::ivec2 image, glm::ivec2 window) {
    ViewRect r;
    if (image.x <= 0 || image.y <= 0) return r;
    double scale = std::min(double(window.x) / image.x, double(window.y) / image.y);
    r.size = glm::ivec2(std::max(1, int(std::lround(image.x * scale))),
                        std::max(1, int(std::lround(image.y * scale))));
    r.origin = (window - r.size) / 2;
    return r;
}

Status createFrameRecorder(const gpu::Context& ctx, FrameRecorder& r) {
    VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    ai.commandPool = ctx.commandPool;
    ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    ai.commandBufferCount = 1;
    VK_CHECK(vkAllocateCommandBuffers(ctx.device, &ai, &r.cmd));
    gpu::countCreated(gpu::ObjectKind::CommandBuffer);
    VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    VK_CHECK(vkCreateFence(ctx.device, &fi, nullptr, &r.fence));
    gpu::countCreated(gpu::ObjectKind::Fence);
    VkSemaphoreCreateInfo si{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
    VK_CHECK(vkCreateSemaphore(ctx.device, &si, nullptr, &r.imageAcquired));
    gpu::countCreated(gpu::ObjectKind::Semaphore);
    gpu::setName(ctx, VK_OBJECT_TYPE_SEMAPHORE, uint64_t(r.imageAcquired), "imageAcquired");
    return {};
}

void destroyFrameRecorder(const gpu::Context& ctx, FrameRecorder& r) {
    if (!ctx.device) return;
    vkDeviceWaitIdle(ctx.device);
    gpu::destroyBuffer(ctx, r.screenshot);
    if (r.imageAcquired) {
        vkDestroySemaphore(ctx.device, r.imageAcquired, nullptr);
        gpu::countDestroyed(gpu::ObjectKind::Semaphore);
    }
    if (r.fence) {
        vkDestroyFence(ctx.device, r.fence, nullptr);
        gpu::countDestroyed(gpu::ObjectKind::Fence);
    }
    if (r.cmd) {
        vkFreeCommandBuffers(ctx.device, ctx.commandPool, 1, &r.cmd);
        gpu::countDestroyed(gpu::ObjectKind::CommandBuffer);
    }
    r = {};
}

Status stageImage(const gpu::Context& ctx, ImageUpload& u, const Renderer& renderer) {
    const glm::ivec2 size = renderer.imageSize();
    const VkDeviceSize bytes = VkDeviceSize(size.x) * VkDeviceSize(size.y) * 4 * sizeof(uint16_t);
    if (u.size != size || !u.staging.mapped) {
        destroyImageUpload(ctx, u);
        auto b = gpu::createBuffer(ctx, bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, gpu::MemoryKind::HostVisible,
                                   "frame from another device");
        if (!b) return b.error();
        u.staging = *b;
        auto image = gpu::createImage(ctx, {uint32_t(size.x), uint32_t(size.y)}, passes::kColourFormat,
                                      // (sampled: gpu::createImage makes a view, which needs a usage that views have)
                                      VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT |
                                          VK_IMAGE_USAGE_SAMPLED_BIT,
                                      VK_IMAGE_ASPECT_COLOR_BIT, VK_SAMPLE_COUNT_1_BIT, "frame from another device");
        if (!image) {
            destroyImageUpload(ctx, u);
            return image.error();
        }
        u.image = *image;
        u.size = size;
    }
    return renderer.readImageHalf(static_cast<uint16_t*>(u.staging.mapped), size_t(bytes / sizeof(uint16_t)));
}

void destroyImageUpload(const gpu::Context& ctx, ImageUpload& u) {
    if (!ctx.device) return;
    if (u.staging.buffer || u.image.image) vkDeviceWaitIdle(ctx.device);
    gpu::destroyBuffer(ctx, u.staging);
    gpu::destroyImage(ctx, u.image);
    u = {};
}

namespace {

// The swapchain image's layout changes. The app owns these images, outside the renderer's frame
// graph, so its few barriers are written here, in one place.
void imageBarrier(const gpu::Context& ctx, VkCommandBuffer cmd, VkImage image, VkImageLayout from,
                  VkImageLayout to, VkPipelineStageFlags2 srcStage, VkAccessFlags2 srcAccess,
                  VkPipelineStageFlags2 dstStage, VkAccessFlags2 dstAccess) {
    VkImageMemoryBarrier2 b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2};
    b.srcStageMask = srcStage;
    b.srcAccessMask = srcAccess;
    b.dstStageMask = dstStage;
    b.dstAccessMask = dstAccess;
    b.oldLayout = from;
    b.newLayout = to;
    b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.image = image;
    b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
    dep.imageMemoryBarrierCount = 1;
    dep.pImageMemoryBarriers = &b;
    ctx.cmdPipelineBarrier2(cmd, &dep);
}

// The swapchain image cleared to the background and the renderer's image (or the one uploaded from
// another device) blitted into the view rectangle; `target` ends in TRANSFER_DST_OPTIMAL.
void recordImage(const gpu::Context& ctx, VkCommandBuffer cmd, VkImage target, const Renderer& renderer,
                 const ImageUpload* upload, const ViewRect& view, glm::vec3 background) {
    const auto T = VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT;
    // The acquire semaphore is waited at the transfer stage; the transition chains to it.
    imageBarrier(ctx, cmd, target, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, T, 0, T,
                 VK_ACCESS_2_TRANSFER_WRITE_BIT);
    // Linear background, like the renderer's own (the sRGB image encodes it).
    VkClearColorValue clear{{background.x, background.y, background.z, 1.0f}};
    VkImageSubresourceRange range{VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    vkCmdClearColorImage(cmd, target, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, &clear, 1, &range);
    imageBarrier(ctx, cmd, target, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                 T, VK_ACCESS_2_TRANSFER_WRITE_BIT, T, VK_ACCESS_2_TRANSFER_WRITE_BIT);
    // The renderer left its colour image in TRANSFER_SRC_OPTIMAL after its own readback; the blit
    // converts linear half floats to the sRGB swapchain format and scales to the view rectangle.
    // A frame from another device comes through upload's buffer into its image first.
    VkImage source = renderer.colourImage();
    glm::ivec2 src = renderer.imageSize();
    if (upload) {
        source = upload->image.image;
        src = upload->size;
        imageBarrier(ctx, cmd, source, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, T, 0, T,
                     VK_ACCESS_2_TRANSFER_WRITE_BIT);
        VkBufferImageCopy region{};
        region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        region.imageExtent = {uint32_t(src.x), uint32_t(src.y), 1};
        vkCmdCopyBufferToImage(cmd, upload->staging.buffer, source, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
        imageBarrier(ctx, cmd, source, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, T,
                     VK_ACCESS_2_TRANSFER_WRITE_BIT, T, VK_ACCESS_2_TRANSFER_READ_BIT);
    }
    VkImageBlit blit{};
    blit.srcSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    blit.srcOffsets[1] = {src.x, src.y, 1};
    blit.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    blit.dstOffsets[0] = {view.origin.x, view.origin.y, 0};
    blit.dstOffsets[1] = {view.origin.x + view.size.x, view.origin.y + view.size.y, 1};
    vkCmdBlitImage(cmd, source, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, target,
                   VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &blit, VK_FILTER_LINEAR);
}

// The presented image copied into the screenshot buffer, for the host to read after the fence.
void recordScreenshotCopy(const gpu::Context& ctx, VkCommandBuffer cmd, VkImage target, const Swapchain& sc,
                          const FrameRecorder& r) {
    const auto T = VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT;
    imageBarrier(ctx, cmd, target, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                 VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT, T,
                 VK_ACCESS_2_TRANSFER_READ_BIT);
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {sc.extent.width, sc.extent.height, 1};
    vkCmdCopyImageToBuffer(cmd, target, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, r.screenshot.buffer, 1,
                           &region);
    imageBarrier(ctx, cmd, target, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR, T,
                 0, VK_PIPELINE_STAGE_2_NONE, 0);
    gpu::memoryBarrier(ctx, cmd, T, VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_HOST_BIT, VK_ACCESS_2_HOST_READ_BIT);
}

// Submits the recorded frame (after the acquire semaphore), presents image `index` and waits for
// the frame's fence.
void submitAndPresent(const gpu::Context& ctx, FrameRecorder& r, Swapchain& sc, uint32_t index,
                      FrameResult& result) {
    VkCommandBuffer cmd = r.cmd;
    VK_CHECK(vkResetFences(ctx.device, 1, &r.fence));
    VkPipelineStageFlags waitStage = VK_PIPELINE_STAGE_TRANSFER_BIT;
    VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    si.waitSemaphoreCount = 1;
    si.pWaitSemaphores = &r.imageAcquired;
    si.pWaitDstStageMask = &waitStage;
    si.commandBufferCount = 1;
    si.pCommandBuffers = &cmd;
    si.signalSemaphoreCount = 1;
    si.pSignalSemaphores = &sc.renderDone[index];
    VkResult sr = gpu::noteDeviceLost(ctx, vkQueueSubmit(ctx.queue, 1, &si, r.fence));
    if (sr != VK_SUCCESS) {
        result.status =
            makeError(std::string("submitting the window's frame failed with ") + gpu::resultName(sr));
        return;
    }
    VkPresentInfoKHR pi{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
    pi.waitSemaphoreCount = 1;
    pi.pWaitSemaphores = &sc.renderDone[index];
    pi.swapchainCount = 1;
    pi.pSwapchains = &sc.swapchain;
    pi.pImageIndices = &index;
    VkResult pr = gpu::noteDeviceLost(ctx, vkQueuePresentKHR(ctx.queue, &pi));
    Status waited = gpu::waitForFence(ctx, r.fence, 120.0, "drawing the window");
    if (!waited) {
        result.status = waited;
        return;
    }
    if (pr == VK_ERROR_OUT_OF_DATE_KHR || pr == VK_SUBOPTIMAL_KHR)
        result.swapchainStale = true;
    else if (pr != VK_SUCCESS) {
        result.status = makeError(std::string("presenting failed with ") + gpu::resultName(pr));
        return;
    }
    result.presented = pr != VK_ERROR_OUT_OF_DATE_KHR;
}

} // namespace

FrameResult recordAndPresent(const gpu::Context& ctx, FrameRecorder& r, Swapchain& sc,
                             VkRenderPass renderPass, const Renderer& renderer, const ImageUpload* upload,
                             const ViewRect& view, glm::vec3 background, ImDrawData* panel, bool screenshot) {
    FrameResult result;
    uint32_t index = 0;
    VkResult ar = gpu::noteDeviceLost(
        ctx, vkAcquireNextImageKHR(ctx.device, sc.swapchain, UINT64_MAX, r.imageAcquired, VK_NULL_HANDLE, &index));
    if (ar == VK_ERROR_OUT_OF_DATE_KHR) {
        result.swapchainStale = true;
        return result;
    }
    if (ar == VK_SUBOPTIMAL_KHR)
        result.swapchainStale = true;
    else if (ar != VK_SUCCESS) {
        result.status =
            makeError(std::string("acquiring a swapchain image failed with ") + gpu::resultName(ar));
        return result;
    }
    VkImage target = sc.images[index];
    uint64_t shotBytes = uint64_t(sc.extent.width) * sc.extent.height * 4;
    if (screenshot && r.screenshot.size < shotBytes) {
        gpu::destroyBuffer(ctx, r.screenshot);
        auto b = gpu::createBuffer(ctx, shotBytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                   gpu::MemoryKind::HostVisible, "screenshot");
        if (!b) {
            result.status = b.error();
            return result;
        }
        r.screenshot = *b;
    }

    VkCommandBuffer cmd = r.cmd;
    VK_CHECK(vkResetCommandBuffer(cmd, 0));
    VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    VK_CHECK(vkBeginCommandBuffer(cmd, &bi));
    recordImage(ctx, cmd, target, renderer, upload, view, background);

    VkRenderPassBeginInfo rp{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    rp.renderPass = renderPass;
    rp.framebuffer = sc.framebuffers[index];
    rp.renderArea.extent = sc.extent;
    vkCmdBeginRenderPass(cmd, &rp, VK_SUBPASS_CONTENTS_INLINE);
    if (panel) ImGui_ImplVulkan_RenderDrawData(panel, cmd);
    vkCmdEndRenderPass(cmd);

    if (screenshot) recordScreenshotCopy(ctx, cmd, target, sc, r);
    VK_CHECK(vkEndCommandBuffer(cmd));

    submitAndPresent(ctx, r, sc, index, result);
    return result;
}

Status writeScreenshot(const FrameRecorder& r, const Swapchain& sc, const std::string& path) {
    size_t pixels = size_t(sc.extent.width) * sc.extent.height;
    if (!r.screenshot.mapped || r.screenshot.size < pixels * 4) return makeError("no screenshot was taken");
    const auto* bytes = static_cast<const uint8_t*>(r.screenshot.mapped);
    bool bgr = sc.format.format == VK_FORMAT_B8G8R8A8_SRGB;
    float toLinear[256];
    for (int i = 0; i < 256; ++i)
        toLinear[i] = srgbToLinear(float(i) / 255.0f);
    std::vector<float> rgba(pixels * 4);
    for (size_t i = 0; i < pixels; ++i) {
        const uint8_t* p = bytes + i * 4;
        rgba[i * 4 + 0] = toLinear[bgr ? p[2] : p[0]];
        rgba[i * 4 + 1] = toLinear[p[1]];
        rgba[i * 4 + 2] = toLinear[bgr ? p[0] : p[2]];
        rgba[i * 4 + 3] = 1.0f;
    }
    return writeImage(path, rgba, int(sc.extent.width), int(sc.extent.height));
}

} // namespace stepmap::viewer
