#include "passes/light.h"

#include <algorithm>
#include <numeric>

namespace stepmap::passes {

namespace {

// Bits 0-9 of v spread to bits 0, 3, 6, ... 27.
uint32_t spreadBits(uint32_t v) {
    v &= 0x3FFu;
    v = (v | (v << 16)) & 0x030000FFu;
    v = (v | (v << 8)) & 0x0300F00Fu;
    v = (v | (v << 4)) & 0x030C30C3u;
    v = (v | (v << 2)) & 0x09249249u;
    return v;
}

} // namespace

std::vector<uint32_t> lightTriangleOrder(std::span<const glm::vec3> positions, std::span<const uint32_t> indices) {
    const size_t triangles = indices.size() / 3;
    glm::vec3 lo(0.0f), hi(0.0f);
    if (!positions.empty()) lo = hi = positions[0];
    for (const glm::vec3& p : positions) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    const float extent = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
    const float toCell = extent > 0.0f ? 1023.0f / extent : 0.0f;
    std::vector<uint32_t> code(triangles);
    for (size_t t = 0; t < triangles; ++t) {
        const glm::vec3 c = (positions[indices[3 * t]] + positions[indices[3 * t + 1]] + positions[indices[3 * t + 2]]) / 3.0f;
        const glm::uvec3 cell = glm::uvec3(glm::clamp((c - lo) * toCell, 0.0f, 1023.0f));
        code[t] = spreadBits(cell.x) | (spreadBits(cell.y) << 1) | (spreadBits(cell.z) << 2);
    }
    std::vector<uint32_t> order(triangles);
    std::iota(order.begin(), order.end(), 0u);
    std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return code[a] < code[b]; });
    std::vector<uint32_t> sorted(3 * triangles);
    for (size_t i = 0; i < triangles; ++i)
        for (int k = 0; k < 3; ++k) sorted[3 * i + k] = indices[3 * size_t(order[i]) + k];
    return sorted;
}

bool subgroupMergeSupported(const gpu::Context& ctx) {
    VkPhysicalDeviceSubgroupProperties subgroup{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_PROPERTIES};
    VkPhysicalDeviceProperties2 props{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &subgroup};
    vkGetPhysicalDeviceProperties2(ctx.physicalDevice, &props);
    const VkSubgroupFeatureFlags need =
        VK_SUBGROUP_FEATURE_BASIC_BIT | VK_SUBGROUP_FEATURE_VOTE_BIT | VK_SUBGROUP_FEATURE_ARITHMETIC_BIT;
    return (subgroup.supportedStages & VK_SHADER_STAGE_COMPUTE_BIT) != 0 && (subgroup.supportedOperations & need) == need;
}

Expected<LightPass> createLightPass(const gpu::Context& ctx, bool allowSubgroupMerge) {
    LightPass p;
    const auto SB = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, UB = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
    p.subgroupMerge = allowSubgroupMerge && subgroupMergeSupported(ctx);
    const char* accumulateShader = p.subgroupMerge ? "light_accumulate_merge.comp" : "light_accumulate.comp";
    auto accumulate = gpu::createComputePipeline(ctx, {accumulateShader, {UB, SB, SB, SB, SB, UB}, 0, {STEPMAP_WG_LINEAR, 1, 1}, {}});
    if (!accumulate) return accumulate.error();
    p.accumulate = *accumulate;
    auto sources = gpu::createComputePipeline(ctx, {"light_sources.comp", {UB, SB, SB, SB, SB, SB}, 0, {STEPMAP_WG_LINEAR, 1, 1}, {}});
    if (!sources) return sources.error();
    p.sources = *sources;
    return p;
}

void destroyLightPass(const gpu::Context& ctx, LightPass& p) {
    gpu::destroyComputePipeline(ctx, p.accumulate);
    gpu::destroyComputePipeline(ctx, p.sources);
}

void recordLight(const gpu::Context& ctx, VkCommandBuffer cmd, const LightPass& p, const FrameResources& r) {
    vkCmdFillBuffer(cmd, r.accum.buffer, 0, VK_WHOLE_SIZE, 0);
    vkCmdFillBuffer(cmd, r.sourceCounters.buffer, 0, VK_WHOLE_SIZE, 0);
    transferToComputeBarrier(ctx, cmd);
    gpu::bindCompute(ctx, cmd, p.accumulate, {&r.gridParams, &r.weldedPositions, &r.lightIndices, &r.surfaceBits, &r.accum, &r.lightList});
    gpu::dispatchThreads(cmd, p.accumulate, {r.triangleCount, 1, 1});
    gpu::computeToComputeBarrier(ctx, cmd);
    gpu::bindCompute(ctx, cmd, p.sources, {&r.gridParams, &r.flags, &r.accum, &r.sourceDepth, &r.stepMap, &r.sourceCounters});
    gpu::dispatchThreads(cmd, p.sources, {r.voxelCount(), 1, 1});
}

} // namespace stepmap::passes
