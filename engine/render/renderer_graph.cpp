#include "render/renderer_impl.h"

#include <cstring>
#include <string>

#include "gpu/vk_check.h"

namespace stepmap {

using passes::Res;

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
                                                      passes::propagateWorkChannels(res.info, options.propagateRgbTogether));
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
    s.thickness = !scene.technique.voxel(); // both baselines use the light depth maps
    s.screenSpace = scene.technique.screenSpace();
    // One map per light, for as many lights as setLights may give.
    s.lightDepthMapBytes = passes::lightDepthMapBytes(uint64_t(scene.technique.mapSize), STEPMAP_MAX_LIGHTS);
    return s;
}

Status Renderer::Impl::createBuffers() {
    const Mesh& mesh = scene.mesh;
    auto made = passes::createFrameBuffers(ctx, bufferSizes(), res);
    if (!made) return made.error();
    bufferBytes = *made;
    // Radiance binds the clusters' share sums with a single map too, where nothing writes them.
    std::memset(res.buffer(Res::multiShares).mapped, 0, sizeof(shader::MultiShares));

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

// Every pass, one line each: the pass units declare what they read, write and step through
// (passes/<pass>.cpp); the graph orders them, culls, skips and places every barrier.
Status Renderer::Impl::buildGraph() {
    passes::setDrawTargets(res, targets);
    graphResources = passes::registerFrameResources(graph, res, options.cpuReference);
    passes::PassGraph g(graph, ctx, res);
    if (!options.cpuReference) { // the CPU path runs these stages on the host (renderer_cpu.cpp)
        if (animated) passes::addDeformPass(g, deformPass);
        if (!voxelTechnique()) { // no voxel pass: the light depth maps and the shading from them
            passes::addLightDepthPass(g, thickness);
            passes::addThicknessShadePass(g, thickness, scene.technique.screenSpace() ? "irradiance" : "thickness");
        }
    }
    if (!options.cpuReference && voxelTechnique()) {
        passes::addVoxelizePass(g, voxelize);
        if (res.info.fluence) {
            fluencePass = passes::addFluencePass(g, fluence, fluenceSolve);
        } else {
            passes::addLightPass(g, light);
            if (scene.propagation.multi()) passes::addMultiSourcesPass(g, multi, multiClusters);
            propagatePass = passes::addPropagatePass(g, propagate, propagateRounds);
            if (res.info.softmin) softminPass = passes::addSoftminPass(g, softmin, softminSweeps);
            passes::addRadiancePass(g, radiance);
        }
        if (nearSurfaceShade())
            passes::addFluenceShadePass(g, fluence, shade, fluenceView);
        else
            passes::addShadePass(g, shade);
    }
    drawPass = passes::addDrawPass(g, draw, drawFrame);
    if (scene.technique.screenSpace() && options.screenSpaceBlur) passes::addScreenSpaceBlurPass(g, screenSpace);
    passes::addReadbackPass(g);
    return graph.compile();
}

bool Renderer::Impl::nearSurfaceShade() const { return res.info.fluence && scene.propagation.viewDependent(); }

} // namespace stepmap
