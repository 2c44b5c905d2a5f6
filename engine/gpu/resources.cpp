#include "gpu/resources.h"

#include <cstring>

#include "gpu/allocation.h"
#include "gpu/live_objects.h"

namespace stepmap::gpu {
namespace {

int findMemoryType(const Context& ctx, uint32_t typeBits, VkMemoryPropertyFlags want) {
    for (uint32_t i = 0; i < ctx.memoryProperties.memoryTypeCount; ++i)
        if ((typeBits & (1u << i)) && (ctx.memoryProperties.memoryTypes[i].propertyFlags & want) == want) return int(i);
    return -1;
}

} // namespace

Expected<Buffer> createBuffer(const Context& ctx, VkDeviceSize size, VkBufferUsageFlags usage, MemoryKind kind,
                              const std::string& name) {
    Buffer b;
    b.size = (size + 15) & ~VkDeviceSize(15);
    if (b.size == 0) b.size = 16;
    VkBufferCreateInfo bci{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    bci.size = b.size;
    bci.usage = usage | VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
    bci.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    VkResult r = allocationFault("vkCreateBuffer", "buffer " + name);
    if (r == VK_SUCCESS) r = vkCreateBuffer(ctx.device, &bci, nullptr, &b.buffer);
    if (r != VK_SUCCESS) return allocationError("buffer " + name, r, b.size);
    countCreated(ObjectKind::Buffer);
    VkMemoryRequirements req;
    vkGetBufferMemoryRequirements(ctx.device, b.buffer, &req);
    VkMemoryPropertyFlags want = kind == MemoryKind::HostVisible
                                     ? VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT
                                     : VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT;
    int type = findMemoryType(ctx, req.memoryTypeBits, want);
    if (type < 0) type = findMemoryType(ctx, req.memoryTypeBits, 0);
    VkMemoryAllocateInfo mai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    mai.allocationSize = req.size;
    mai.memoryTypeIndex = uint32_t(type);
    r = allocationFault("vkAllocateMemory (buffer)", "memory for buffer " + name);
    if (r == VK_SUCCESS) r = vkAllocateMemory(ctx.device, &mai, nullptr, &b.memory);
    if (r != VK_SUCCESS) {
        b.memory = VK_NULL_HANDLE;
        destroyBuffer(ctx, b);
        return allocationError("memory for buffer " + name, r, req.size);
    }
    countAllocated(b.memory, req.size);
    r = allocationFault("vkBindBufferMemory", "binding of memory to buffer " + name);
    if (r == VK_SUCCESS) r = vkBindBufferMemory(ctx.device, b.buffer, b.memory, 0);
    if (r != VK_SUCCESS) {
        destroyBuffer(ctx, b);
        return allocationError("binding of memory to buffer " + name, r, req.size);
    }
    const VkMemoryPropertyFlags flags = ctx.memoryProperties.memoryTypes[type].propertyFlags;
    // Host-visible but not coherent memory would need flushes; treat it as device memory then.
    if ((flags & VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT) && (flags & VK_MEMORY_PROPERTY_HOST_COHERENT_BIT)) {
        r = allocationFault("vkMapMemory", "mapping of buffer " + name);
        if (r == VK_SUCCESS) r = vkMapMemory(ctx.device, b.memory, 0, VK_WHOLE_SIZE, 0, &b.mapped);
        if (r != VK_SUCCESS) {
            b.mapped = nullptr;
            destroyBuffer(ctx, b);
            return allocationError("mapping of buffer " + name, r, req.size);
        }
    }
    setName(ctx, VK_OBJECT_TYPE_BUFFER, uint64_t(b.buffer), name);
    setName(ctx, VK_OBJECT_TYPE_DEVICE_MEMORY, uint64_t(b.memory), name + ".memory");
    return b;
}

void destroyBuffer(const Context& ctx, Buffer& b) {
    if (b.buffer) {
        vkDestroyBuffer(ctx.device, b.buffer, nullptr);
        countDestroyed(ObjectKind::Buffer);
    }
    if (b.memory) {
        vkFreeMemory(ctx.device, b.memory, nullptr);
        countFreed(b.memory);
    }
    b = Buffer{};
}

Expected<VkBufferView> createTexelView(const Context& ctx, const Buffer& buffer, VkFormat format, const std::string& name) {
    VkBufferViewCreateInfo ci{VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO};
    ci.buffer = buffer.buffer;
    ci.format = format;
    ci.offset = 0;
    ci.range = VK_WHOLE_SIZE;
    VkBufferView view = VK_NULL_HANDLE;
    VkResult r = allocationFault("vkCreateBufferView", "texel view " + name);
    if (r == VK_SUCCESS) r = vkCreateBufferView(ctx.device, &ci, nullptr, &view);
    if (r != VK_SUCCESS) return allocationError("texel view " + name, r);
    countCreated(ObjectKind::BufferView);
    setName(ctx, VK_OBJECT_TYPE_BUFFER_VIEW, uint64_t(view), name);
    return view;
}

void destroyTexelView(const Context& ctx, VkBufferView& view) {
    if (view) {
        vkDestroyBufferView(ctx.device, view, nullptr);
        countDestroyed(ObjectKind::BufferView);
    }
    view = VK_NULL_HANDLE;
}

Status uploadBuffer(const Context& ctx, Buffer& buffer, const void* data, VkDeviceSize size, VkDeviceSize offset) {
    if (size == 0) return {};
    if (buffer.mapped) {
        std::memcpy(static_cast<char*>(buffer.mapped) + offset, data, size);
        return {};
    }
    auto staging = createBuffer(ctx, size, 0, MemoryKind::HostVisible, "staging.upload");
    if (!staging) return staging.error();
    if (!staging->mapped) {
        destroyBuffer(ctx, *staging);
        return makeError("uploading to the GPU needs host-visible coherent memory, which this device lacks");
    }
    std::memcpy(staging->mapped, data, size);
    Status s = submitAndWait(ctx, [&](VkCommandBuffer cmd) {
        VkBufferCopy copy{0, offset, size};
        vkCmdCopyBuffer(cmd, staging->buffer, buffer.buffer, 1, &copy);
    });
    destroyBuffer(ctx, *staging);
    return s;
}

Status downloadBuffer(const Context& ctx, const Buffer& buffer, void* data, VkDeviceSize size, VkDeviceSize offset) {
    if (size == 0) return {};
    if (buffer.mapped) {
        std::memcpy(data, static_cast<const char*>(buffer.mapped) + offset, size);
        return {};
    }
    auto staging = createBuffer(ctx, size, 0, MemoryKind::HostVisible, "staging.download");
    if (!staging) return staging.error();
    if (!staging->mapped) {
        destroyBuffer(ctx, *staging);
        return makeError("reading from the GPU needs host-visible coherent memory, which this device lacks");
    }
    Status s = submitAndWait(ctx, [&](VkCommandBuffer cmd) {
        VkBufferCopy copy{offset, 0, size};
        vkCmdCopyBuffer(cmd, buffer.buffer, staging->buffer, 1, &copy);
    });
    if (s) std::memcpy(data, staging->mapped, size);
    destroyBuffer(ctx, *staging);
    return s;
}

Expected<Image> createImage(const Context& ctx, VkExtent2D extent, VkFormat format, VkImageUsageFlags usage,
                            VkImageAspectFlags aspect, VkSampleCountFlagBits samples, const std::string& name) {
    Image img;
    img.format = format;
    img.extent = extent;
    img.samples = samples;
    VkImageCreateInfo ici{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
    ici.imageType = VK_IMAGE_TYPE_2D;
    ici.format = format;
    ici.extent = {extent.width, extent.height, 1};
    ici.mipLevels = 1;
    ici.arrayLayers = 1;
    ici.samples = samples;
    ici.tiling = VK_IMAGE_TILING_OPTIMAL;
    ici.usage = usage;
    ici.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    const std::string pixels = std::to_string(extent.width) + "x" + std::to_string(extent.height);
    VkResult r = allocationFault("vkCreateImage", "image " + name);
    if (r == VK_SUCCESS) r = vkCreateImage(ctx.device, &ici, nullptr, &img.image);
    if (r != VK_SUCCESS) return allocationError("image " + name + " (" + pixels + ")", r);
    countCreated(ObjectKind::Image);
    VkMemoryRequirements req;
    vkGetImageMemoryRequirements(ctx.device, img.image, &req);
    int type = findMemoryType(ctx, req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    if (type < 0) type = findMemoryType(ctx, req.memoryTypeBits, 0);
    VkMemoryAllocateInfo mai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    mai.allocationSize = req.size;
    mai.memoryTypeIndex = uint32_t(type);
    r = allocationFault("vkAllocateMemory (image)", "memory for image " + name);
    if (r == VK_SUCCESS) r = vkAllocateMemory(ctx.device, &mai, nullptr, &img.memory);
    if (r != VK_SUCCESS) {
        img.memory = VK_NULL_HANDLE;
        destroyImage(ctx, img);
        return allocationError("memory for image " + name + " (" + pixels + ")", r, req.size);
    }
    countAllocated(img.memory, req.size);
    r = allocationFault("vkBindImageMemory", "binding of memory to image " + name);
    if (r == VK_SUCCESS) r = vkBindImageMemory(ctx.device, img.image, img.memory, 0);
    if (r != VK_SUCCESS) {
        destroyImage(ctx, img);
        return allocationError("binding of memory to image " + name + " (" + pixels + ")", r, req.size);
    }
    VkImageViewCreateInfo vci{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    vci.image = img.image;
    vci.viewType = VK_IMAGE_VIEW_TYPE_2D;
    vci.format = format;
    vci.subresourceRange = {aspect, 0, 1, 0, 1};
    r = allocationFault("vkCreateImageView", "view of image " + name);
    if (r == VK_SUCCESS) r = vkCreateImageView(ctx.device, &vci, nullptr, &img.view);
    if (r != VK_SUCCESS) {
        img.view = VK_NULL_HANDLE;
        destroyImage(ctx, img);
        return allocationError("view of image " + name, r);
    }
    countCreated(ObjectKind::ImageView);
    setName(ctx, VK_OBJECT_TYPE_IMAGE, uint64_t(img.image), name);
    setName(ctx, VK_OBJECT_TYPE_IMAGE_VIEW, uint64_t(img.view), name + ".view");
    return img;
}

void destroyImage(const Context& ctx, Image& img) {
    if (img.view) {
        vkDestroyImageView(ctx.device, img.view, nullptr);
        countDestroyed(ObjectKind::ImageView);
    }
    if (img.image) {
        vkDestroyImage(ctx.device, img.image, nullptr);
        countDestroyed(ObjectKind::Image);
    }
    if (img.memory) {
        vkFreeMemory(ctx.device, img.memory, nullptr);
        countFreed(img.memory);
    }
    img = Image{};
}

} // namespace stepmap::gpu
