#include "render/renderer_impl.h"

#include <string>

#include "gpu/vk_check.h"
#include "reference/multi.h"

namespace stepmap {

using graph::Usage;

namespace {

VkCommandBuffer& commandBuffer(graph::PassContext& pc) { return pc.userAs<VkCommandBuffer>(); }

} // namespace

Status Renderer::Impl::createBuffers() {
    const Mesh& mesh = scene.mesh;
    const auto SB = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
    const auto TB = VK_BUFFER_USAGE_STORAGE_TEXEL_BUFFER_BIT; // propagate reads stepMap, cost and flags as texels, voxelize and light the welded mesh, light surfaceBits, shade flags and radiance
    uint64_t v = spec.voxelCount();
    uint64_t words = uint64_t(spec.dims.x) * spec.dims.y * ((spec.dims.z + 31) / 32);
    struct Item {
        gpu::Buffer* buffer;
        uint64_t size;
        VkBufferUsageFlags usage;
        gpu::MemoryKind kind;
        const char* name;
    };
    using gpu::MemoryKind;
    uint64_t perChannel = v * 4 * res.channels;
    const bool multiMaps = scene.propagation.multi();
    // The deform pass writes the grid origin and the draw buffers, and reads the weld ids.
    const VkBufferUsageFlags deformed = animated ? SB : 0;
    Item items[] = {
        {&res.gridParams, sizeof(shader::GridParams), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT | deformed, MemoryKind::HostVisible, "gridParams"},
        {&res.lightList, sizeof(shader::LightList), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, MemoryKind::HostVisible, "lightList"},
        {&res.weldedPositions, mesh.weldedPositions.size() * 16, SB | TB, MemoryKind::DeviceLocal, "weldedPositions"},
        {&res.weldedIndices, lit.indices.size() * 4, SB | TB, MemoryKind::DeviceLocal, "weldedIndices"},
        {&res.drawPositions, mesh.positions.size() * 12, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT | deformed, MemoryKind::DeviceLocal, "drawPositions"},
        {&res.drawNormals, mesh.normals.size() * 12, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT | deformed | (nearSurfaceShade() ? SB : 0),
         MemoryKind::DeviceLocal, "drawNormals"},
        {&res.drawWeldIds, mesh.weldIndex.size() * 4, SB, MemoryKind::DeviceLocal, "drawWeldIds"},
        {&res.drawIndices, drawLevels.indices.size() * 4, VK_BUFFER_USAGE_INDEX_BUFFER_BIT, MemoryKind::DeviceLocal, "drawIndices"},
        {&res.drawRadiance, res.drawVerticesAreWelded ? 16 : mesh.positions.size() * 16, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT | SB,
         MemoryKind::DeviceLocal, "drawRadiance"},
        {&res.columnBits, words * 4, SB, MemoryKind::DeviceLocal, "columnBits"},
        {&res.flags, v * 4, SB | TB, MemoryKind::DeviceLocal, "voxelFlags"},
        {&res.surfaceBits, words * 4, SB | TB, MemoryKind::DeviceLocal, "surfaceBits"},
        {&res.raysX, res.robustVoxelization ? uint64_t(spec.dims.y) * spec.dims.z * ((spec.dims.x + 31) / 32) * 4 : 16, SB,
         MemoryKind::DeviceLocal, "raysX"},
        {&res.raysY, res.robustVoxelization ? uint64_t(spec.dims.z) * spec.dims.x * ((spec.dims.y + 31) / 32) * 4 : 16, SB,
         MemoryKind::DeviceLocal, "raysY"},
        {&res.rayTriangles, passes::rayTriangleAxisBytes(ctx, res.triangleCount) * passes::rayAxisCount(res),
         SB | VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT, MemoryKind::DeviceLocal, "rayTriangles"},
        {&res.density, res.heterogeneous ? scene.material.density.values.size() * 4 : 16, SB, MemoryKind::DeviceLocal, "density"},
        {&res.cost, res.heterogeneous ? perChannel : 16, SB | TB, MemoryKind::DeviceLocal, "stepCost"},
        {&res.accum, v * 16, SB, MemoryKind::DeviceLocal, "lightSums"},
        {&res.sourceDepth, v * 4, SB, MemoryKind::DeviceLocal, "sourceDepth"},
        {&res.stepMap, perChannel * res.stepMaps, SB | TB, MemoryKind::DeviceLocal, "stepMap"},
        {&res.radiance, perChannel, SB | TB, MemoryKind::DeviceLocal, "voxelRadiance"},
        {&res.control, sizeof(shader::PropagateControl), SB | VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT, MemoryKind::HostVisible, "propagateControl"},
        {&res.propagateWork, passes::propagateWorkWords(passes::propagateBrickCount(spec.dims),
                                                                  passes::propagateWorkChannels(res, options.propagateRgbTogether)) * 4, SB, MemoryKind::DeviceLocal, "propagateWork"},
        {&res.softStepMap, res.softmin ? perChannel : 16, SB | VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryKind::DeviceLocal, "softStepMap"},
        {&res.softminControl, sizeof(shader::SoftminControl), SB | VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT, MemoryKind::HostVisible, "softminControl"},
        {&res.mapSources, multiMaps ? v * 4 * res.stepMaps : 16, SB, MemoryKind::DeviceLocal, "mapSources"},
        {&res.mapAccum, res.perLightMaps ? v * 16 : 16, SB | VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryKind::DeviceLocal, "mapLightSums"},
        {&res.mapLights, res.perLightMaps ? passes::multiLightStride(ctx) * res.stepMaps : 16, VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT,
         MemoryKind::HostVisible, "mapLights"},
        {&res.multiShares, sizeof(shader::MultiShares), SB | VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryKind::HostVisible, "multiShares"},
        {&res.fluenceParams, sizeof(shader::FluenceParams), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, MemoryKind::HostVisible, "fluenceParams"},
        {&res.fluenceSource, res.fluence ? passes::fluenceSourceBytes(v, res.channels) : 16, SB | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
         MemoryKind::DeviceLocal, "fluenceSource"},
        {&res.fluenceMatrix, res.fluence ? passes::fluenceCellBytes(spec.dims, res.channels, 16) : 16, SB | TB, MemoryKind::DeviceLocal,
         "fluenceMatrix"},
        {&res.fluencePhi, res.fluence ? passes::fluenceCellBytes(spec.dims, res.channels, 4) : 16, SB | TB | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
         MemoryKind::DeviceLocal, "fluencePhi"},
        {&res.fluenceRhs, res.fluence ? passes::fluenceCellBytes(spec.dims, res.channels, 4) : 16, SB | TB, MemoryKind::DeviceLocal, "fluenceRhs"},
        {&res.fluenceControl, sizeof(shader::FluenceControl), SB | VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
         MemoryKind::HostVisible, "fluenceControl"},
        {&res.fluenceShadow, res.fluence ? passes::fluenceShadowBytes(v) : 16, SB, MemoryKind::DeviceLocal, "fluenceShadow"},
        {&res.fluenceLightDepth, res.fluence && scene.propagation.singleScattering ? passes::fluenceLightDepthBytes(v) : 16,
         SB | VK_BUFFER_USAGE_TRANSFER_SRC_BIT, MemoryKind::DeviceLocal, "fluenceLightDepth"},
        {&res.weldedNormalRefs, nearSurfaceShade() ? (mesh.weldedPositions.size() + 1 + mesh.weldIndex.size()) * 4 : 16, SB,
         MemoryKind::DeviceLocal, "weldedNormalRefs"},
        {&res.fluencePartials, res.fluence ? passes::fluencePartialsBytes(v, res.channels) : 16, SB, MemoryKind::DeviceLocal,
         "fluencePartials"},
        {&res.vertexRadiance, mesh.weldedPositions.size() * 16, SB | VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, MemoryKind::DeviceLocal,
         "vertexRadiance"},
        {&res.voxelCounters, 16, SB, MemoryKind::HostVisible, "voxelCounters"},
        {&res.sourceCounters, 16, SB, MemoryKind::HostVisible, "sourceCounters"},
        {&res.shadeCounters, 16, SB, MemoryKind::HostVisible, "shadeCounters"},
    };
    bufferBytes = 0;
    for (const Item& it : items) {
        bufferBytes += it.size;
        auto b = gpu::createBuffer(ctx, it.size, it.usage, it.kind, it.name);
        if (!b) return b.error();
        *it.buffer = *b;
        if (!it.buffer->mapped && it.kind == MemoryKind::HostVisible)
            return makeError(std::string("buffer ") + it.name + " needs host-visible coherent memory, which this device lacks");
    }
    clearFluence = true; // new buffers: the solve starts from 0
    if (Status views = passes::createPropagateViews(ctx, res); !views) return views;
    if (Status views = passes::createMeshViews(ctx, res); !views) return views;
    auto dp = gpu::createBuffer(ctx, sizeof(shader::DrawParams), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, MemoryKind::HostVisible, "drawParams");
    if (!dp) return dp.error();
    drawParams = *dp;
    auto rb = gpu::createBuffer(ctx, uint64_t(scene.imageSize.x) * scene.imageSize.y * 8, 0, MemoryKind::HostVisible, "readback");
    if (!rb) return rb.error();
    readback = *rb;

    // Mesh data.
    std::vector<glm::vec4> welded(mesh.weldedPositions.size());
    for (size_t i = 0; i < welded.size(); ++i) welded[i] = glm::vec4(mesh.weldedPositions[i], 1.0f);
    if (triangleOrder.empty()) triangleOrder = passes::spatialTriangleOrder(mesh, lit.indices);
    std::vector<uint32_t> weldedIdx(lit.indices.size());
    for (size_t k = 0; k < triangleOrder.size(); ++k)
        for (size_t c = 0; c < 3; ++c) weldedIdx[3 * k + c] = lit.indices[3 * size_t(triangleOrder[k]) + c];
    Status s;
    if (!(s = gpu::uploadBuffer(ctx, res.weldedPositions, welded.data(), welded.size() * 16))) return s;
    if (!(s = gpu::uploadBuffer(ctx, res.weldedIndices, weldedIdx.data(), weldedIdx.size() * 4))) return s;
    if (!(s = gpu::uploadBuffer(ctx, res.drawPositions, mesh.positions.data(), mesh.positions.size() * 12))) return s;
    if (!(s = gpu::uploadBuffer(ctx, res.drawNormals, mesh.normals.data(), mesh.normals.size() * 12))) return s;
    if (!(s = gpu::uploadBuffer(ctx, res.drawWeldIds, mesh.weldIndex.data(), mesh.weldIndex.size() * 4))) return s;
    if (nearSurfaceShade()) {
        const std::vector<uint32_t> refs = passes::weldedNormalRefs(mesh.weldIndex, mesh.weldedPositions.size());
        if (!(s = gpu::uploadBuffer(ctx, res.weldedNormalRefs, refs.data(), refs.size() * 4))) return s;
    }
    if (!(s = gpu::uploadBuffer(ctx, res.drawIndices, drawLevels.indices.data(), drawLevels.indices.size() * 4))) return s;
    if (res.heterogeneous &&
        !(s = gpu::uploadBuffer(ctx, res.density, scene.material.density.values.data(), scene.material.density.values.size() * 4)))
        return s;
    return {};
}

graph::ResourceId Renderer::Impl::buffer(const char* name, const gpu::Buffer& b) {
    graph::ResourceId r = graph.addBuffer(name);
    graphResources.resize(r.index + 1);
    graphResources[r.index].buffer = b.buffer;
    return r;
}

graph::ResourceId Renderer::Impl::image(const char* name, const gpu::Image& img, VkImageAspectFlags aspect) {
    graph::ResourceId r = graph.addImage(name);
    graphResources.resize(r.index + 1);
    graphResources[r.index].image = img.image;
    graphResources[r.index].aspect = aspect;
    return r;
}

graph::ResourceId Renderer::Impl::parameter(const char* name) {
    graph::ResourceId r = graph.addParameter(name);
    graphResources.resize(r.index + 1);
    return r;
}

Status Renderer::Impl::buildGraph() {
    id.geometry = parameter("geometry");
    id.lightParam = parameter("light");
    id.medium = parameter("medium");
    id.cutoff = parameter("cutoff");
    id.view = parameter("view");
    id.look = parameter("look");
    id.weldedPositions = buffer("weldedPositions", res.weldedPositions);
    id.weldedIndices = buffer("weldedIndices", res.weldedIndices);
    id.density = buffer("density", res.density);
    id.drawPositions = buffer("drawPositions", res.drawPositions);
    id.drawNormals = buffer("drawNormals", res.drawNormals);
    id.drawWeldIds = buffer("drawWeldIds", res.drawWeldIds);
    id.drawIndices = buffer("drawIndices", res.drawIndices);
    id.drawRadiance = buffer("drawRadiance", res.drawRadiance);
    id.weldedNormalRefs = buffer("weldedNormalRefs", res.weldedNormalRefs);
    for (auto r : {id.weldedPositions, id.weldedIndices, id.density, id.drawPositions, id.drawNormals, id.drawWeldIds, id.drawIndices,
                   id.weldedNormalRefs})
        graph.markImported(r, Usage::TransferDst);
    id.columnBits = buffer("columnBits", res.columnBits);
    id.flags = buffer("voxelFlags", res.flags);
    id.surfaceBits = buffer("surfaceBits", res.surfaceBits);
    id.raysX = buffer("raysX", res.raysX);
    id.raysY = buffer("raysY", res.raysY);
    id.rayTriangles = buffer("rayTriangles", res.rayTriangles);
    id.cost = buffer("stepCost", res.cost);
    id.voxelCounters = buffer("voxelCounters", res.voxelCounters);
    id.accum = buffer("lightSums", res.accum);
    id.sourceDepth = buffer("sourceDepth", res.sourceDepth);
    id.stepMap = buffer("stepMap", res.stepMap);
    id.sourceCounters = buffer("sourceCounters", res.sourceCounters);
    id.control = buffer("propagateControl", res.control);
    id.propagateWork = buffer("propagateWork", res.propagateWork);
    id.radiance = buffer("voxelRadiance", res.radiance);
    id.softStepMap = buffer("softStepMap", res.softStepMap);
    id.softminControl = buffer("softminControl", res.softminControl);
    id.mapSources = buffer("mapSources", res.mapSources);
    id.mapAccum = buffer("mapLightSums", res.mapAccum);
    id.multiShares = buffer("multiShares", res.multiShares);
    id.fluenceSource = buffer("fluenceSource", res.fluenceSource);
    id.fluenceMatrix = buffer("fluenceMatrix", res.fluenceMatrix);
    id.fluencePhi = buffer("fluencePhi", res.fluencePhi);
    id.fluenceRhs = buffer("fluenceRhs", res.fluenceRhs);
    id.fluenceControl = buffer("fluenceControl", res.fluenceControl);
    id.fluencePartials = buffer("fluencePartials", res.fluencePartials);
    id.fluenceShadow = buffer("fluenceShadow", res.fluenceShadow);
    id.fluenceLightDepth = buffer("fluenceLightDepth", res.fluenceLightDepth);
    id.vertexRadiance = buffer("vertexRadiance", res.vertexRadiance);
    id.shadeCounters = buffer("shadeCounters", res.shadeCounters);
    id.colour = image("colour", targets.colour, VK_IMAGE_ASPECT_COLOR_BIT);
    if (targets.colourMsaa.image) id.colourMsaa = image("colourMsaa", targets.colourMsaa, VK_IMAGE_ASPECT_COLOR_BIT);
    id.depth = image("depth", targets.depth, VK_IMAGE_ASPECT_DEPTH_BIT);
    id.readback = buffer("readback", readback);
    graph.markOutput(id.readback);

    if (animated && !options.cpuReference) addDeformPass();
    if (!options.cpuReference) {
        graph.addPass("voxelize", [this](graph::PassContext& pc) { passes::recordVoxelize(ctx, commandBuffer(pc), voxelize, res); })
            .read(id.geometry, Usage::ParameterRead)
            .read(id.medium, Usage::ParameterRead)
            .read(id.weldedPositions, Usage::StorageRead)
            .read(id.weldedIndices, Usage::StorageRead)
            .read(id.density, Usage::StorageRead)
            .write(id.columnBits, Usage::StorageWrite)
            .write(id.raysX, Usage::StorageWrite)
            .write(id.raysY, Usage::StorageWrite)
            .write(id.rayTriangles, Usage::StorageWrite)
            .write(id.flags, Usage::StorageWrite)
            .write(id.surfaceBits, Usage::StorageWrite)
            .write(id.cost, Usage::StorageWrite)
            .write(id.voxelCounters, Usage::StorageWrite);
        if (res.fluence) {
            addFluencePass();
        } else {
            graph.addPass("light",
                          [this](graph::PassContext& pc) {
                              passes::recordLight(ctx, commandBuffer(pc), light, res);
                              restartPropagation = true; // light rewrote w with the sources
                          })
                .read(id.geometry, Usage::ParameterRead)
                .read(id.lightParam, Usage::ParameterRead)
                .read(id.weldedPositions, Usage::StorageRead)
                .read(id.weldedIndices, Usage::StorageRead)
                .read(id.flags, Usage::StorageRead)
                .read(id.surfaceBits, Usage::StorageRead)
                .write(id.accum, Usage::StorageWrite)
                .write(id.sourceDepth, Usage::StorageWrite)
                .write(id.stepMap, Usage::StorageWrite)
                .write(id.sourceCounters, Usage::StorageWrite);
            if (scene.propagation.multi()) {
                graph.addPass("multisources",
                              [this](graph::PassContext& pc) {
                                  glm::vec3 tangent, bitangent;
                                  const glm::vec3 centre = spec.origin + glm::vec3(spec.dims) * (spec.voxelSize * 0.5f);
                                  reference::clusterFrame(lightFrame().list, centre, tangent, bitangent);
                                  passes::recordMultiSources(ctx, commandBuffer(pc), multi, res, tangent, bitangent);
                                  restartPropagation = true; // the maps' sources were written again
                              })
                    .read(id.geometry, Usage::ParameterRead)
                    .read(id.lightParam, Usage::ParameterRead)
                    .read(id.weldedPositions, Usage::StorageRead)
                    .read(id.weldedIndices, Usage::StorageRead)
                    .read(id.flags, Usage::StorageRead)
                    .read(id.surfaceBits, Usage::StorageRead)
                    .read(id.sourceDepth, Usage::StorageRead)
                    .write(id.stepMap, Usage::StorageWrite) // every plane, so propagate follows it
                    .write(id.mapAccum, Usage::StorageReadWrite)
                    .write(id.mapSources, Usage::StorageWrite)
                    .write(id.multiShares, Usage::StorageReadWrite);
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
                                .read(id.medium, Usage::ParameterRead)
                                .read(id.cutoff, Usage::ParameterRead)
                                .read(id.flags, Usage::StorageRead)
                                .read(id.cost, Usage::StorageRead)
                                .write(id.stepMap, Usage::StorageReadWrite)
                                .write(id.propagateWork, Usage::StorageReadWrite)
                                .write(id.control, Usage::StorageReadWrite);
            if (res.softmin) {
                softminPass = graph
                                  .addPass("softmin",
                                           [this](graph::PassContext& pc) {
                                               passes::recordSoftmin(ctx, commandBuffer(pc), softmin, res,
                                                                     scene.propagation.temperature, softminSweepsPerSubmit,
                                                                     restartSoftmin);
                                               softminSweepsRecorded = (restartSoftmin ? 0 : softminSweepsRecorded) + softminSweepsPerSubmit;
                                               restartSoftmin = false;
                                           })
                                  .read(id.medium, Usage::ParameterRead)
                                  .read(id.cutoff, Usage::ParameterRead)
                                  .read(id.cost, Usage::StorageRead)
                                  .read(id.sourceDepth, Usage::StorageRead)
                                  .read(id.stepMap, Usage::StorageRead)
                                  .write(id.softStepMap, Usage::StorageReadWrite)
                                  .write(id.softminControl, Usage::StorageReadWrite);
            }
            auto radiancePass =
                graph.addPass("radiance", [this](graph::PassContext& pc) { passes::recordRadiance(ctx, commandBuffer(pc), radiance, res); });
            radiancePass.read(id.cutoff, Usage::ParameterRead)
                .read(res.softmin ? id.softStepMap : id.stepMap, Usage::StorageRead)
                .read(id.flags, Usage::StorageRead)
                .read(id.surfaceBits, Usage::StorageRead)
                .write(id.radiance, Usage::StorageWrite);
            if (scene.propagation.multi()) radiancePass.read(id.multiShares, Usage::StorageRead); // the clusters' weights
        }
        if (nearSurfaceShade()) {
            addFluenceShadePass();
        } else {
            auto shadePass =
                graph.addPass("shade", [this](graph::PassContext& pc) { passes::recordShade(ctx, commandBuffer(pc), shade, res); });
            shadePass.read(id.geometry, Usage::ParameterRead)
                .read(id.weldedPositions, Usage::StorageRead)
                .read(id.radiance, Usage::StorageRead)
                .write(id.vertexRadiance, Usage::StorageWrite)
                .write(id.shadeCounters, Usage::StorageWrite);
            if (!res.drawVerticesAreWelded) shadePass.read(id.drawWeldIds, Usage::StorageRead).write(id.drawRadiance, Usage::StorageWrite);
        }
    } else {
        // The CPU path uploads vertex radiance (and the draw mesh's copy) itself before the frame.
        graph.markImported(id.vertexRadiance, Usage::TransferDst);
        graph.markImported(id.drawRadiance, Usage::TransferDst);
    }
    auto drawBuilder = graph.addPass("draw", [this](graph::PassContext& pc) {
        const VkRect2D area = passes::chooseDrawArea(drawObjectArea, drawDirtyArea);
        drawDirtyArea = drawObjectArea;
        drawPixels = uint64_t(area.extent.width) * area.extent.height;
        passes::recordDraw(ctx, commandBuffer(pc), draw, res, drawParams, targets, targets.colour.view,
                           {uint32_t(scene.imageSize.x), uint32_t(scene.imageSize.y)}, area, scene.background, culling);
    });
    drawPass = drawBuilder.id();
    drawBuilder.read(id.view, Usage::ParameterRead)
        .read(id.lightParam, Usage::ParameterRead)
        .read(id.look, Usage::ParameterRead)
        .read(res.drawVerticesAreWelded ? id.vertexRadiance : id.drawRadiance, Usage::VertexInput)
        .read(id.drawPositions, Usage::VertexInput)
        .read(id.drawNormals, Usage::VertexInput)
        .read(id.drawIndices, Usage::IndexInput)
        .write(id.colour, Usage::ColorAttachment)
        .write(id.depth, Usage::DepthAttachment);
    if (targets.colourMsaa.image) drawBuilder.write(id.colourMsaa, Usage::ColorAttachment);
    graph.addPass("readback",
                  [this](graph::PassContext& pc) {
                      VkCommandBuffer c = commandBuffer(pc);
                      VkBufferImageCopy region{};
                      region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
                      region.imageExtent = {uint32_t(scene.imageSize.x), uint32_t(scene.imageSize.y), 1};
                      vkCmdCopyImageToBuffer(c, targets.colour.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readback.buffer, 1, &region);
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
        .read(id.colour, Usage::TransferSrc)
        .write(id.readback, Usage::TransferDst)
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
                      .read(id.geometry, Usage::ParameterRead)
                      .read(id.lightParam, Usage::ParameterRead)
                      .read(id.medium, Usage::ParameterRead)
                      .read(id.weldedPositions, Usage::StorageRead)
                      .read(id.weldedIndices, Usage::StorageRead)
                      .read(id.flags, Usage::StorageRead)
                      .read(id.surfaceBits, Usage::StorageRead)
                      .read(id.cost, Usage::StorageRead)
                      .write(id.fluenceSource, Usage::StorageReadWrite)
                      .write(id.fluenceMatrix, Usage::StorageReadWrite)
                      .write(id.fluencePhi, Usage::StorageReadWrite)
                      .write(id.fluenceRhs, Usage::StorageReadWrite)
                      .write(id.fluenceControl, Usage::StorageReadWrite)
                      .write(id.fluencePartials, Usage::StorageReadWrite)
                      .write(id.fluenceShadow, Usage::StorageReadWrite)
                      .write(id.fluenceLightDepth, Usage::StorageWrite)
                      .write(id.radiance, Usage::StorageWrite)
                      .id();
}

bool Renderer::Impl::nearSurfaceShade() const { return res.fluence && scene.propagation.viewDependent(); }

// The fluence method's shade with its near-surface terms: it reads the camera (the way to the
// eye), the draw's normals and the light-depth volume besides what shade reads.
void Renderer::Impl::addFluenceShadePass() {
    auto shadePass = graph.addPass("shade", [this](graph::PassContext& pc) {
        const glm::vec3 eye = glm::vec3(glm::inverse(scene.transform.matrix()) * glm::vec4(scene.camera.position, 1.0f));
        passes::recordFluenceShade(ctx, commandBuffer(pc), fluence, res, eye);
        passes::recordShadeToDraw(ctx, commandBuffer(pc), shade, res);
    });
    shadePass.read(id.geometry, Usage::ParameterRead)
        .read(id.view, Usage::ParameterRead)
        .read(id.lightParam, Usage::ParameterRead)
        .read(id.medium, Usage::ParameterRead)
        .read(id.weldedPositions, Usage::StorageRead)
        .read(id.drawNormals, Usage::StorageRead)
        .read(id.weldedNormalRefs, Usage::StorageRead)
        .read(id.flags, Usage::StorageRead)
        .read(id.cost, Usage::StorageRead)
        .read(id.fluenceLightDepth, Usage::StorageRead)
        .read(id.radiance, Usage::StorageRead)
        .write(id.vertexRadiance, Usage::StorageWrite)
        .write(id.shadeCounters, Usage::StorageWrite);
    if (!res.drawVerticesAreWelded) shadePass.read(id.drawWeldIds, Usage::StorageRead).write(id.drawRadiance, Usage::StorageWrite);
}

void Renderer::Impl::addDeformPass() {
    deformInput = parameter("deform");
    graph.addPass("deform", [this](graph::PassContext& pc) { passes::recordDeform(ctx, commandBuffer(pc), deformPass, deformRes, res); })
        .read(deformInput, Usage::ParameterRead)
        .read(id.geometry, Usage::ParameterRead)
        .read(id.drawWeldIds, Usage::StorageRead)
        .write(id.weldedPositions, Usage::StorageWrite)
        .write(id.drawPositions, Usage::StorageWrite)
        .write(id.drawNormals, Usage::StorageWrite);
}

} // namespace stepmap
