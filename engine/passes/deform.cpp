#include "passes/deform.h"

#include <cstring>
#include <string>
#include <vector>

namespace stepmap::passes {


bool weldIsIdentity(const Mesh& mesh) {
    if (mesh.weldIndex.size() != mesh.weldedPositions.size()) return false;
    for (size_t v = 0; v < mesh.weldIndex.size(); ++v)
        if (mesh.weldIndex[v] != v) return false;
    return true;
}

Expected<DeformPass> createDeformPass(const gpu::Context& ctx, bool animated, bool drawFromWelded) {
    DeformPass p;
    p.animated = animated;
    p.drawFromWelded = drawFromWelded && !animated;
    const uint32_t direct = p.drawFromWelded ? 1u : 0u;
    const auto SB = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, UB = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
    const auto TB = VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER; // gathers read texels (passes/light.h)
    const uint32_t mode = animated ? 1u : 0u;
    auto vertices = gpu::createComputePipeline(
        ctx, {"deform.comp", {UB, TB, SB, SB, SB, SB, SB, SB, SB, TB, SB}, 0, {STEPMAP_WG_LINEAR, 1, 1},
              {/* ANIMATED = */ mode, /* WRITE_DRAW = */ direct}});
    if (!vertices) return vertices.error();
    p.vertices = *vertices;
    if (!p.drawFromWelded) {
        auto draw = gpu::createComputePipeline(
            ctx, {"deform_draw.comp", {UB, SB, SB, SB, SB, SB, SB, SB, SB, SB, SB}, 0, {STEPMAP_WG_LINEAR, 1, 1}, {/* ANIMATED = */ mode}});
        if (!draw) return draw.error();
        p.draw = *draw;
    }
    auto fit = gpu::createComputePipeline(ctx, {"deform_fit.comp", {UB, SB, SB}, 0, {1, 1, 1}, {}});
    if (!fit) return fit.error();
    p.fit = *fit;
    return p;
}

void destroyDeformPass(const gpu::Context& ctx, DeformPass& p) {
    gpu::destroyComputePipeline(ctx, p.vertices);
    if (p.draw.pipeline) gpu::destroyComputePipeline(ctx, p.draw);
    gpu::destroyComputePipeline(ctx, p.fit);
}

namespace {

std::vector<gpu::Buffer*> allBuffers(DeformResources& d) {
    return {&d.params,       &d.restPositions,  &d.restNormals,  &d.skins, &d.jointMatrices,
            &d.morphWeights, &d.positionDeltas, &d.normalDeltas, &d.bounds};
}

std::vector<glm::vec4> padded(const std::vector<glm::vec3>& v, float w) {
    std::vector<glm::vec4> out(v.size());
    for (size_t i = 0; i < v.size(); ++i) out[i] = glm::vec4(v[i], w);
    return out;
}

} // namespace

Expected<DeformResources> createDeformResources(const gpu::Context& ctx, const Mesh& mesh, bool animated) {
    DeformResources d;
    d.animated = animated;
    const MeshAnimation* anim = animated ? mesh.animation.get() : nullptr;
    if (animated && !anim) return makeError("the mesh has no glTF animation data");
    const size_t welded = mesh.weldedPositions.size(), render = mesh.positions.size();
    using gpu::MemoryKind;
    const auto SB = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, TB = VK_BUFFER_USAGE_STORAGE_TEXEL_BUFFER_BIT;
    d.renderVertexCount = uint32_t(render);
    d.jointCount = anim ? uint32_t(anim->jointNodes.size()) : 0;
    d.morphTargets = anim ? uint32_t(anim->morphTargets) : 0;

    struct Item {
        gpu::Buffer* buffer;
        uint64_t size;
        VkBufferUsageFlags usage;
        MemoryKind kind;
        const char* name;
    };
    const Item items[] = {
        {&d.params, sizeof(shader::DeformParams), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, MemoryKind::HostVisible, "deformParams"},
        {&d.restPositions, welded * 16, SB | TB, MemoryKind::DeviceLocal, "deformRestPositions"},
        {&d.restNormals, render * 16, SB | TB, MemoryKind::DeviceLocal, "deformRestNormals"},
        {&d.skins, animated ? welded * sizeof(shader::Skin) : 16, SB, MemoryKind::DeviceLocal, "deformSkins"},
        {&d.jointMatrices, animated ? std::max<uint64_t>(d.jointCount, 1) * 64 : 64, SB, MemoryKind::HostVisible, "deformJointMatrices"},
        {&d.morphWeights, std::max<uint64_t>(d.morphTargets, 1) * 4, SB, MemoryKind::HostVisible, "deformMorphWeights"},
        {&d.positionDeltas, std::max<uint64_t>(d.morphTargets * welded * 16, 16), SB, MemoryKind::DeviceLocal, "deformPositionDeltas"},
        {&d.normalDeltas, std::max<uint64_t>(d.morphTargets * render * 16, 16), SB, MemoryKind::DeviceLocal, "deformNormalDeltas"},
        {&d.bounds, sizeof(shader::DeformBounds), SB, MemoryKind::HostVisible, "deformBounds"},
    };
    for (const Item& it : items) {
        auto b = gpu::createBuffer(ctx, it.size, it.usage, it.kind, it.name);
        if (!b) {
            destroyDeformResources(ctx, d);
            return b.error();
        }
        *it.buffer = *b;
        if (it.kind == MemoryKind::HostVisible && !it.buffer->mapped) {
            destroyDeformResources(ctx, d);
            return makeError(std::string("buffer ") + it.name + " needs host-visible coherent memory, which this device lacks");
        }
    }
    // One element per welded vertex, as weldedPositions, whose count passes::createMeshViews has
    // checked against the device's texel-buffer limit.
    d.restPositionTexels = gpu::createTexelView(ctx, d.restPositions, VK_FORMAT_R32G32B32A32_SFLOAT, "deformRestPositionTexels");
    // One element per render vertex: passes::createMeshViews has checked that count too.
    d.restNormalTexels = gpu::createTexelView(ctx, d.restNormals, VK_FORMAT_R32G32B32A32_SFLOAT, "deformRestNormalTexels");
    Status s;
    auto upload = [&](gpu::Buffer& b, const void* data, size_t bytes) {
        if (s && bytes > 0) s = gpu::uploadBuffer(ctx, b, data, bytes);
    };
    if (animated) {
        std::vector<glm::vec4> rest = padded(anim->bindPositions, 1.0f);
        std::vector<glm::vec4> normals = padded(anim->bindNormals, 0.0f);
        std::vector<shader::Skin> skins(welded);
        for (size_t i = 0; i < welded; ++i) skins[i] = {anim->joints[i], anim->weights[i]};
        std::vector<glm::vec4> pd = padded(anim->positionDeltas, 0.0f), nd = padded(anim->normalDeltas, 0.0f);
        upload(d.restPositions, rest.data(), rest.size() * 16);
        upload(d.restNormals, normals.data(), normals.size() * 16);
        upload(d.skins, skins.data(), skins.size() * sizeof(shader::Skin));
        upload(d.positionDeltas, pd.data(), pd.size() * 16);
        upload(d.normalDeltas, nd.data(), nd.size() * 16);
    } else {
        std::vector<glm::vec4> rest = padded(mesh.weldedPositions, 1.0f), normals = padded(mesh.normals, 0.0f);
        upload(d.restPositions, rest.data(), rest.size() * 16);
        upload(d.restNormals, normals.data(), normals.size() * 16);
    }
    if (!s) {
        destroyDeformResources(ctx, d);
        return s.error();
    }
    return d;
}

void destroyDeformResources(const gpu::Context& ctx, DeformResources& d) {
    for (VkBufferView* view : {&d.restPositionTexels, &d.restNormalTexels}) gpu::destroyTexelView(ctx, *view);
    for (gpu::Buffer* b : allBuffers(d)) gpu::destroyBuffer(ctx, *b);
}

void writeDeformFrame(DeformResources& d, const shader::DeformParams& params, const Pose* pose) {
    std::memcpy(d.params.mapped, &params, sizeof params);
    if (!pose) return;
    if (d.jointCount > 0 && pose->jointMatrices.size() >= d.jointCount)
        std::memcpy(d.jointMatrices.mapped, pose->jointMatrices.data(), size_t(d.jointCount) * 64);
    if (d.morphTargets > 0 && pose->morphWeights.size() >= d.morphTargets)
        std::memcpy(d.morphWeights.mapped, pose->morphWeights.data(), size_t(d.morphTargets) * 4);
}

shader::DeformBounds readDeformBounds(const DeformResources& d) {
    shader::DeformBounds b;
    std::memcpy(&b, d.bounds.mapped, sizeof b);
    return b;
}

void recordDeform(const gpu::Context& ctx, VkCommandBuffer cmd, const DeformPass& p, const DeformResources& d,
                  const FrameResources& r) {
    vkCmdFillBuffer(cmd, d.bounds.buffer, 0, 16, STEPMAP_BOUNDS_MIN_INIT);
    vkCmdFillBuffer(cmd, d.bounds.buffer, 16, 16, STEPMAP_BOUNDS_MAX_INIT);
    gpu::transferToComputeBarrier(ctx, cmd);
    gpu::bindCompute(ctx, cmd, p.vertices,
                     {&d.params, d.restPositionTexels, &d.skins, &d.jointMatrices, &d.morphWeights, &d.positionDeltas,
                      &r.weldedPositions, &d.bounds, &r.drawPositions, d.restNormalTexels, &r.drawNormals});
    const uint32_t perThread = STEPMAP_DEFORM_VERTICES_PER_THREAD;
    gpu::dispatchThreads(cmd, p.vertices, {(r.weldedVertexCount + perThread - 1) / perThread, 1, 1});
    gpu::computeToComputeBarrier(ctx, cmd);
    gpu::bindCompute(ctx, cmd, p.fit, {&d.params, &d.bounds, &r.gridParams});
    vkCmdDispatch(cmd, 1, 1, 1);
    if (!p.drawFromWelded) {
        gpu::bindCompute(ctx, cmd, p.draw,
                         {&d.params, &r.weldedPositions, &r.drawWeldIds, &d.restPositions, &d.restNormals, &d.skins,
                          &d.jointMatrices, &d.morphWeights, &d.normalDeltas, &r.drawPositions, &r.drawNormals});
        gpu::dispatchThreads(cmd, p.draw, {d.renderVertexCount, 1, 1});
    }

    // The fit's write of GridParams.origin is read as a uniform by every later pass. The graph
    // treats GridParams as a host parameter, so this one barrier lives here.
    VkBufferMemoryBarrier2 bb{VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER_2};
    bb.srcStageMask = VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT;
    bb.srcAccessMask = VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT;
    bb.dstStageMask = VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_2_VERTEX_SHADER_BIT |
                      VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT;
    bb.dstAccessMask = VK_ACCESS_2_UNIFORM_READ_BIT | VK_ACCESS_2_SHADER_STORAGE_READ_BIT;
    bb.srcQueueFamilyIndex = bb.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    bb.buffer = r.gridParams.buffer;
    bb.offset = 0;
    bb.size = VK_WHOLE_SIZE;
    VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
    dep.bufferMemoryBarrierCount = 1;
    dep.pBufferMemoryBarriers = &bb;
    ctx.cmdPipelineBarrier2(cmd, &dep);
}

} // namespace stepmap::passes
