#include "render/renderer_impl.h"

#include <string>

#include "gpu/vk_check.h"
#include "reference/multi.h"

namespace stepmap {

using graph::Usage;

using passes::Res;

namespace {

VkCommandBuffer& commandBuffer(graph::PassContext& pc) { return pc.userAs<VkCommandBuffer>(); }
graph::ResourceId id(Res r) { return passes::graphId(r); }

} // namespace

passes::BufferSizes Renderer::Impl::bufferSizes() const {
    const Mesh& mesh = scene.mesh;
    passes::BufferSizes s;
    s.voxels = spec.voxelCount();
    s.columnWords = uint64_t(spec.dims.x) * spec.dims.y * ((spec.dims.z + 31) / 32);
    s.dims = spec.dims;
    s.channels = res.info.channels;
    s.stepMaps = res.info.stepMaps;
    s.weldedVertices = mesh.weldedPositions.size();
    s.renderVertices = mesh.positions.size();
    s.litIndices = lit.indices.size();
    s.drawIndices = drawLevels.indices.size();
    s.densitySamples = scene.material.density.values.size();
    s.imagePixels = uint64_t(scene.imageSize.x) * scene.imageSize.y;
    s.rayTriangleBytes = passes::rayTriangleAxisBytes(ctx, res.info.triangleCount) * passes::rayAxisCount(res);
    s.propagateWorkWords = passes::propagateWorkWords(passes::propagateBrickCount(spec.dims),
                                                      passes::propagateWorkChannels(res, options.propagateRgbTogether));
    s.mapLightStride = passes::multiLightStride(ctx);
    s.heterogeneous = res.info.heterogeneous;
    s.robust = res.info.robustVoxelization;
    s.softmin = res.info.softmin;
    s.multiMaps = scene.propagation.multi();
    s.perLightMaps = res.info.perLightMaps;
    s.fluence = res.info.fluence;
    s.singleScattering = scene.propagation.singleScattering;
    s.nearSurfaceShade = nearSurfaceShade();
    s.drawVerticesAreWelded = res.info.drawVerticesAreWelded;
    s.deforming = animated && !options.cpuReference;
    s.skinned = res.info.skinned;
    s.joints = res.info.jointCount;
    s.morphTargets = res.info.morphTargets;
    return s;
}

Status Renderer::Impl::createBuffers() {
    const Mesh& mesh = scene.mesh;
    auto made = passes::createFrameBuffers(ctx, bufferSizes(), res);
    if (!made) return made.error();
    bufferBytes = *made;
    clearFluence = true; // new buffers: the solve starts from 0

    // Mesh data.
    std::vector<glm::vec4> welded(mesh.weldedPositions.size());
    for (size_t i = 0; i < welded.size(); ++i) welded[i] = glm::vec4(mesh.weldedPositions[i], 1.0f);
    if (triangleOrder.empty()) triangleOrder = passes::spatialTriangleOrder(mesh, lit.indices);
    std::vector<uint32_t> weldedIdx(lit.indices.size());
    for (size_t k = 0; k < triangleOrder.size(); ++k)
        for (size_t c = 0; c < 3; ++c) weldedIdx[3 * k + c] = lit.indices[3 * size_t(triangleOrder[k]) + c];
    Status s;
    if (!(s = gpu::uploadBuffer(ctx, res.buffer(Res::weldedPositions), welded.data(), welded.size() * 16))) return s;
    if (!(s = gpu::uploadBuffer(ctx, res.buffer(Res::weldedIndices), weldedIdx.data(), weldedIdx.size() * 4))) return s;
    if (!(s = gpu::uploadBuffer(ctx, res.buffer(Res::drawPositions), mesh.positions.data(), mesh.positions.size() * 12))) return s;
    if (!(s = gpu::uploadBuffer(ctx, res.buffer(Res::drawNormals), mesh.normals.data(), mesh.normals.size() * 12))) return s;
    if (!(s = gpu::uploadBuffer(ctx, res.buffer(Res::drawWeldIds), mesh.weldIndex.data(), mesh.weldIndex.size() * 4))) return s;
    if (nearSurfaceShade()) {
        const std::vector<uint32_t> refs = passes::weldedNormalRefs(mesh.weldIndex, mesh.weldedPositions.size());
        if (!(s = gpu::uploadBuffer(ctx, res.buffer(Res::weldedNormalRefs), refs.data(), refs.size() * 4))) return s;
    }
    if (!(s = gpu::uploadBuffer(ctx, res.buffer(Res::drawIndices), drawLevels.indices.data(), drawLevels.indices.size() * 4))) return s;
    if (res.info.heterogeneous &&
        !(s = gpu::uploadBuffer(ctx, res.buffer(Res::density), scene.material.density.values.data(), scene.material.density.values.size() * 4)))
        return s;
    if (animated && !options.cpuReference) return passes::uploadDeformRest(ctx, res, mesh, res.info.skinned);
    return {};
}

Status Renderer::Impl::buildGraph() {
    for (Res r : {Res::colour, Res::colourMsaa, Res::depth}) {
        const gpu::Image& img = r == Res::colour ? targets.colour : r == Res::colourMsaa ? targets.colourMsaa : targets.depth;
        res.images[size_t(r)] = img;
        res.imageAspects[size_t(r)] = r == Res::depth ? VK_IMAGE_ASPECT_DEPTH_BIT : VK_IMAGE_ASPECT_COLOR_BIT;
    }
    graphResources = passes::registerFrameResources(graph, res, options.cpuReference);

    if (animated && !options.cpuReference) addDeformPass();
    if (!options.cpuReference) {
        graph.addPass("voxelize", [this](graph::PassContext& pc) { passes::recordVoxelize(ctx, commandBuffer(pc), voxelize, res); })
            .read(id(Res::geometry), Usage::ParameterRead)
            .read(id(Res::medium), Usage::ParameterRead)
            .read(id(Res::weldedPositions), Usage::StorageRead)
            .read(id(Res::weldedIndices), Usage::StorageRead)
            .read(id(Res::density), Usage::StorageRead)
            .write(id(Res::columnBits), Usage::StorageWrite)
            .write(id(Res::raysX), Usage::StorageWrite)
            .write(id(Res::raysY), Usage::StorageWrite)
            .write(id(Res::rayTriangles), Usage::StorageWrite)
            .write(id(Res::voxelFlags), Usage::StorageWrite)
            .write(id(Res::surfaceBits), Usage::StorageWrite)
            .write(id(Res::stepCost), Usage::StorageWrite)
            .write(id(Res::voxelCounters), Usage::StorageWrite);
        if (res.info.fluence) {
            addFluencePass();
        } else {
            graph.addPass("light",
                          [this](graph::PassContext& pc) {
                              passes::recordLight(ctx, commandBuffer(pc), light, res);
                              restartPropagation = true; // light rewrote w with the sources
                          })
                .read(id(Res::geometry), Usage::ParameterRead)
                .read(id(Res::light), Usage::ParameterRead)
                .read(id(Res::weldedPositions), Usage::StorageRead)
                .read(id(Res::weldedIndices), Usage::StorageRead)
                .read(id(Res::voxelFlags), Usage::StorageRead)
                .read(id(Res::surfaceBits), Usage::StorageRead)
                .write(id(Res::lightSums), Usage::StorageWrite)
                .write(id(Res::sourceDepth), Usage::StorageWrite)
                .write(id(Res::stepMap), Usage::StorageWrite)
                .write(id(Res::sourceCounters), Usage::StorageWrite);
            if (scene.propagation.multi()) {
                graph.addPass("multisources",
                              [this](graph::PassContext& pc) {
                                  glm::vec3 tangent, bitangent;
                                  const glm::vec3 centre = spec.origin + glm::vec3(spec.dims) * (spec.voxelSize * 0.5f);
                                  reference::clusterFrame(lightFrame().list, centre, tangent, bitangent);
                                  passes::recordMultiSources(ctx, commandBuffer(pc), multi, res, tangent, bitangent);
                                  restartPropagation = true; // the maps' sources were written again
                              })
                    .read(id(Res::geometry), Usage::ParameterRead)
                    .read(id(Res::light), Usage::ParameterRead)
                    .read(id(Res::weldedPositions), Usage::StorageRead)
                    .read(id(Res::weldedIndices), Usage::StorageRead)
                    .read(id(Res::voxelFlags), Usage::StorageRead)
                    .read(id(Res::surfaceBits), Usage::StorageRead)
                    .read(id(Res::sourceDepth), Usage::StorageRead)
                    .write(id(Res::stepMap), Usage::StorageWrite) // every plane, so propagate follows it
                    .write(id(Res::mapLightSums), Usage::StorageReadWrite)
                    .write(id(Res::mapSources), Usage::StorageWrite)
                    .write(id(Res::multiShares), Usage::StorageReadWrite);
            }
            propagatePass = graph
                                .addPass("propagate",
                                         [this](graph::PassContext& pc) {
                                             // A continuation goes on from the work lists the last
                                             // submit left, unless light started w again.
                                             uint32_t first = restartPropagation ? 0 : propagationRoundsRecorded;
                                             passes::recordPropagate(ctx, commandBuffer(pc), propagate, res, first,
                                                                     roundsPerSubmit, restartPropagation);
                                             propagationRoundsRecorded = first + roundsPerSubmit;
                                             restartPropagation = false;
                                             restartSoftmin = true; // soft-min starts again from the new w*
                                         })
                                .read(id(Res::medium), Usage::ParameterRead)
                                .read(id(Res::cutoff), Usage::ParameterRead)
                                .read(id(Res::voxelFlags), Usage::StorageRead)
                                .read(id(Res::stepCost), Usage::StorageRead)
                                .write(id(Res::stepMap), Usage::StorageReadWrite)
                                .write(id(Res::propagateWork), Usage::StorageReadWrite)
                                .write(id(Res::propagateControl), Usage::StorageReadWrite);
            if (res.info.softmin) {
                softminPass = graph
                                  .addPass("softmin",
                                           [this](graph::PassContext& pc) {
                                               passes::recordSoftmin(ctx, commandBuffer(pc), softmin, res,
                                                                     scene.propagation.temperature, softminSweepsPerSubmit,
                                                                     restartSoftmin);
                                               softminSweepsRecorded = (restartSoftmin ? 0 : softminSweepsRecorded) + softminSweepsPerSubmit;
                                               restartSoftmin = false;
                                           })
                                  .read(id(Res::medium), Usage::ParameterRead)
                                  .read(id(Res::cutoff), Usage::ParameterRead)
                                  .read(id(Res::stepCost), Usage::StorageRead)
                                  .read(id(Res::sourceDepth), Usage::StorageRead)
                                  .read(id(Res::stepMap), Usage::StorageRead)
                                  .write(id(Res::softStepMap), Usage::StorageReadWrite)
                                  .write(id(Res::softminControl), Usage::StorageReadWrite);
            }
            auto radiancePass =
                graph.addPass("radiance", [this](graph::PassContext& pc) { passes::recordRadiance(ctx, commandBuffer(pc), radiance, res); });
            radiancePass.read(id(Res::cutoff), Usage::ParameterRead)
                .read(res.info.softmin ? id(Res::softStepMap) : id(Res::stepMap), Usage::StorageRead)
                .read(id(Res::voxelFlags), Usage::StorageRead)
                .read(id(Res::surfaceBits), Usage::StorageRead)
                .write(id(Res::voxelRadiance), Usage::StorageWrite);
            if (scene.propagation.multi()) radiancePass.read(id(Res::multiShares), Usage::StorageRead); // the clusters' weights
        }
        if (nearSurfaceShade()) {
            addFluenceShadePass();
        } else {
            auto shadePass =
                graph.addPass("shade", [this](graph::PassContext& pc) { passes::recordShade(ctx, commandBuffer(pc), shade, res); });
            shadePass.read(id(Res::geometry), Usage::ParameterRead)
                .read(id(Res::weldedPositions), Usage::StorageRead)
                .read(id(Res::voxelRadiance), Usage::StorageRead)
                .write(id(Res::vertexRadiance), Usage::StorageWrite)
                .write(id(Res::shadeCounters), Usage::StorageWrite);
            if (!res.info.drawVerticesAreWelded) shadePass.read(id(Res::drawWeldIds), Usage::StorageRead).write(id(Res::drawRadiance), Usage::StorageWrite);
        }
    }
    auto drawBuilder = graph.addPass("draw", [this](graph::PassContext& pc) {
        const VkRect2D area = passes::chooseDrawArea(drawObjectArea, drawDirtyArea);
        drawDirtyArea = drawObjectArea;
        drawPixels = uint64_t(area.extent.width) * area.extent.height;
        passes::recordDraw(ctx, commandBuffer(pc), draw, res, res.buffer(Res::drawParams), targets, targets.colour.view,
                           {uint32_t(scene.imageSize.x), uint32_t(scene.imageSize.y)}, area, scene.background, culling);
    });
    drawPass = drawBuilder.id();
    drawBuilder.read(id(Res::view), Usage::ParameterRead)
        .read(id(Res::light), Usage::ParameterRead)
        .read(id(Res::look), Usage::ParameterRead)
        .read(res.info.drawVerticesAreWelded ? id(Res::vertexRadiance) : id(Res::drawRadiance), Usage::VertexInput)
        .read(id(Res::drawPositions), Usage::VertexInput)
        .read(id(Res::drawNormals), Usage::VertexInput)
        .read(id(Res::drawIndices), Usage::IndexInput)
        .write(id(Res::colour), Usage::ColorAttachment)
        .write(id(Res::depth), Usage::DepthAttachment);
    if (targets.colourMsaa.image) drawBuilder.write(id(Res::colourMsaa), Usage::ColorAttachment);
    graph.addPass("readback",
                  [this](graph::PassContext& pc) {
                      VkCommandBuffer c = commandBuffer(pc);
                      VkBufferImageCopy region{};
                      region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
                      region.imageExtent = {uint32_t(scene.imageSize.x), uint32_t(scene.imageSize.y), 1};
                      vkCmdCopyImageToBuffer(c, targets.colour.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, res.buffer(Res::readback).buffer, 1, &region);
                      // Everything the host reads after the fence (image, counters, control) becomes visible.
                      VkMemoryBarrier2 mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER_2};
                      mb.srcStageMask = VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT;
                      mb.srcAccessMask = VK_ACCESS_2_MEMORY_WRITE_BIT;
                      mb.dstStageMask = VK_PIPELINE_STAGE_2_HOST_BIT;
                      mb.dstAccessMask = VK_ACCESS_2_HOST_READ_BIT;
                      VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
                      dep.memoryBarrierCount = 1;
                      dep.pMemoryBarriers = &mb;
                      ctx.cmdPipelineBarrier2(c, &dep);
                  })
        .read(id(Res::colour), Usage::TransferSrc)
        .write(id(Res::readback), Usage::TransferDst)
        .alwaysRun();
    Status s = graph.compile();
    if (!s) return s.error();
    return {};
}

