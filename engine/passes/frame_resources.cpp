#include "passes/frame_resources.h"

#include <algorithm>
#include <string>

#include "deform_shared.h"
#include "draw_shared.h"
#include "light_shared.h"
#include "multi_shared.h"
#include "passes/fluence.h"
#include "softmin_shared.h"

namespace stepmap::passes {

namespace {

// The tables' shorthands.
constexpr VkBufferUsageFlags UB = VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT;
constexpr VkBufferUsageFlags SB = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
constexpr VkBufferUsageFlags TB = VK_BUFFER_USAGE_STORAGE_TEXEL_BUFFER_BIT;
constexpr VkBufferUsageFlags VB = VK_BUFFER_USAGE_VERTEX_BUFFER_BIT;
constexpr VkBufferUsageFlags IB = VK_BUFFER_USAGE_INDEX_BUFFER_BIT;
constexpr VkBufferUsageFlags IND = VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT;
constexpr VkBufferUsageFlags TD = VK_BUFFER_USAGE_TRANSFER_DST_BIT;
constexpr VkBufferUsageFlags TS = VK_BUFFER_USAGE_TRANSFER_SRC_BIT;
constexpr gpu::MemoryKind HostVisible = gpu::MemoryKind::HostVisible;
constexpr gpu::MemoryKind DeviceLocal = gpu::MemoryKind::DeviceLocal;
constexpr VkFormat NoTexels = VK_FORMAT_UNDEFINED;
constexpr VkFormat R32F = VK_FORMAT_R32_SFLOAT;
constexpr VkFormat R32UI = VK_FORMAT_R32_UINT;
constexpr VkFormat RGBA32F = VK_FORMAT_R32G32B32A32_SFLOAT;
constexpr HostAccess GpuOnly = HostAccess::GpuOnly;
constexpr HostAccess Uploaded = HostAccess::Uploaded;
constexpr HostAccess HostWrites = HostAccess::HostWrites;
constexpr HostAccess HostReads = HostAccess::HostReads;
constexpr HostAccess HostWritesAndReads = HostAccess::HostWritesAndReads;

struct Row {
    const char* name;
    ResKind kind;
    HostAccess host;
};

#define STEPMAP_PARAMETER_ROW(name) {#name, ResKind::Parameter, GpuOnly},
#define STEPMAP_BUFFER_ROW(name, bytes, usage, memory, texels, host) {#name, ResKind::Buffer, host},
#define STEPMAP_IMAGE_ROW(name) {#name, ResKind::Image, GpuOnly},
constexpr Row kRows[] = {STEPMAP_PARAMETERS(STEPMAP_PARAMETER_ROW) STEPMAP_BUFFERS(STEPMAP_BUFFER_ROW)
                             STEPMAP_OTHER_BUFFERS(STEPMAP_BUFFER_ROW) STEPMAP_IMAGES(STEPMAP_IMAGE_ROW)};
#undef STEPMAP_PARAMETER_ROW
#undef STEPMAP_BUFFER_ROW
#undef STEPMAP_IMAGE_ROW
static_assert(std::size(kRows) == kResourceCount, "one row per Res");

} // namespace

const char* resourceName(Res r) { return kRows[size_t(r)].name; }
ResKind resourceKind(Res r) { return kRows[size_t(r)].kind; }
HostAccess hostAccess(Res r) { return kRows[size_t(r)].host; }

BufferRule bufferRule(Res r, const BufferSizes& s) {
    switch (r) {
#define STEPMAP_COUNTED_RULE(name, bytes, usage, memory, texels, host)                                                 \
    case Res::name: return {uint64_t(bytes), VkBufferUsageFlags(usage), memory, texels, true};
#define STEPMAP_OTHER_RULE(name, bytes, usage, memory, texels, host)                                                   \
    case Res::name: return {uint64_t(bytes), VkBufferUsageFlags(usage), memory, texels, false};
        STEPMAP_BUFFERS(STEPMAP_COUNTED_RULE)
        STEPMAP_OTHER_BUFFERS(STEPMAP_OTHER_RULE)
#undef STEPMAP_COUNTED_RULE
#undef STEPMAP_OTHER_RULE
    default: return {};
    }
}

Status checkTexelViewLimits(const gpu::Context& ctx, const BufferSizes& s) {
    const uint64_t limit = ctx.properties.limits.maxTexelBufferElements;
    const uint64_t stepMapValues = s.perChannel() * s.stepMaps / 4;
    if (stepMapValues > limit)
        return makeError("the grid's step map values, " + std::to_string(stepMapValues) +
                         " elements, exceed this device's texel buffer limit of " + std::to_string(limit) +
                         " (lower the resolution)");
    // The deform pass's rest data has one element per welded vertex and one per render vertex.
    const struct {
        uint64_t count;
        const char* what;
        const char* remedy;
    } views[] = {{s.litIndices, "the mesh's triangle corners (indices)", "use a smaller mesh"},
                 {s.weldedVertices, "the mesh's welded vertices", "use a smaller mesh"},
                 {s.renderVertices, "the mesh's render vertices", "use a smaller mesh"},
                 {s.columnWords, "the grid's surface bit words", "lower the resolution"}};
    for (const auto& v : views)
        if (v.count > limit)
            return makeError(std::string(v.what) + ", " + std::to_string(v.count) +
                             " elements, exceed this device's texel buffer limit of " + std::to_string(limit) + " (" +
                             v.remedy + ")");
    return {};
}

Expected<uint64_t> createFrameBuffers(const gpu::Context& ctx, const BufferSizes& sizes, FrameResources& r) {
    if (Status limits = checkTexelViewLimits(ctx, sizes); !limits) return limits.error();
    uint64_t counted = 0;
    for (size_t i = 0; i < kResourceCount; ++i) {
        const Res res = Res(i);
        if (resourceKind(res) != ResKind::Buffer) continue;
        const BufferRule rule = bufferRule(res, sizes);
        if (rule.bytes == 0) continue;
        if (rule.countedInBufferBytes) counted += rule.bytes;
        auto b = gpu::createBuffer(ctx, rule.bytes, rule.usage, rule.memory, resourceName(res));
        if (!b) {
            destroyFrameBuffers(ctx, r);
            return b.error();
        }
        r.buffers[i] = *b;
        if (rule.memory == gpu::MemoryKind::HostVisible && !b->mapped) {
            destroyFrameBuffers(ctx, r);
            return makeError(std::string("buffer ") + resourceName(res) +
                             " needs host-visible coherent memory, which this device lacks");
        }
        if (rule.texelFormat != VK_FORMAT_UNDEFINED) {
            auto view = gpu::createTexelView(ctx, r.buffers[i], rule.texelFormat, std::string(resourceName(res)) + "Texels");
            if (!view) {
                destroyFrameBuffers(ctx, r);
                return view.error();
            }
            r.texelViews[i] = *view;
        }
    }
    return counted;
}

void destroyFrameBuffers(const gpu::Context& ctx, FrameResources& r) {
    for (size_t i = 0; i < kResourceCount; ++i) {
        gpu::destroyTexelView(ctx, r.texelViews[i]);
        gpu::destroyBuffer(ctx, r.buffers[i]);
    }
}

} // namespace stepmap::passes
