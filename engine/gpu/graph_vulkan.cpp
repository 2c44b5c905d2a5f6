#include "gpu/graph_vulkan.h"

#include "gpu/allocation.h"
#include "gpu/live_objects.h"
#include "gpu/vk_check.h"

namespace stepmap::gpu {

using graph::Usage;

UsageScope usageScope(Usage usage) {
    // Shader storage and uniforms may be used by compute and by the draw's vertex/fragment stages.
    constexpr VkPipelineStageFlags2 kShaders = VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT |
                                               VK_PIPELINE_STAGE_2_VERTEX_SHADER_BIT |
                                               VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT;
    // Storage writers may also clear their buffers with transfer commands at the pass's start.
    constexpr VkPipelineStageFlags2 kWriters = VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT;
    switch (usage) {
    case Usage::Undefined: return {VK_PIPELINE_STAGE_2_NONE, VK_ACCESS_2_NONE, VK_IMAGE_LAYOUT_UNDEFINED};
    case Usage::StorageRead: return {kShaders, VK_ACCESS_2_SHADER_STORAGE_READ_BIT, VK_IMAGE_LAYOUT_GENERAL};
    case Usage::StorageWrite:
        return {kWriters, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT | VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_IMAGE_LAYOUT_GENERAL};
    case Usage::StorageReadWrite:
        return {kWriters,
                VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT | VK_ACCESS_2_TRANSFER_WRITE_BIT,
                VK_IMAGE_LAYOUT_GENERAL};
    case Usage::UniformRead: return {kShaders, VK_ACCESS_2_UNIFORM_READ_BIT, VK_IMAGE_LAYOUT_GENERAL};
    case Usage::IndirectRead:
        return {VK_PIPELINE_STAGE_2_DRAW_INDIRECT_BIT, VK_ACCESS_2_INDIRECT_COMMAND_READ_BIT, VK_IMAGE_LAYOUT_GENERAL};
    case Usage::VertexInput:
        return {VK_PIPELINE_STAGE_2_VERTEX_ATTRIBUTE_INPUT_BIT, VK_ACCESS_2_VERTEX_ATTRIBUTE_READ_BIT, VK_IMAGE_LAYOUT_GENERAL};
    case Usage::IndexInput: return {VK_PIPELINE_STAGE_2_INDEX_INPUT_BIT, VK_ACCESS_2_INDEX_READ_BIT, VK_IMAGE_LAYOUT_GENERAL};
    case Usage::ColorAttachment:
        return {VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                VK_ACCESS_2_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT,
                VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
    case Usage::DepthAttachment:
        return {VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT,
                VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT,
                VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL};
    case Usage::TransferSrc:
        return {VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_READ_BIT, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL};
    case Usage::TransferDst:
        return {VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL};
    case Usage::HostRead: return {VK_PIPELINE_STAGE_2_HOST_BIT, VK_ACCESS_2_HOST_READ_BIT, VK_IMAGE_LAYOUT_GENERAL};
    case Usage::HostWrite: return {VK_PIPELINE_STAGE_2_HOST_BIT, VK_ACCESS_2_HOST_WRITE_BIT, VK_IMAGE_LAYOUT_GENERAL};
    case Usage::Present: return {VK_PIPELINE_STAGE_2_NONE, VK_ACCESS_2_NONE, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR};
    case Usage::ParameterRead: return {VK_PIPELINE_STAGE_2_NONE, VK_ACCESS_2_NONE, VK_IMAGE_LAYOUT_UNDEFINED};
    }
    return {VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, VK_ACCESS_2_MEMORY_READ_BIT | VK_ACCESS_2_MEMORY_WRITE_BIT,
            VK_IMAGE_LAYOUT_GENERAL};
}

Expected<PassTimer> createPassTimer(const Context& ctx, uint32_t passCount) {
    PassTimer t;
    if (!ctx.hasTimestamps) return t;
    VkQueryPoolCreateInfo qi{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
    qi.queryType = VK_QUERY_TYPE_TIMESTAMP;
    qi.queryCount = passCount * 2;
    VkResult r = allocationFault("vkCreateQueryPool", "query pool pass timestamps");
    if (r == VK_SUCCESS) r = vkCreateQueryPool(ctx.device, &qi, nullptr, &t.pool);
    if (r != VK_SUCCESS) return allocationError("query pool pass timestamps", r, uint64_t(qi.queryCount) * 8);
    countCreated(ObjectKind::QueryPool);
    setName(ctx, VK_OBJECT_TYPE_QUERY_POOL, uint64_t(t.pool), "pass timestamps");
    t.capacity = passCount;
    t.written.assign(passCount, 0);
    t.nanosecondsPerTick = ctx.properties.limits.timestampPeriod;
    return t;
}

void destroyPassTimer(const Context& ctx, PassTimer& t) {
    if (t.pool) {
        vkDestroyQueryPool(ctx.device, t.pool, nullptr);
        countDestroyed(ObjectKind::QueryPool);
    }
    t = PassTimer{};
}

void resetPassTimer(VkCommandBuffer cmd, PassTimer& t) {
    if (!t.pool) return;
    vkCmdResetQueryPool(cmd, t.pool, 0, t.capacity * 2);
    std::fill(t.written.begin(), t.written.end(), 0);
}

std::vector<double> readPassTimes(const Context& ctx, const PassTimer& t) {
    std::vector<double> ms(t.capacity, 0.0);
    for (uint32_t i = 0; i < t.capacity; ++i) {
        if (!t.written[i]) continue;
        uint64_t ticks[2] = {0, 0};
        VkResult r = vkGetQueryPoolResults(ctx.device, t.pool, i * 2, 2, sizeof(ticks), ticks, sizeof(uint64_t),
                                           VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT);
        if (r == VK_SUCCESS && ticks[1] >= ticks[0]) ms[i] = double(ticks[1] - ticks[0]) * t.nanosecondsPerTick * 1e-6;
    }
    return ms;
}

VulkanExecutor::VulkanExecutor(const Context& ctx, VkCommandBuffer cmd, const std::vector<GraphResource>& resources,
                               PassTimer* timer)
    : ctx_(ctx), cmd_(cmd), resources_(resources), timer_(timer) {}

void VulkanExecutor::barrier(const std::vector<graph::Barrier>& barriers) {
    std::vector<VkBufferMemoryBarrier2> bufferBarriers;
    std::vector<VkImageMemoryBarrier2> imageBarriers;
    for (const graph::Barrier& b : barriers) {
        const GraphResource& res = resources_.at(b.resource.index);
        UsageScope src = usageScope(b.before), dst = usageScope(b.after);
        if (src.stages == VK_PIPELINE_STAGE_2_NONE) src.stages = VK_PIPELINE_STAGE_2_TOP_OF_PIPE_BIT;
        if (dst.stages == VK_PIPELINE_STAGE_2_NONE) dst.stages = VK_PIPELINE_STAGE_2_BOTTOM_OF_PIPE_BIT;
        if (b.kind == graph::ResourceKind::Image && res.image) {
            VkImageMemoryBarrier2 ib{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2};
            ib.srcStageMask = src.stages;
            ib.srcAccessMask = src.access;
            ib.dstStageMask = dst.stages;
            ib.dstAccessMask = dst.access;
            // Depth is cleared at load wherever it is used. The colour attachment keeps its content:
            // the draw clears only the area it draws (passes/draw.cpp), the rest stays.
            bool discard = b.before == Usage::Undefined || b.after == Usage::DepthAttachment;
            ib.oldLayout = discard ? VK_IMAGE_LAYOUT_UNDEFINED : src.layout;
            ib.newLayout = dst.layout;
            ib.srcQueueFamilyIndex = ib.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
            ib.image = res.image;
            ib.subresourceRange = {res.aspect, 0, 1, 0, 1};
            imageBarriers.push_back(ib);
        } else if (res.buffer) {
            VkBufferMemoryBarrier2 bb{VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER_2};
            bb.srcStageMask = src.stages;
            bb.srcAccessMask = src.access;
            bb.dstStageMask = dst.stages;
            bb.dstAccessMask = dst.access;
            bb.srcQueueFamilyIndex = bb.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
            bb.buffer = res.buffer;
            bb.offset = 0;
            bb.size = VK_WHOLE_SIZE;
            bufferBarriers.push_back(bb);
        }
    }
    if (bufferBarriers.empty() && imageBarriers.empty()) return;
    VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
    dep.bufferMemoryBarrierCount = uint32_t(bufferBarriers.size());
    dep.pBufferMemoryBarriers = bufferBarriers.data();
    dep.imageMemoryBarrierCount = uint32_t(imageBarriers.size());
    dep.pImageMemoryBarriers = imageBarriers.data();
    ctx_.cmdPipelineBarrier2(cmd_, &dep);
}

void VulkanExecutor::beginPass(const graph::PassInfo& pass) {
    if (ctx_.cmdBeginLabel) {
        std::string name(pass.name);
        VkDebugUtilsLabelEXT label{VK_STRUCTURE_TYPE_DEBUG_UTILS_LABEL_EXT};
        label.pLabelName = name.c_str();
        ctx_.cmdBeginLabel(cmd_, &label);
    }
    // All commands, not top of pipe: on lavapipe (Mesa 22.3) a top-of-pipe timestamp did not mark
    // the start of the pass's work. The radiance pass, then one dispatch, read about 0.03 ms
    // where it took 2.8 ms at N = 64 submitted alone, and that time was counted outside the
    // passes (docs/benchmarks.md: how the pass times are measured).
    if (timer_ && timer_->pool && pass.id.index < timer_->capacity)
        vkCmdWriteTimestamp2(cmd_, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, timer_->pool, pass.id.index * 2);
}

void VulkanExecutor::endPass(const graph::PassInfo& pass) {
    if (timer_ && timer_->pool && pass.id.index < timer_->capacity) {
        vkCmdWriteTimestamp2(cmd_, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, timer_->pool, pass.id.index * 2 + 1);
        timer_->written[pass.id.index] = 1;
    }
    if (ctx_.cmdEndLabel) ctx_.cmdEndLabel(cmd_);
}

} // namespace stepmap::gpu
