#include "passes/light.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "passes/lit_mesh.h"

namespace stepmap::passes {

LightTypes lightTypesOf(const shader::LightList& list, bool pairs) {
    LightTypes lights;
    lights.pairs = pairs;
    lights.count = std::clamp(list.count.x, 0, STEPMAP_MAX_LIGHTS);
    for (int l = 0; l < lights.count; ++l) lights.types |= (uint32_t(list.lights[l].place.w) & 3u) << (2 * l);
    return lights;
}

Expected<LightPass> createLightPass(const gpu::Context& ctx, LightTypes lights) {
    LightPass p;
    const auto SB = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, UB = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
    const auto TB = VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER;
    auto sources = gpu::createComputePipeline(ctx, {"light_sources.comp", {UB, TB, SB, SB, SB, SB}, 0, {STEPMAP_WG_LINEAR, 1, 1}, {}});
    if (!sources) return sources.error();
    p.sources = *sources;
    if (Status s = useLightTypes(ctx, p, lights); !s) {
        destroyLightPass(ctx, p);
        return s.error();
    }
    return p;
}

Status useLightTypes(const gpu::Context& ctx, LightPass& p, LightTypes lights) {
    for (const auto& [types, pipeline] : p.variants) {
        if (types == lights) {
            p.accumulate = pipeline;
            p.current = lights;
            return {};
        }
    }
    const auto SB = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, UB = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
    const auto TB = VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER;
    std::vector<uint32_t> constants(3);
    constants[STEPMAP_LIGHT_SPEC_COUNT] = uint32_t(lights.count);
    constants[STEPMAP_LIGHT_SPEC_TYPES] = lights.types;
    constants[STEPMAP_LIGHT_SPEC_PAIRS] = lights.pairs ? 1u : 0u;
    auto accumulate = gpu::createComputePipeline(
        ctx, {"light_accumulate.comp", {UB, TB, TB, TB, SB, UB}, 0, {STEPMAP_WG_LINEAR, 1, 1}, constants});
    if (!accumulate) return accumulate.error();
    p.variants.emplace_back(lights, *accumulate);
    p.accumulate = *accumulate;
    p.current = lights;
    return {};
}

namespace {

// Bits 0-9 of v spread to every third bit.
uint64_t spreadBits(uint32_t v) {
    uint64_t x = v & 0x3ffu;
    x = (x | x << 16) & 0x30000ffull;
    x = (x | x << 8) & 0x300f00full;
    x = (x | x << 4) & 0x30c30c3ull;
    x = (x | x << 2) & 0x9249249ull;
    return x;
}

} // namespace

std::vector<uint32_t> spatialTriangleOrder(const Mesh& mesh) { return spatialTriangleOrder(mesh, weldedTriangles(mesh)); }

std::vector<uint32_t> spatialTriangleOrder(const Mesh& mesh, const std::vector<uint32_t>& welded) {
    const size_t triangles = welded.size() / 3;
    Bounds box = mesh.bounds();
    const glm::vec3 extent = glm::max(box.max - box.min, glm::vec3(1e-30f));
    std::vector<std::pair<uint64_t, uint32_t>> keys(triangles);
    for (size_t t = 0; t < triangles; ++t) {
        glm::vec3 c(0.0f);
        for (int k = 0; k < 3; ++k) c += mesh.weldedPositions[welded[3 * t + k]];
        const glm::vec3 f = glm::clamp((c / 3.0f - box.min) / extent, 0.0f, 1.0f) * 1023.0f;
        const uint64_t code = spreadBits(uint32_t(f.x)) | spreadBits(uint32_t(f.y)) << 1 | spreadBits(uint32_t(f.z)) << 2;
        keys[t] = {code, uint32_t(t)}; // ties keep the mesh's order
    }
    std::sort(keys.begin(), keys.end());
    std::vector<uint32_t> order(triangles);
    for (size_t k = 0; k < triangles; ++k) order[k] = keys[k].second;
    return order;
}

bool useTrianglePairs(const Mesh& mesh, float voxelSize) { return useTrianglePairs(mesh, weldedTriangles(mesh), voxelSize); }

bool useTrianglePairs(const Mesh& mesh, const std::vector<uint32_t>& welded, float voxelSize) {
    const size_t triangles = welded.size() / 3;
    if (triangles < 2) return false;
    std::vector<float> longest(triangles);
    for (size_t t = 0; t < triangles; ++t) {
        glm::vec3 lo(INFINITY), hi(-INFINITY);
        for (int k = 0; k < 3; ++k) {
            const glm::vec3 p = mesh.weldedPositions[welded[3 * t + k]];
            lo = glm::min(lo, p);
            hi = glm::max(hi, p);
        }
        const glm::vec3 e = hi - lo;
        longest[t] = std::max(e.x, std::max(e.y, e.z));
    }
    std::nth_element(longest.begin(), longest.begin() + triangles / 2, longest.end());
    return longest[triangles / 2] < voxelSize;
}

void destroyLightPass(const gpu::Context& ctx, LightPass& p) {
    for (auto& [types, pipeline] : p.variants) gpu::destroyComputePipeline(ctx, pipeline);
    gpu::destroyComputePipeline(ctx, p.sources);
    p = LightPass{};
}

namespace {

void recordLight(RecordContext& r, const LightPass& p) {
    const FrameInfo& f = r.info();
    VkCommandBuffer cmd = r.cmd();
    r.step(p.steps.clear);
    vkCmdFillBuffer(cmd, r.buffer(Res::lightSums).buffer, 0, VK_WHOLE_SIZE, 0);
    vkCmdFillBuffer(cmd, r.buffer(Res::sourceCounters).buffer, 0, VK_WHOLE_SIZE, 0);
    // a and w start at +inf (not a source); light_sources.comp writes only the sources.
    const uint32_t infinity = 0x7f800000u;
    const VkDeviceSize plane = VkDeviceSize(f.voxelCount()) * 4;
    vkCmdFillBuffer(cmd, r.buffer(Res::sourceDepth).buffer, 0, plane, infinity);
    vkCmdFillBuffer(cmd, r.buffer(Res::stepMap).buffer, 0, plane * f.channels, infinity);
    r.step(p.steps.accumulate);
    gpu::bindCompute(r.ctx(), cmd, p.accumulate,
                     {&r.buffer(Res::gridParams), r.texels(Res::weldedPositions), r.texels(Res::weldedIndices),
                      r.texels(Res::surfaceBits), &r.buffer(Res::lightSums), &r.buffer(Res::lightList)});
    gpu::dispatchThreads(cmd, p.accumulate, {p.current.pairs ? (f.triangleCount + 1) / 2 : f.triangleCount, 1, 1});
    r.step(p.steps.sources);
    gpu::bindCompute(r.ctx(), cmd, p.sources,
                     {&r.buffer(Res::gridParams), r.texels(Res::surfaceBits), &r.buffer(Res::lightSums),
                      &r.buffer(Res::sourceDepth), &r.buffer(Res::stepMap), &r.buffer(Res::sourceCounters)});
    gpu::dispatchThreads(cmd, p.sources, {uint32_t(f.grid.dims.x) * uint32_t(f.grid.dims.y), 1, 1});
}

} // namespace

graph::PassId addLightPass(PassGraph& graph, LightPass& p) {
    PassDeclaration pass = graph.addPass("light", [&p](RecordContext& r) { recordLight(r, p); });
    pass.read({Res::geometry, Res::light}, Usage::ParameterRead)
        .read({Res::gridParams, Res::lightList}, Usage::UniformRead)
        .read({Res::weldedPositions, Res::weldedIndices, Res::surfaceBits}, Usage::StorageRead)
        .write({Res::lightSums, Res::sourceDepth, Res::stepMap, Res::sourceCounters}, Usage::StorageWrite);
    p.steps.clear = pass.step("clear").write({Res::lightSums, Res::sourceCounters, Res::sourceDepth, Res::stepMap},
                                             Usage::TransferDst);
    p.steps.accumulate = pass.step("accumulate").write(Res::lightSums, Usage::StorageReadWrite);
    p.steps.sources = pass.step("sources")
                          .read(Res::lightSums, Usage::StorageRead)
                          .write({Res::sourceDepth, Res::stepMap}, Usage::StorageWrite)
                          .write(Res::sourceCounters, Usage::StorageReadWrite);
    return pass;
}

} // namespace stepmap::passes