void Renderer::Impl::addFluencePass() {
    fluencePass = graph
                      .addPass("fluence",
                               [this](graph::PassContext& pc) {
                                   passes::recordFluence(ctx, commandBuffer(pc), fluence, res, fluenceCyclesPerSubmit,
                                                         restartFluence, clearFluence, lightFrame().list.count.x);
                                   fluenceCyclesRecorded = (restartFluence ? 0 : fluenceCyclesRecorded) + fluenceCyclesPerSubmit;
                                   restartFluence = true; // the next run, unless a continuation, rebuilds the system
                                   clearFluence = false;
                               })
                      .read(id(Res::geometry), Usage::ParameterRead)
                      .read(id(Res::light), Usage::ParameterRead)
                      .read(id(Res::medium), Usage::ParameterRead)
                      .read(id(Res::weldedPositions), Usage::StorageRead)
                      .read(id(Res::weldedIndices), Usage::StorageRead)
                      .read(id(Res::voxelFlags), Usage::StorageRead)
                      .read(id(Res::surfaceBits), Usage::StorageRead)
                      .read(id(Res::stepCost), Usage::StorageRead)
                      .write(id(Res::fluenceSource), Usage::StorageReadWrite)
                      .write(id(Res::fluenceMatrix), Usage::StorageReadWrite)
                      .write(id(Res::fluencePhi), Usage::StorageReadWrite)
                      .write(id(Res::fluenceRhs), Usage::StorageReadWrite)
                      .write(id(Res::fluenceControl), Usage::StorageReadWrite)
                      .write(id(Res::fluencePartials), Usage::StorageReadWrite)
                      .write(id(Res::fluenceShadow), Usage::StorageReadWrite)
                      .write(id(Res::fluenceLightDepth), Usage::StorageWrite)
                      .write(id(Res::voxelRadiance), Usage::StorageWrite)
                      .id();
}

