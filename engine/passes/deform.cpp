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

std::vector<glm::vec4> padded(const std::vector<glm::vec3>& v, float w) {
    std::vector<glm::vec4> out(v.size());
    for (size_t i = 0; i < v.size(); ++i) out[i] = glm::vec4(v[i], w);
    return out;
}

} // namespace

Status uploadDeformRest(const gpu::Context& ctx, FrameResources& r, const Mesh& mesh, bool skinned) {
    const MeshAnimation* anim = skinned ? mesh.animation.get() : nullptr;
    if (skinned && !anim) return makeError("the mesh has no glTF animation data");
    Status s;
    auto upload = [&](Res res, const void* data, size_t bytes) {
        if (s && bytes > 0) s = gpu::uploadBuffer(ctx, r.buffer(res), data, bytes);
    };
    if (skinned) {
        const size_t welded = mesh.weldedPositions.size();
        std::vector<glm::vec4> rest = padded(anim->bindPositions, 1.0f);
        std::vector<glm::vec4> normals = padded(anim->bindNormals, 0.0f);
        std::vector<shader::Skin> skins(welded);
        for (size_t i = 0; i < welded; ++i) skins[i] = {anim->joints[i], anim->weights[i]};
        std::vector<glm::vec4> pd = padded(anim->positionDeltas, 0.0f), nd = padded(anim->normalDeltas, 0.0f);
        upload(Res::deformRestPositions, rest.data(), rest.size() * 16);
        upload(Res::deformRestNormals, normals.data(), normals.size() * 16);
        upload(Res::deformSkins, skins.data(), skins.size() * sizeof(shader::Skin));
        upload(Res::deformPositionDeltas, pd.data(), pd.size() * 16);
        upload(Res::deformNormalDeltas, nd.data(), nd.size() * 16);
    } else {
        std::vector<glm::vec4> rest = padded(mesh.weldedPositions, 1.0f), normals = padded(mesh.normals, 0.0f);
        upload(Res::deformRestPositions, rest.data(), rest.size() * 16);
        upload(Res::deformRestNormals, normals.data(), normals.size() * 16);
    }
    return s;
}

void writeDeformFrame(FrameResources& r, const shader::DeformParams& params, const Pose* pose) {
    std::memcpy(r.buffer(Res::deformParams).mapped, &params, sizeof params);
    if (!pose) return;
    const FrameInfo& f = r.info;
    if (f.jointCount > 0 && pose->jointMatrices.size() >= f.jointCount)
        std::memcpy(r.buffer(Res::deformJointMatrices).mapped, pose->jointMatrices.data(), size_t(f.jointCount) * 64);
    if (f.morphTargets > 0 && pose->morphWeights.size() >= f.morphTargets)
        std::memcpy(r.buffer(Res::deformMorphWeights).mapped, pose->morphWeights.data(), size_t(f.morphTargets) * 4);
}

shader::DeformBounds readDeformBounds(const FrameResources& r) {
    shader::DeformBounds b;
    std::memcpy(&b, r.buffer(Res::deformBounds).mapped, sizeof b);
    return b;
}

void recordDeform(const gpu::Context& ctx, VkCommandBuffer cmd, const DeformPass& p, const FrameResources& r) {
    const gpu::Buffer& bounds = r.buffer(Res::deformBounds);
    vkCmdFillBuffer(cmd, bounds.buffer, 0, 16, STEPMAP_BOUNDS_MIN_INIT);
    vkCmdFillBuffer(cmd, bounds.buffer, 16, 16, STEPMAP_BOUNDS_MAX_INIT);
    gpu::transferToComputeBarrier(ctx, cmd);
    gpu::bindCompute(ctx, cmd, p.vertices,
                     {&r.buffer(Res::deformParams), r.texels(Res::deformRestPositions), &r.buffer(Res::deformSkins),
                      &r.buffer(Res::deformJointMatrices), &r.buffer(Res::deformMorphWeights), &r.buffer(Res::deformPositionDeltas),
                      &r.buffer(Res::weldedPositions), &bounds, &r.buffer(Res::drawPositions), r.texels(Res::deformRestNormals),
                      &r.buffer(Res::drawNormals)});
    const uint32_t perThread = STEPMAP_DEFORM_VERTICES_PER_THREAD;
    gpu::dispatchThreads(cmd, p.vertices, {(r.info.weldedVertexCount + perThread - 1) / perThread, 1, 1});
    gpu::computeToComputeBarrier(ctx, cmd);
    gpu::bindCompute(ctx, cmd, p.fit, {&r.buffer(Res::deformParams), &bounds, &r.buffer(Res::gridParams)});
    vkCmdDispatch(cmd, 1, 1, 1);
    if (!p.drawFromWelded) {
        gpu::bindCompute(ctx, cmd, p.draw,
                         {&r.buffer(Res::deformParams), &r.buffer(Res::weldedPositions), &r.buffer(Res::drawWeldIds),
                          &r.buffer(Res::deformRestPositions), &r.buffer(Res::deformRestNormals), &r.buffer(Res::deformSkins),
                          &r.buffer(Res::deformJointMatrices), &r.buffer(Res::deformMorphWeights), &r.buffer(Res::deformNormalDeltas),
                          &r.buffer(Res::drawPositions), &r.buffer(Res::drawNormals)});
        gpu::dispatchThreads(cmd, p.draw, {r.info.drawVertexCount, 1, 1});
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
    bb.buffer = r.buffer(Res::gridParams).buffer;
    bb.offset = 0;
    bb.size = VK_WHOLE_SIZE;
    VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
    dep.bufferMemoryBarrierCount = 1;
    dep.pBufferMemoryBarriers = &bb;
    ctx.cmdPipelineBarrier2(cmd, &dep);
}

} // namespace stepmap::passes
