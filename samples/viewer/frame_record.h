// One windowed frame on the GPU: acquire a swapchain image, clear it, blit the renderer's image into
// it, draw the panel, optionally copy it out for a screenshot, present.
#pragma once

#include <string>

#include <glm/glm.hpp>
#include <vulkan/vulkan.h>

#include "core/error.h"
#include "gpu/resources.h"
#include "render/renderer.h"
#include "swapchain.h"

struct ImDrawData;

namespace stepmap::viewer {

// Where the renderer's image lands in the window (aspect kept, centred), in pixels.
struct ViewRect {
    glm::ivec2 origin{0};
    glm::ivec2 size{0};
};
ViewRect fitImage(glm::ivec2 imageSize, glm::ivec2 windowSize);

struct FrameRecorder {
    VkCommandBuffer cmd = VK_NULL_HANDLE;
    VkFence fence = VK_NULL_HANDLE;
    VkSemaphore imageAcquired = VK_NULL_HANDLE;
    gpu::Buffer screenshot; // host-visible copy of the last shot
};

Status createFrameRecorder(const gpu::Context& ctx, FrameRecorder& recorder);
void destroyFrameRecorder(const gpu::Context& ctx, FrameRecorder& recorder);

// A frame rendered on another device (Session with several), on its way to the window's device:
// its half-float pixels in a host-visible buffer there, and an image they are copied into for the
// blit. Both are remade when the image size changes.
struct ImageUpload {
    gpu::Buffer staging;
    gpu::Image image;
    glm::ivec2 size{0};
};

// Copy `renderer`'s last image (its frame done, on any device) into upload.staging on ctx's device.
Status stageImage(const gpu::Context& ctx, ImageUpload& upload, const Renderer& renderer);
void destroyImageUpload(const gpu::Context& ctx, ImageUpload& upload);

struct FrameResult {
    Status status;
    bool presented = false;      // the image reached the screen (and the screenshot buffer, if asked)
    bool swapchainStale = false; // out of date or suboptimal: recreate before the next frame
};

// Record, submit and present one frame, then wait for it. The image blitted in is `renderer`'s own
// colour image when it renders on ctx's device, else `upload`'s (stageImage, copied into its image
// first in the same command buffer). `screenshot` also copies the finished image into
// recorder.screenshot.
FrameResult recordAndPresent(const gpu::Context& ctx, FrameRecorder& recorder, Swapchain& sc,
                             VkRenderPass renderPass, const Renderer& renderer, const ImageUpload* upload,
                             const ViewRect& view,
                             glm::vec3 background, ImDrawData* panel, bool screenshot);

// Write the last frame copied by recordAndPresent(screenshot = true) to a PNG, atomically.
Status writeScreenshot(const FrameRecorder& recorder, const Swapchain& sc, const std::string& path);

} // namespace stepmap::viewer
