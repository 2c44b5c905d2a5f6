// Buffers and images: plain structs with create/destroy functions (after zeux/niagara).
#pragma once

#include <string>

#include <vulkan/vulkan.h>

#include "core/error.h"
#include "gpu/context.h"

namespace stepmap::gpu {

struct Buffer {
    VkBuffer buffer = VK_NULL_HANDLE;
    VkDeviceMemory memory = VK_NULL_HANDLE;
    VkDeviceSize size = 0;
    void* mapped = nullptr; // non-null for host-visible buffers
};

enum class MemoryKind { DeviceLocal, HostVisible };

// A buffer of `size` bytes (rounded up to 16) with the given usage, named `name`. Every buffer can
// also be a transfer source and destination. Host-visible coherent memory is mapped (`mapped`).
// When the buffer, its memory or the mapping cannot be had, nothing is left behind and the Error
// (gpu/allocation.h) names the buffer and its bytes.
Expected<Buffer> createBuffer(const Context& ctx, VkDeviceSize size, VkBufferUsageFlags usage, MemoryKind kind,
                              const std::string& name);
void destroyBuffer(const Context& ctx, Buffer& buffer);
// A texel-buffer view of the whole of `buffer` (made with a texel-buffer usage bit) as `format`,
// named `name` for debuggers and validation messages. Destroy with destroyTexelView.
Expected<VkBufferView> createTexelView(const Context& ctx, const Buffer& buffer, VkFormat format, const std::string& name);
// Destroy a view made by createTexelView (nothing if it is null) and set it to null.
void destroyTexelView(const Context& ctx, VkBufferView& view);

// Copy host data into a buffer: directly when mapped, else through a staging buffer.
Status uploadBuffer(const Context& ctx, Buffer& buffer, const void* data, VkDeviceSize size, VkDeviceSize offset = 0);
// Copy a buffer's contents to host memory (through a staging buffer when not mapped).
Status downloadBuffer(const Context& ctx, const Buffer& buffer, void* data, VkDeviceSize size, VkDeviceSize offset = 0);

struct Image {
    VkImage image = VK_NULL_HANDLE;
    VkDeviceMemory memory = VK_NULL_HANDLE;
    VkImageView view = VK_NULL_HANDLE;
    VkFormat format = VK_FORMAT_UNDEFINED;
    VkExtent2D extent{};
    VkSampleCountFlagBits samples = VK_SAMPLE_COUNT_1_BIT;
};

// A 2D image with its memory and a view of `aspect`; on failure nothing is left behind and the
// Error names the image.
Expected<Image> createImage(const Context& ctx, VkExtent2D extent, VkFormat format, VkImageUsageFlags usage,
                            VkImageAspectFlags aspect, VkSampleCountFlagBits samples, const std::string& name);
void destroyImage(const Context& ctx, Image& image);

} // namespace stepmap::gpu
