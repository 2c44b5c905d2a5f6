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
        if (!draw) {
            destroyDeformPass(ctx, p);
            return draw.error();
        }
        p.draw = *draw;
    }
    auto fit = gpu::createComputePipeline(ctx, {"deform_fit.comp", {UB, SB, SB}, 0, {1, 1, 1}, {}});
    if (!fit) {
        destroyDeformPass(ctx, p);
        return fit.error();
    }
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

namespace {

void recordDeform(RecordContext& r, const DeformPass& p) {
    const FrameInfo& f = r.info();
    VkCommandBuffer cmd = r.cmd();
    r.step(p.steps.clear);
    const gpu::Buffer& bounds = r.buffer(Res::deformBounds);
    vkCmdFillBuffer(cmd, bounds.buffer, 0, 16, STEPMAP_BOUNDS_MIN_INIT);
    vkCmdFillBuffer(cmd, bounds.buffer, 16, 16, STEPMAP_BOUNDS_MAX_INIT);
    r.step(p.steps.vertices);
    gpu::bindCompute(r.ctx(), cmd, p.vertices,
                     {&r.buffer(Res::deformParams), r.texels(Res::deformRestPositions), &r.buffer(Res::deformSkins),
                      &r.buffer(Res::deformJointMatrices), &r.buffer(Res::deformMorphWeights),
                      &r.buffer(Res::deformPositionDeltas), &r.buffer(Res::weldedPositions), &r.buffer(Res::deformBounds),
                      &r.buffer(Res::drawPositions), r.texels(Res::deformRestNormals), &r.buffer(Res::drawNormals)});
    const uint32_t perThread = STEPMAP_DEFORM_VERTICES_PER_THREAD;
    gpu::dispatchThreads(cmd, p.vertices, {(f.weldedVertexCount + perThread - 1) / perThread, 1, 1});
    // The fit and the draw's vertices, independent of each other, both after the vertices.
    r.step(p.steps.fitAndDraw);
    gpu::bindCompute(r.ctx(), cmd, p.fit,
                     {&r.buffer(Res::deformParams), &r.buffer(Res::deformBounds), &r.buffer(Res::gridParams)});
    vkCmdDispatch(cmd, 1, 1, 1);
    if (!p.drawFromWelded) {
        gpu::bindCompute(r.ctx(), cmd, p.draw,
                         {&r.buffer(Res::deformParams), &r.buffer(Res::weldedPositions), &r.buffer(Res::drawWeldIds),
                          &r.buffer(Res::deformRestPositions), &r.buffer(Res::deformRestNormals),
                          &r.buffer(Res::deformSkins), &r.buffer(Res::deformJointMatrices),
                          &r.buffer(Res::deformMorphWeights), &r.buffer(Res::deformNormalDeltas),
                          &r.buffer(Res::drawPositions), &r.buffer(Res::drawNormals)});
        gpu::dispatchThreads(cmd, p.draw, {f.drawVertexCount, 1, 1});
    }
}

} // namespace

graph::PassId addDeformPass(PassGraph& graph, DeformPass& p) {
    PassDeclaration pass = graph.addPass("deform", [&p](RecordContext& r) { recordDeform(r, p); });
    const std::initializer_list<Res> drawn = {Res::drawPositions, Res::drawNormals};
    pass.read({Res::deform, Res::geometry}, Usage::ParameterRead)
        .read(Res::deformParams, Usage::UniformRead)
        .read({Res::deformRestPositions, Res::deformRestNormals, Res::deformSkins, Res::deformJointMatrices,
               Res::deformMorphWeights, Res::deformPositionDeltas, Res::deformNormalDeltas, Res::drawWeldIds},
              Usage::StorageRead)
        .write(Res::weldedPositions, Usage::StorageWrite)
        .write(drawn, Usage::StorageWrite)
        .write(Res::deformBounds, Usage::StorageWrite)
        // The fit writes the grid's origin, which every later pass reads as a uniform: the graph
        // places that barrier too.
        .write(Res::gridParams, Usage::StorageReadWrite);
    p.steps.clear = pass.step("clear").write(Res::deformBounds, Usage::TransferDst);
    p.steps.vertices = pass.step("vertices")
                           .write({Res::weldedPositions, Res::drawPositions, Res::drawNormals}, Usage::StorageWrite)
                           .write(Res::deformBounds, Usage::StorageReadWrite);
    p.steps.fitAndDraw = pass.step("fitAndDraw")
                             .read(Res::weldedPositions, Usage::StorageRead)
                             .write({Res::deformBounds, Res::gridParams}, Usage::StorageReadWrite)
                             .write(drawn, Usage::StorageWrite);
    return pass;
}

} // namespace stepmap::passes
