// draw (graphics): the mesh with its per-vertex subsurface radiance times the material colour,
// plus a plain specular reflection (draw.vert, draw.frag). Depth tested; MSAA optional.
// Reads: drawParams, vertexRadiance, draw mesh buffers. Writes: the colour (and depth) target.
#pragma once

#include <vulkan/vulkan.h>

#include "core/error.h"
#include "gpu/context.h"
#include "gpu/resources.h"
#include "passes/frame_resources.h"
#include "draw_shared.h"

namespace stepmap::passes {

struct DrawTargets {
    gpu::Image colour;      // single-sampled result (resolve target when MSAA is on)
    gpu::Image colourMsaa;  // multisampled colour, only when samples > 1
    gpu::Image depth;
    VkSampleCountFlagBits samples = VK_SAMPLE_COUNT_1_BIT;
};

struct DrawPass {
    VkPipeline pipeline = VK_NULL_HANDLE;
    VkPipelineLayout layout = VK_NULL_HANDLE;
    VkDescriptorSetLayout setLayout = VK_NULL_HANDLE;
    VkFormat colourFormat = VK_FORMAT_UNDEFINED;
    VkFormat depthFormat = VK_FORMAT_UNDEFINED;
};

inline constexpr VkFormat kColourFormat = VK_FORMAT_R16G16B16A16_SFLOAT;
inline constexpr VkFormat kDepthFormat = VK_FORMAT_D32_SFLOAT;

Expected<DrawPass> createDrawPass(const gpu::Context& ctx, VkFormat colourFormat, VkSampleCountFlagBits samples);
void destroyDrawPass(const gpu::Context& ctx, DrawPass& pass);

// Colour (+ MSAA colour) and depth targets of `extent`. `extraUsage` is added to the colour
// image (transfer source for readback).
Expected<DrawTargets> createDrawTargets(const gpu::Context& ctx, VkExtent2D extent, VkFormat colourFormat,
                                        VkSampleCountFlagBits samples, VkImageUsageFlags extraUsage);
void destroyDrawTargets(const gpu::Context& ctx, DrawTargets& targets);

// Record the draw into `colourView` (a target image or a swapchain image) with `targets`' depth
// and MSAA images. The images must already be in attachment layouts (the graph's barriers).
void recordDraw(const gpu::Context& ctx, VkCommandBuffer cmd, const DrawPass& pass, const FrameResources& r,
                const gpu::Buffer& drawParams, const DrawTargets& targets, VkImageView colourView, VkExtent2D extent,
                glm::vec3 background);

} // namespace stepmap::passes
