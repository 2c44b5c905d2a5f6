// Compute pipelines from embedded SPIR-V, with push descriptors (every binding is a buffer) and
// push constants. A pipeline is named after its shader.
#pragma once

#include <initializer_list>
#include <span>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <vulkan/vulkan.h>

#include "core/error.h"
#include "gpu/context.h"
#include "gpu/resources.h"

namespace stepmap::gpu {

struct ComputePipeline {
    std::string name;
    VkPipeline pipeline = VK_NULL_HANDLE;
    VkPipelineLayout layout = VK_NULL_HANDLE;
    VkDescriptorSetLayout setLayout = VK_NULL_HANDLE;
    std::vector<VkDescriptorType> bindings;
    uint32_t pushConstantSize = 0;
    glm::uvec3 workgroupSize{1};
};

struct ComputePipelineDesc {
    const char* shader;                      // e.g. "propagate_bricks.comp"
    std::vector<VkDescriptorType> bindings;  // binding i has type bindings[i]
    uint32_t pushConstantSize = 0;
    glm::uvec3 workgroupSize{64, 1, 1};      // must match the shader's local_size (from shaders/shared)
    std::vector<uint32_t> specialization;    // constant_id i = specialization[i]
};

// The pipeline, its layout and its set layout (push descriptors), named after the shader. When one
// of them cannot be made, nothing is left behind and the Error (gpu/allocation.h) names it.
Expected<ComputePipeline> createComputePipeline(const Context& ctx, const ComputePipelineDesc& desc);
void destroyComputePipeline(const Context& ctx, ComputePipeline& pipeline);

// Shader module from embedded SPIR-V; aborts with a message if the shader is not compiled in (a
// build error), an Error when the module cannot be allocated. The caller destroys it
// (vkDestroyShaderModule) once its pipelines are made.
Expected<VkShaderModule> createShaderModule(const Context& ctx, const char* shader);

// A push-descriptor set layout of `bindings` and a pipeline layout with it (and one push-constant
// range when given), named `name`; both counted in gpu/live_objects.h. For pipelines made outside
// createComputePipeline (the draw pass's graphics pipelines).
struct PipelineLayout {
    VkDescriptorSetLayout setLayout = VK_NULL_HANDLE;
    VkPipelineLayout layout = VK_NULL_HANDLE;
};
Expected<PipelineLayout> createPipelineLayout(const Context& ctx, std::span<const VkDescriptorSetLayoutBinding> bindings,
                                              const VkPushConstantRange* pushConstants, const std::string& name);
void destroyPipelineLayout(const Context& ctx, PipelineLayout& layout);
// One graphics pipeline from `info`, named `name` and counted; destroyPipeline frees it (nothing
// if null) and sets it to null.
Expected<VkPipeline> createGraphicsPipeline(const Context& ctx, const VkGraphicsPipelineCreateInfo& info,
                                            const std::string& name);
void destroyPipeline(const Context& ctx, VkPipeline& pipeline);

// A buffer, or a range of one, for a descriptor binding.
// A texel buffer binding takes a buffer view instead, a storage image binding an image view.
struct BufferBinding {
    BufferBinding(const Buffer* b) : buffer(b->buffer) {}
    BufferBinding(const Buffer& b, VkDeviceSize rangeOffset, VkDeviceSize rangeSize)
        : buffer(b.buffer), offset(rangeOffset), range(rangeSize) {}
    BufferBinding(VkBufferView texels) : view(texels) {}
    // A storage image (VK_DESCRIPTOR_TYPE_STORAGE_IMAGE binding) in VK_IMAGE_LAYOUT_GENERAL.
    static BufferBinding storageImage(VkImageView image) {
        BufferBinding b(VkBufferView(VK_NULL_HANDLE));
        b.imageView = image;
        return b;
    }
    VkBuffer buffer = VK_NULL_HANDLE;
    VkDeviceSize offset = 0;
    VkDeviceSize range = VK_WHOLE_SIZE;
    VkBufferView view = VK_NULL_HANDLE;
    VkImageView imageView = VK_NULL_HANDLE;
};

// Bind `pipeline`, push all its buffers (in binding order) and push constants. All bindings are
// pushed in one call: a later push replaces the whole set.
void bindCompute(const Context& ctx, VkCommandBuffer cmd, const ComputePipeline& pipeline,
                 std::span<const BufferBinding> buffers, const void* pushConstants = nullptr);
inline void bindCompute(const Context& ctx, VkCommandBuffer cmd, const ComputePipeline& pipeline,
                        std::initializer_list<BufferBinding> buffers, const void* pushConstants = nullptr) {
    bindCompute(ctx, cmd, pipeline, std::span<const BufferBinding>(buffers.begin(), buffers.size()), pushConstants);
}

// Dispatch enough workgroups to cover `threads` invocations (rounded up per axis).
void dispatchThreads(VkCommandBuffer cmd, const ComputePipeline& pipeline, glm::uvec3 threads);

// For work recorded outside the frame graph (Renderer::readGrid's whole-grid readout); a frame's
// passes get every barrier from the graph, between their steps too (graph/framegraph.h).
// One global memory barrier (vkCmdPipelineBarrier2) from the source stages and accesses to the
// destination ones.
void memoryBarrier(const Context& ctx, VkCommandBuffer cmd, VkPipelineStageFlags2 srcStages, VkAccessFlags2 srcAccess,
                   VkPipelineStageFlags2 dstStages, VkAccessFlags2 dstAccess);
// One compute-to-compute memory barrier.
void computeToComputeBarrier(const Context& ctx, VkCommandBuffer cmd);
// Compute shader reads and writes, and indirect dispatches' reads of their arguments, before later
// transfers (a download of what a dispatch wrote, a fill or copy over what one read).
void computeToTransferBarrier(const Context& ctx, VkCommandBuffer cmd);

} // namespace stepmap::gpu
