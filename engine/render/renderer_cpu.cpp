#include "render/renderer_impl.h"

#include <chrono>

#include "reference/fluence.h"
#include "reference/multi.h"
#include "reference/thickness.h"

namespace stepmap {

Expected<bool> Renderer::Impl::deformOnCpuPath() {
    cpuDeformed = deformOnCpu(deformFrame, scene.mesh, scene.time, true);
    bool fits = false;
    Pose unused;
    GridSpec g = reference::followGrid(reference::pointBounds(cpuDeformed.weldedPositions),
                                       deformParamsAt(deformFrame, scene.mesh, scene.time, &unused), &fits);
    if (!fits) return false;
    spec = g;
    writeGridParams();
    const Mesh& mesh = scene.mesh;
    std::vector<glm::vec3> drawn(mesh.positions.size());
    for (size_t v = 0; v < drawn.size(); ++v) drawn[v] = cpuDeformed.weldedPositions[mesh.weldIndex[v]];
    Status s = gpu::uploadBuffer(ctx, res.buffer(Res::drawPositions), drawn.data(), drawn.size() * 12);
    if (s) s = gpu::uploadBuffer(ctx, res.buffer(Res::drawNormals), cpuDeformed.normals.data(), cpuDeformed.normals.size() * 12);
    if (s) s = graph.touch(passes::graphId(Res::drawPositions));
    if (s) s = graph.touch(passes::graphId(Res::drawNormals));
    if (!s) return s.error();
    return true;
}

Status Renderer::Impl::runCpuStages(FrameStats& stats) {
    auto t0 = std::chrono::steady_clock::now();
    const Mesh& mesh = scene.mesh;
    const std::vector<uint32_t>& weldedIdx = lit.indices; // the triangles voxelize and light read
    const std::vector<glm::vec3>& positions = animated ? cpuDeformed.weldedPositions : mesh.weldedPositions;
    cpuGrid = reference::voxelize(positions, weldedIdx, spec, res.info.robustVoxelization);
    cpuGrid.channels = int(res.info.channels);
    if (scene.propagation.fluence()) {
        // The diffusion solve in place of light, the step map and eq. (5).
        reference::cost(objectMaterial(), res.info.grid.densityWarp, cpuGrid);
        reference::FluenceGrid f =
            reference::fluence(positions, weldedIdx, lightFrame().list, objectMaterial(), scene.propagation, cpuGrid);
        cpuGrid.fluenceSource = std::move(f.source);
        cpuGrid.fluence.assign(f.phi.begin(), f.phi.end());
        cpuGrid.fluenceLightDepth = std::move(f.lightDepth);
    } else {
        reference::light(positions, weldedIdx, lightFrame().list, scene.material.transmittance, cpuGrid);
        reference::cost(objectMaterial(), res.info.grid.densityWarp, cpuGrid);
        if (scene.propagation.multi())
            reference::multiSources(positions, weldedIdx, lightFrame().list, scene.material.transmittance, scene.propagation, cpuGrid);
        reference::propagate(scene.propagation, cpuGrid);
        if (scene.propagation.softmin()) reference::softminPropagate(scene.propagation.temperature, scene.propagation, cpuGrid);
        reference::radiance(scene.propagation, cpuGrid);
    }
    uint32_t unshaded = 0;
    std::vector<float> shaded;
    if (scene.propagation.fluence() && scene.propagation.viewDependent()) {
        // shade_fluence.comp: the near-surface terms, from the camera in the object's frame.
        const glm::vec3 eye = glm::vec3(glm::inverse(scene.transform.matrix()) * glm::vec4(scene.camera.position, 1.0f));
        const std::vector<glm::vec3>& renderNormals = animated ? cpuDeformed.normals : mesh.normals;
        const Material material = objectMaterial();
        shaded = reference::fluenceShade(positions, reference::weldedNormalSums(mesh.weldIndex, positions.size(), renderNormals), eye,
                                         lightFrame().list, reference::fluenceMedium(material, scene.propagation), scene.propagation,
                                         reference::fluenceDensity(material, cpuGrid), cpuGrid, cpuGrid.fluenceLightDepth, &unshaded);
    } else {
        shaded = reference::shade(positions, cpuGrid, &unshaded);
    }
    stats.cpuReferenceMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    cpuUnshaded = unshaded;
    std::vector<glm::vec4> packed(mesh.weldedPositions.size());
    for (size_t i = 0; i < packed.size(); ++i) {
        const float* v = &shaded[i * res.info.channels];
        packed[i] = res.info.channels == 3 ? glm::vec4(v[0], v[1], v[2], 1.0f) : glm::vec4(v[0], v[0], v[0], 1.0f);
    }
    Status s = gpu::uploadBuffer(ctx, res.buffer(Res::vertexRadiance), packed.data(), packed.size() * 16);
    if (!s) return s;
    s = graph.touch(passes::graphId(Res::vertexRadiance));
    if (!s) return s;
    // A mesh with seams: the draw reads the radiance per render vertex, as the GPU path's
    // shade_draw.comp writes it (otherwise it reads vertexRadiance itself).
    if (!res.info.drawVerticesAreWelded) {
        std::vector<glm::vec4> perDrawVertex(mesh.weldIndex.size());
        for (size_t i = 0; i < perDrawVertex.size(); ++i) perDrawVertex[i] = packed[mesh.weldIndex[i]];
        s = gpu::uploadBuffer(ctx, res.buffer(Res::drawRadiance), perDrawVertex.data(), perDrawVertex.size() * 16);
        if (!s) return s;
        s = graph.touch(passes::graphId(Res::drawRadiance));
        if (!s) return s;
    }
    cpuDirty = false;
    return {};
}

Status Renderer::Impl::runCpuBaseline(FrameStats& stats) {
    auto t0 = std::chrono::steady_clock::now();
    const Mesh& mesh = scene.mesh;
    const std::vector<glm::vec3>& welded = animated ? cpuDeformed.weldedPositions : mesh.weldedPositions;
    std::vector<glm::vec3> positions(mesh.positions.size());
    for (size_t v = 0; v < positions.size(); ++v) positions[v] = welded[mesh.weldIndex[v]];
    const std::vector<glm::vec3>& normals = animated ? cpuDeformed.normals : mesh.normals;
    std::vector<glm::vec4> shaded;
    // Both baselines shade from the light depth maps; the screen-space technique's irradiance
    // leaves the transmittance out unless asked, and its blur runs on the GPU after the draw.
    const shader::ThicknessParams params = thicknessParams();
    cpuLightDepthMaps = reference::thicknessMaps(welded, lit.indices, params);
    shaded = reference::thicknessShade(positions, normals, cpuLightDepthMaps, params, lightFrame().list,
                                       scene.technique.thickness() || scene.technique.transmittance);
    stats.cpuReferenceMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    // The draw's radiance per render vertex (vertexRadiance when those are the welded vertices).
    const Res drawn = res.info.drawVerticesAreWelded ? Res::vertexRadiance : Res::drawRadiance;
    Status s = gpu::uploadBuffer(ctx, res.buffer(drawn), shaded.data(), shaded.size() * 16);
    if (s) s = graph.touch(passes::graphId(drawn));
    if (!s) return s;
    cpuDirty = false;
    return {};
}

} // namespace stepmap
