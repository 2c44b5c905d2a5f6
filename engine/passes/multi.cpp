#include "passes/multi.h"

#include <cstring>

namespace stepmap::passes {
namespace {

float fixedToFloat(uint32_t lo, uint32_t hi) {
    return float(hi) * 4294967296.0f + float(lo);
}

} // namespace

Expected<MultiPass> createMultiPass(const gpu::Context& ctx, bool perLight) {
    MultiPass p;
    const auto SB = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, UB = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
    const auto TB = VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER; // light_accumulate.comp reads the mesh as texels (passes/light.h)
    if (perLight) {
        auto accumulate = gpu::createComputePipeline(
            ctx, {"light_accumulate.comp", {UB, TB, TB, TB, SB, UB}, 0, {STEPMAP_WG_LINEAR, 1, 1}, {}});
        if (!accumulate) return accumulate.error();
        p.accumulate = *accumulate;
    }
    auto sources = gpu::createComputePipeline(ctx, {"propagate_multi_sources.comp",
                                                    {UB, SB, SB, SB, SB, SB, SB},
                                                    sizeof(shader::MultiPush),
                                                    {STEPMAP_WG_LINEAR, 1, 1},
                                                    {}});
    if (!sources) {
        destroyMultiPass(ctx, p);
        return sources.error();
    }
    p.sources = *sources;
    return p;
}

void destroyMultiPass(const gpu::Context& ctx, MultiPass& p) {
    if (p.accumulate.pipeline) gpu::destroyComputePipeline(ctx, p.accumulate);
    if (p.sources.pipeline) gpu::destroyComputePipeline(ctx, p.sources);
}

VkDeviceSize multiLightStride(const gpu::Context& ctx) {
    VkDeviceSize align = std::max<VkDeviceSize>(ctx.properties.limits.minUniformBufferOffsetAlignment, 16);
    return (sizeof(shader::LightList) + align - 1) / align * align;
}

void writeMultiLights(const gpu::Context& ctx, FrameResources& r, const shader::LightList& lights) {
    if (!r.buffer(Res::mapLights).mapped) return;
    const VkDeviceSize stride = multiLightStride(ctx);
    for (int k = 0; k < lights.count.x && k < int(r.info.stepMaps); ++k) {
        shader::LightList one{};
        one.count = glm::ivec4(1, 0, 0, 0);
        one.lights[0] = lights.lights[k];
        std::memcpy(static_cast<char*>(r.buffer(Res::mapLights).mapped) + VkDeviceSize(k) * stride, &one, sizeof one);
    }
}

namespace {

void recordMultiSources(RecordContext& r, const MultiPass& p, const MultiClusters& clusters) {
    const FrameInfo& f = r.info();
    VkCommandBuffer cmd = r.cmd();
    const uint32_t planes = f.stepMaps;
    shader::MultiPush push{};
    push.mode = glm::uvec4(STEPMAP_MULTI_CLUSTERS, 0, planes, f.channels);
    push.tangent = glm::vec4(clusters.tangent, 0.0f);
    push.bitangent = glm::vec4(clusters.bitangent, 0.0f);
    auto sources = [&] {
        r.step(p.steps.sources);
        gpu::bindCompute(r.ctx(), cmd, p.sources,
                         {&r.buffer(Res::gridParams), &r.buffer(Res::voxelFlags), &r.buffer(Res::sourceDepth),
                          &r.buffer(Res::mapLightSums), &r.buffer(Res::stepMap), &r.buffer(Res::multiShares),
                          &r.buffer(Res::mapSources)},
                         &push);
        gpu::dispatchThreads(cmd, p.sources, {f.voxelCount(), 1, 1});
    };
    if (!f.perLightMaps) {
        r.step(p.steps.clearShares);
        vkCmdFillBuffer(cmd, r.buffer(Res::multiShares).buffer, 0, VK_WHOLE_SIZE, 0);
        sources();
        return;
    }
    const VkDeviceSize stride = multiLightStride(r.ctx());
    for (uint32_t k = 0; k < planes; ++k) {
        r.step(p.steps.clearSums); // after the previous light's sources read them
        vkCmdFillBuffer(cmd, r.buffer(Res::mapLightSums).buffer, 0, VK_WHOLE_SIZE, 0);
        r.step(p.steps.accumulate);
        gpu::bindCompute(r.ctx(), cmd, p.accumulate,
                         {&r.buffer(Res::gridParams), r.texels(Res::weldedPositions), r.texels(Res::weldedIndices),
                          r.texels(Res::surfaceBits), &r.buffer(Res::mapLightSums),
                          gpu::BufferBinding(r.buffer(Res::mapLights), VkDeviceSize(k) * stride, sizeof(shader::LightList))});
        gpu::dispatchThreads(cmd, p.accumulate, {f.triangleCount, 1, 1});
        push.mode = glm::uvec4(STEPMAP_MULTI_LIGHT, k, planes, f.channels);
        sources();
    }
}

} // namespace

graph::PassId addMultiSourcesPass(PassGraph& graph, MultiPass& p, const MultiClusters& clusters) {
    PassDeclaration pass =
        graph.addPass("multisources", [&p, &clusters](RecordContext& r) { recordMultiSources(r, p, clusters); });
    pass.read({Res::geometry, Res::light}, Usage::ParameterRead)
        .read({Res::gridParams, Res::mapLights}, Usage::UniformRead)
        .read({Res::weldedPositions, Res::weldedIndices, Res::voxelFlags, Res::surfaceBits, Res::sourceDepth},
              Usage::StorageRead)
        .write({Res::stepMap, Res::mapSources}, Usage::StorageWrite) // every plane of stepMap, so propagate follows
        .write({Res::mapLightSums, Res::multiShares}, Usage::StorageReadWrite);
    p.steps.clearShares = pass.step("clearShares").write(Res::multiShares, Usage::TransferDst);
    p.steps.clearSums = pass.step("clearSums").write(Res::mapLightSums, Usage::TransferDst);
    p.steps.accumulate = pass.step("accumulate").write(Res::mapLightSums, Usage::StorageReadWrite);
    p.steps.sources = pass.step("sources")
                          .read(Res::mapLightSums, Usage::StorageRead)
                          .write({Res::stepMap, Res::mapSources}, Usage::StorageWrite)
                          .write(Res::multiShares, Usage::StorageReadWrite);
    return pass;
}

std::vector<float> multiWeights(const FrameResources& r) {
    std::vector<float> weights(r.info.stepMaps, 1.0f);
    if (r.info.perLightMaps || !r.buffer(Res::multiShares).mapped) return weights;
    const auto* shares = static_cast<const shader::MultiShares*>(r.buffer(Res::multiShares).mapped);
    std::vector<uint64_t> sums(r.info.stepMaps);
    uint64_t total = 0;
    for (uint32_t k = 0; k < r.info.stepMaps; ++k) {
        glm::uvec4 pair = shares->sums[k / 2];
        sums[k] = k % 2 == 0 ? (uint64_t(pair.y) << 32 | pair.x) : (uint64_t(pair.w) << 32 | pair.z);
        total += sums[k];
    }
    const float all = fixedToFloat(uint32_t(total), uint32_t(total >> 32));
    for (uint32_t k = 0; k < r.info.stepMaps; ++k)
        if (all > 0.0f) weights[k] = fixedToFloat(uint32_t(sums[k]), uint32_t(sums[k] >> 32)) / all;
    return weights;
}

} // namespace stepmap::passes
