#include "gpu/pipeline.h"

#include <cstdio>
#include <cstdlib>

#include "gpu/allocation.h"
#include "gpu/live_objects.h"
#include "gpu/shaders.h"
#include "gpu/vk_check.h"

namespace stepmap::gpu {

Expected<VkShaderModule> createShaderModule(const Context& ctx, const char* shader) {
    auto code = shaderCode(shader);
    if (code.empty()) {
        std::fprintf(stderr, "stepmap: shader %s is not compiled into this binary\n", shader);
        std::abort();
    }
    VkShaderModuleCreateInfo ci{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    ci.codeSize = code.size() * sizeof(uint32_t);
    ci.pCode = code.data();
    VkShaderModule module = VK_NULL_HANDLE;
    const std::string what = std::string("shader module ") + shader;
    VkResult r = allocationFault("vkCreateShaderModule", what);
    if (r == VK_SUCCESS) r = vkCreateShaderModule(ctx.device, &ci, nullptr, &module);
    if (r != VK_SUCCESS) return allocationError(what, r, ci.codeSize);
    setName(ctx, VK_OBJECT_TYPE_SHADER_MODULE, uint64_t(module), shader);
    return module;
}

Expected<PipelineLayout> createPipelineLayout(const Context& ctx, std::span<const VkDescriptorSetLayoutBinding> bindings,
                                              const VkPushConstantRange* pushConstants, const std::string& name) {
    PipelineLayout l;
    VkDescriptorSetLayoutCreateInfo sli{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    sli.flags = VK_DESCRIPTOR_SET_LAYOUT_CREATE_PUSH_DESCRIPTOR_BIT_KHR;
    sli.bindingCount = uint32_t(bindings.size());
    sli.pBindings = bindings.data();
    VkResult r = allocationFault("vkCreateDescriptorSetLayout", "descriptor set layout of " + name);
    if (r == VK_SUCCESS) r = vkCreateDescriptorSetLayout(ctx.device, &sli, nullptr, &l.setLayout);
    if (r != VK_SUCCESS) return allocationError("descriptor set layout of " + name, r);
    countCreated(ObjectKind::DescriptorSetLayout);

    VkPipelineLayoutCreateInfo pli{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    pli.setLayoutCount = 1;
    pli.pSetLayouts = &l.setLayout;
    pli.pushConstantRangeCount = pushConstants ? 1 : 0;
    pli.pPushConstantRanges = pushConstants;
    r = allocationFault("vkCreatePipelineLayout", "pipeline layout of " + name);
    if (r == VK_SUCCESS) r = vkCreatePipelineLayout(ctx.device, &pli, nullptr, &l.layout);
    if (r != VK_SUCCESS) {
        l.layout = VK_NULL_HANDLE;
        destroyPipelineLayout(ctx, l);
        return allocationError("pipeline layout of " + name, r);
    }
    countCreated(ObjectKind::PipelineLayout);
    setName(ctx, VK_OBJECT_TYPE_PIPELINE_LAYOUT, uint64_t(l.layout), name);
    return l;
}

void destroyPipelineLayout(const Context& ctx, PipelineLayout& l) {
    if (l.layout) {
        vkDestroyPipelineLayout(ctx.device, l.layout, nullptr);
        countDestroyed(ObjectKind::PipelineLayout);
    }
    if (l.setLayout) {
        vkDestroyDescriptorSetLayout(ctx.device, l.setLayout, nullptr);
        countDestroyed(ObjectKind::DescriptorSetLayout);
    }
    l = PipelineLayout{};
}

Expected<VkPipeline> createGraphicsPipeline(const Context& ctx, const VkGraphicsPipelineCreateInfo& info,
                                            const std::string& name) {
    VkPipeline pipeline = VK_NULL_HANDLE;
    VkResult r = allocationFault("vkCreateGraphicsPipelines", "graphics pipeline " + name);
    if (r == VK_SUCCESS) r = vkCreateGraphicsPipelines(ctx.device, VK_NULL_HANDLE, 1, &info, nullptr, &pipeline);
    if (r != VK_SUCCESS) return allocationError("graphics pipeline " + name, r);
    countCreated(ObjectKind::Pipeline);
    setName(ctx, VK_OBJECT_TYPE_PIPELINE, uint64_t(pipeline), name);
    return pipeline;
}

void destroyPipeline(const Context& ctx, VkPipeline& pipeline) {
    if (pipeline) {
        vkDestroyPipeline(ctx.device, pipeline, nullptr);
        countDestroyed(ObjectKind::Pipeline);
    }
    pipeline = VK_NULL_HANDLE;
}

Expected<ComputePipeline> createComputePipeline(const Context& ctx, const ComputePipelineDesc& desc) {
    ComputePipeline p;
    p.name = desc.shader;
    p.bindings = desc.bindings;
    p.pushConstantSize = desc.pushConstantSize;
    p.workgroupSize = desc.workgroupSize;

    std::vector<VkDescriptorSetLayoutBinding> b(desc.bindings.size());
    for (size_t i = 0; i < b.size(); ++i) {
        b[i].binding = uint32_t(i);
        b[i].descriptorType = desc.bindings[i];
        b[i].descriptorCount = 1;
        b[i].stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
    }
    VkPushConstantRange range{VK_SHADER_STAGE_COMPUTE_BIT, 0, desc.pushConstantSize};
    auto layout = createPipelineLayout(ctx, b, desc.pushConstantSize ? &range : nullptr, desc.shader);
    if (!layout) return layout.error();
    p.setLayout = layout->setLayout;
    p.layout = layout->layout;

    std::vector<VkSpecializationMapEntry> entries(desc.specialization.size());
    for (size_t i = 0; i < entries.size(); ++i) entries[i] = {uint32_t(i), uint32_t(i * 4), 4};
    VkSpecializationInfo spec{uint32_t(entries.size()), entries.data(), desc.specialization.size() * 4,
                              desc.specialization.data()};

    auto module = createShaderModule(ctx, desc.shader);
    if (!module) {
        destroyComputePipeline(ctx, p); // the layouts
        return module.error();
    }
    VkComputePipelineCreateInfo ci{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
    ci.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
    ci.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
    ci.stage.module = *module;
    ci.stage.pName = "main";
    ci.stage.pSpecializationInfo = entries.empty() ? nullptr : &spec;
    ci.layout = p.layout;
    const std::string what = std::string("compute pipeline ") + desc.shader;
    VkResult r = allocationFault("vkCreateComputePipelines", what);
    if (r == VK_SUCCESS) r = vkCreateComputePipelines(ctx.device, VK_NULL_HANDLE, 1, &ci, nullptr, &p.pipeline);
    vkDestroyShaderModule(ctx.device, *module, nullptr);
    if (r != VK_SUCCESS) {
        p.pipeline = VK_NULL_HANDLE;
        destroyComputePipeline(ctx, p); // the layouts
        return allocationError(what, r);
    }
    countCreated(ObjectKind::Pipeline);
    setName(ctx, VK_OBJECT_TYPE_PIPELINE, uint64_t(p.pipeline), desc.shader);
    return p;
}

void destroyComputePipeline(const Context& ctx, ComputePipeline& p) {
    destroyPipeline(ctx, p.pipeline);
    PipelineLayout layout{p.setLayout, p.layout};
    destroyPipelineLayout(ctx, layout);
    p = ComputePipeline{};
}

void bindCompute(const Context& ctx, VkCommandBuffer cmd, const ComputePipeline& p,
                 std::span<const BufferBinding> buffers, const void* pushConstants) {
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, p.pipeline);
    std::vector<VkDescriptorBufferInfo> infos;
    std::vector<VkBufferView> views;
    std::vector<VkDescriptorImageInfo> images;
    infos.reserve(buffers.size());
    views.reserve(buffers.size());
    images.reserve(buffers.size());
    for (const BufferBinding& b : buffers) {
        infos.push_back({b.buffer, b.offset, b.range});
        views.push_back(b.view);
        images.push_back({VK_NULL_HANDLE, b.imageView, VK_IMAGE_LAYOUT_GENERAL});
    }
    std::vector<VkWriteDescriptorSet> writes(infos.size());
    for (size_t i = 0; i < writes.size(); ++i) {
        writes[i] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
        writes[i].dstBinding = uint32_t(i);
        writes[i].descriptorCount = 1;
        writes[i].descriptorType = p.bindings.at(i);
        const bool texels = writes[i].descriptorType == VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER ||
                            writes[i].descriptorType == VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
        if (writes[i].descriptorType == VK_DESCRIPTOR_TYPE_STORAGE_IMAGE)
            writes[i].pImageInfo = &images[i];
        else if (texels)
            writes[i].pTexelBufferView = &views[i];
        else
            writes[i].pBufferInfo = &infos[i];
    }
    if (!writes.empty())
        ctx.cmdPushDescriptorSet(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, p.layout, 0, uint32_t(writes.size()), writes.data());
    if (pushConstants && p.pushConstantSize)
        vkCmdPushConstants(cmd, p.layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, p.pushConstantSize, pushConstants);
}

void dispatchThreads(VkCommandBuffer cmd, const ComputePipeline& p, glm::uvec3 threads) {
    glm::uvec3 groups = (threads + p.workgroupSize - 1u) / p.workgroupSize;
    if (groups.x == 0 || groups.y == 0 || groups.z == 0) return;
    vkCmdDispatch(cmd, groups.x, groups.y, groups.z);
}

void memoryBarrier(const Context& ctx, VkCommandBuffer cmd, VkPipelineStageFlags2 srcStages, VkAccessFlags2 srcAccess,
                   VkPipelineStageFlags2 dstStages, VkAccessFlags2 dstAccess) {
    VkMemoryBarrier2 mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER_2};
    mb.srcStageMask = srcStages;
    mb.srcAccessMask = srcAccess;
    mb.dstStageMask = dstStages;
    mb.dstAccessMask = dstAccess;
    VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
    dep.memoryBarrierCount = 1;
    dep.pMemoryBarriers = &mb;
    ctx.cmdPipelineBarrier2(cmd, &dep);
}

namespace {

constexpr VkPipelineStageFlags2 kDispatchStages = VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_2_DRAW_INDIRECT_BIT;
constexpr VkAccessFlags2 kDispatchAccess =
    VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT | VK_ACCESS_2_INDIRECT_COMMAND_READ_BIT;

} // namespace

void computeToTransferBarrier(const Context& ctx, VkCommandBuffer cmd) {
    memoryBarrier(ctx, cmd, kDispatchStages, VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
                  VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_READ_BIT | VK_ACCESS_2_TRANSFER_WRITE_BIT);
}

void computeToComputeBarrier(const Context& ctx, VkCommandBuffer cmd) {
    memoryBarrier(ctx, cmd, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT, kDispatchStages,
                  kDispatchAccess);
}

} // namespace stepmap::gpu
