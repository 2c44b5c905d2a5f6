// The Vulkan side of the frame graph: maps each graph::Usage to pipeline stage, access and image
// layout in one table, turns each batch of the graph's barriers (before a pass, at each of its
// steps, at the frame's end for the host) into one vkCmdPipelineBarrier2, and wraps every pass in
// a debug label and a GPU timestamp pair.
#pragma once

#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "gpu/context.h"
#include "graph/framegraph.h"

namespace stepmap::gpu {

struct UsageScope {
    VkPipelineStageFlags2 stages;
    VkAccessFlags2 access;
    VkImageLayout layout; // for images
};

// The one table: stage, access and layout of every usage.
UsageScope usageScope(graph::Usage usage);

// What a graph resource is on the GPU.
struct GraphResource {
    VkBuffer buffer = VK_NULL_HANDLE;
    VkImage image = VK_NULL_HANDLE;
    VkImageAspectFlags aspect = VK_IMAGE_ASPECT_COLOR_BIT;
};

// GPU timestamps, two per pass, read back after the frame's fence.
struct PassTimer {
    VkQueryPool pool = VK_NULL_HANDLE;
    uint32_t capacity = 0;                // passes
    std::vector<char> written;            // per pass slot: timestamps recorded this submit
    double nanosecondsPerTick = 1.0;
};

// Room for `passCount` passes' timestamps; an empty timer (no pool) on a device without
// timestamps. The query pool is counted (gpu/live_objects.h); an Error when it cannot be made.
Expected<PassTimer> createPassTimer(const Context& ctx, uint32_t passCount);
void destroyPassTimer(const Context& ctx, PassTimer& timer);
void resetPassTimer(VkCommandBuffer cmd, PassTimer& timer);
// Milliseconds per pass slot for this submit; 0 for passes that did not run.
std::vector<double> readPassTimes(const Context& ctx, const PassTimer& timer);

class VulkanExecutor final : public graph::Executor {
  public:
    // `resources` is indexed by graph ResourceId; parameters have empty entries.
    VulkanExecutor(const Context& ctx, VkCommandBuffer cmd, const std::vector<GraphResource>& resources, PassTimer* timer);
    void barrier(const std::vector<graph::Barrier>& barriers) override;
    void beginPass(const graph::PassInfo& pass) override;
    void endPass(const graph::PassInfo& pass) override;
    void* userData() override { return &cmd_; }

  private:
    const Context& ctx_;
    VkCommandBuffer cmd_;
    const std::vector<GraphResource>& resources_;
    PassTimer* timer_;
};

} // namespace stepmap::gpu