bool Renderer::Impl::nearSurfaceShade() const { return res.info.fluence && scene.propagation.viewDependent(); }

// The fluence method's shade with its near-surface terms: it reads the camera (the way to the
// eye), the draw's normals and the light-depth volume besides what shade reads.
void Renderer::Impl::addFluenceShadePass() {
    auto shadePass = graph.addPass("shade", [this](graph::PassContext& pc) {
        const glm::vec3 eye = glm::vec3(glm::inverse(scene.transform.matrix()) * glm::vec4(scene.camera.position, 1.0f));
        passes::recordFluenceShade(ctx, commandBuffer(pc), fluence, res, eye);
        passes::recordShadeToDraw(ctx, commandBuffer(pc), shade, res);
    });
    shadePass.read(id(Res::geometry), Usage::ParameterRead)
        .read(id(Res::view), Usage::ParameterRead)
        .read(id(Res::light), Usage::ParameterRead)
        .read(id(Res::medium), Usage::ParameterRead)
        .read(id(Res::weldedPositions), Usage::StorageRead)
        .read(id(Res::drawNormals), Usage::StorageRead)
        .read(id(Res::weldedNormalRefs), Usage::StorageRead)
        .read(id(Res::voxelFlags), Usage::StorageRead)
        .read(id(Res::stepCost), Usage::StorageRead)
        .read(id(Res::fluenceLightDepth), Usage::StorageRead)
        .read(id(Res::voxelRadiance), Usage::StorageRead)
        .write(id(Res::vertexRadiance), Usage::StorageWrite)
        .write(id(Res::shadeCounters), Usage::StorageWrite);
    if (!res.info.drawVerticesAreWelded) shadePass.read(id(Res::drawWeldIds), Usage::StorageRead).write(id(Res::drawRadiance), Usage::StorageWrite);
}

void Renderer::Impl::addDeformPass() {
    graph.addPass("deform", [this](graph::PassContext& pc) { passes::recordDeform(ctx, commandBuffer(pc), deformPass, res); })
        .read(id(Res::deform), Usage::ParameterRead)
        .read(id(Res::geometry), Usage::ParameterRead)
        .read(id(Res::drawWeldIds), Usage::StorageRead)
        .write(id(Res::weldedPositions), Usage::StorageWrite)
        .write(id(Res::drawPositions), Usage::StorageWrite)
        .write(id(Res::drawNormals), Usage::StorageWrite);
}

} // namespace stepmap
