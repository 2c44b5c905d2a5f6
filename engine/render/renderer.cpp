#include "render/renderer.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>

#include <glm/gtc/matrix_inverse.hpp>
#include <glm/gtc/packing.hpp>

#include "gpu/graph_vulkan.h"
#include "gpu/vk_check.h"
#include "graph/framegraph.h"
#include "passes/deform.h"
#include "passes/draw.h"
#include "passes/frame_resources.h"
#include "passes/light.h"
#include "passes/multi.h"
#include "passes/softmin.h"
#include "render/light_list.h"
#include "passes/propagate.h"
#include "passes/radiance.h"
#include "passes/shade.h"
#include "passes/voxelize.h"
#include "render/deform_frame.h"
#include "render/density_warp.h"
#include "render/renderer_impl.h"
#include "reference/multi.h"
#include "reference/screen_space.h"
#include "reference/thickness.h"

namespace stepmap {

namespace {

// Bytes of GPU memory one voxel needs, and the largest single buffer per voxel.
struct GridFootprint {
    uint64_t total = 0;
    uint64_t largestBuffer = 0;
};

GridFootprint gridFootprint(const GridSpec& g, int channels, bool heterogeneous) {
    uint64_t v = g.voxelCount();
    uint64_t words = uint64_t(g.dims.x) * g.dims.y * ((g.dims.z + 31) / 32);
    GridFootprint f;
    uint64_t perChannel = v * 4 * channels;
    f.total = 2 * words * 4 /*solid and surface bits*/ + v * 4 /*flags*/ + v * 16 /*accum*/ + v * 4 /*a*/ + 2 * perChannel /*w, radiance*/ +
              (heterogeneous ? perChannel : 0);
    f.largestBuffer = std::max<uint64_t>(v * 16, perChannel);
    return f;
}

bool gridFits(const gpu::Context& ctx, const GridSpec& g, int channels, bool heterogeneous) {
    GridFootprint f = gridFootprint(g, channels, heterogeneous);
    uint64_t maxRange = ctx.properties.limits.maxStorageBufferRange;
    uint64_t budget = ctx.deviceMemoryBytes ? ctx.deviceMemoryBytes / 2 : ~uint64_t(0);
    return f.largestBuffer <= maxRange && f.total <= budget && g.voxelCount() < (uint64_t(1) << 31);
}


} // namespace

int largestFittingResolution(const gpu::Context& ctx, const Bounds& bounds, int channels, bool heterogeneous) {
    int lo = 2, hi = 4096, best = 0;
    while (lo <= hi) {
        int mid = (lo + hi) / 2;
        if (gridFits(ctx, fitGrid(bounds, mid), channels, heterogeneous)) {
            best = mid;
            lo = mid + 1;
        } else {
            hi = mid - 1;
        }
    }
    return best;
}

// --- Renderer::Impl: GPU objects, parameters and submits (the graph set-up: renderer_graph.cpp;
// the CPU reference path: renderer_cpu.cpp) --------------------------------------------------

Renderer::Impl::~Impl() {
    if (ctx.device) vkDeviceWaitIdle(ctx.device);
    passes::destroyVoxelizePass(ctx, voxelize);
    passes::destroyLightPass(ctx, light);
    passes::destroyPropagatePass(ctx, propagate);
    if (softmin.pipeline.pipeline) passes::destroySoftminPass(ctx, softmin);
    passes::destroyMultiPass(ctx, multi);
    passes::destroyRadiancePass(ctx, radiance);
    passes::destroyFluencePass(ctx, fluence);
    passes::destroyShadePass(ctx, shade);
    passes::destroyThicknessPass(ctx, thickness);
    passes::destroyScreenSpacePass(ctx, screenSpace);
    passes::destroyDrawPass(ctx, draw);
    passes::destroyDrawTargets(ctx, targets);
    if (deformPass.vertices.pipeline) passes::destroyDeformPass(ctx, deformPass);
    passes::destroyFrameBuffers(ctx, res);
    gpu::destroyPassTimer(ctx, timer);
    gpu::destroyFence(ctx, fence);
    gpu::freeCommandBuffer(ctx, cmd);
}

Material Renderer::Impl::objectMaterial() const {
    Material m = scene.material;
    m.sigmaS *= scene.transform.scale;
    m.sigmaA *= scene.transform.scale;
    // The fluence method has no step cost; the cost buffer then carries the paper's, from which
    // the solve reads the density (reference::fluenceDensity).
    if (scene.propagation.fluence()) m.calibration = Calibration::Paper;
    return m;
}

LightFrame Renderer::Impl::lightFrame() const {
    glm::mat4 model = scene.transform.matrix();
    glm::vec3 centre = glm::vec3(model * glm::vec4((meshBounds.min + meshBounds.max) * 0.5f, 1.0f));
    auto frame = makeLightFrame(scene.lights(), model, centre);
    return frame ? *frame : LightFrame{};
}

void Renderer::Impl::writeGridParams() {
    const GridSpec& g = gridSpecOf();
    shader::GridParams& p = res.info.grid;
    p.dims = glm::ivec4(g.dims, (g.dims.z + 31) / 32);
    p.origin = glm::vec4(g.origin, g.voxelSize);
    glm::vec3 steps = reference::stepLengths(g.voxelSize);
    p.steps = glm::vec4(steps, 1.0f / g.voxelSize);
    p.light = glm::vec4(glm::vec3(lightFrame().list.lights[0].place), scene.material.transmittance); // xyz: the first light
    Material m = objectMaterial();
    p.medium = glm::vec4(scene.propagation.cutoffDepth(), stepCostPerUnit(m, 0), stepCostPerUnit(m, 1), stepCostPerUnit(m, 2));
    p.counts = glm::ivec4(int(res.info.triangleCount), int(res.info.weldedVertexCount), int(res.info.channels), res.info.heterogeneous ? 1 : 0);
    const DensityField& d = scene.material.density;
    p.densityMin = glm::vec4(d.boxMin, 0.0f);
    p.densityMax = glm::vec4(d.boxMax, 0.0f);
    p.densityDims = glm::ivec4(d.dims, 0);
    p.densityWarp = densityWarp();
    std::memcpy(res.buffer(Res::gridParams).mapped, &p, sizeof(p));
    shader::LightList lights = lightFrame().list;
    std::memcpy(res.buffer(Res::lightList).mapped, &lights, sizeof(lights));
    lightTypes = passes::lightTypesOf(lights, lightPairs());
    if (res.info.perLightMaps) passes::writeMultiLights(ctx, res, lights);
    if (res.info.fluence) {
        res.info.fluenceHost = passes::fluenceParams(m, scene.propagation, g.dims, res.info.channels);
        std::memcpy(res.buffer(Res::fluenceParams).mapped, &res.info.fluenceHost, sizeof(res.info.fluenceHost));
    }
    if (!voxelTechnique()) {
        const shader::ThicknessParams t = thicknessParams();
        res.info.thicknessLights = uint32_t(t.counts.y);
        std::memcpy(res.buffer(Res::thicknessParams).mapped, &t, sizeof(t));
    }
    if (scene.technique.screenSpace()) {
        Material world = scene.material; // the blur's offsets are in world units
        reference::screenSpaceKernel(world, scene.technique.taps, screenSpaceKernel);
    }
}

shader::ThicknessParams Renderer::Impl::thicknessParams() const {
    return reference::thicknessParams(objectMaterial(), lightFrame().list, meshBounds, scene.technique.mapSize, res.info.triangleCount,
                                      res.info.drawVertexCount);
}

bool Renderer::Impl::lightPairs() {
    if (options.lightTrianglePairs >= 0) return options.lightTrianglePairs == 1;
    const float voxelSize = gridSpecOf().voxelSize;
    if (voxelSize != pairsVoxelSize) { // the median over the triangles, once per grid
        pairsVoxelSize = voxelSize;
        pairs = passes::useTrianglePairs(scene.mesh, lit.indices, voxelSize);
    }
    return pairs;
}

void Renderer::Impl::writeDrawParams() {
    shader::DrawParams d{};
    float aspect = float(scene.imageSize.x) / float(scene.imageSize.y);
    d.model = scene.transform.matrix();
    d.normalMatrix = glm::inverseTranspose(d.model);
    d.viewProjection = scene.camera.projection(aspect) * scene.camera.view();
    d.eye = glm::vec4(scene.camera.position, 1.0f);
    const std::vector<Light> lights = scene.lights();
    d.lightCount = glm::ivec4(int(std::min<size_t>(lights.size(), STEPMAP_MAX_LIGHTS)), 0, 0, 0);
    for (int l = 0; l < d.lightCount.x; ++l) {
        const Light& sceneLight = lights[size_t(l)];
        const bool directional = sceneLight.type == LightType::Directional;
        d.lightPlace[l] = directional ? glm::vec4(glm::normalize(sceneLight.direction), float(STEPMAP_LIGHT_DIRECTIONAL))
                                      : glm::vec4(sceneLight.position, float(sceneLight.type == LightType::Spot ? STEPMAP_LIGHT_SPOT : STEPMAP_LIGHT_POINT));
        float inner = glm::radians(std::max(sceneLight.spotAngleDegrees - sceneLight.spotSoftDegrees, 0.0f));
        d.lightAxis[l] = glm::vec4(glm::normalize(sceneLight.direction), std::cos(glm::radians(sceneLight.spotAngleDegrees)));
        d.lightRadiance[l] = glm::vec4(sceneLight.colour * sceneLight.intensity, std::cos(inner));
    }
    d.lightColour = glm::vec4(lightFrame().colour, 1.0f);
    const float scale = displayRadianceScale(scene.material, scene.propagation);
    d.albedo = glm::vec4(scene.material.colour * scale, scene.material.specular);
    if (radianceOnly) {
        d.lightColour = glm::vec4(1.0f);
        d.lightCount = glm::ivec4(0);
        d.albedo = glm::vec4(glm::vec3(scale), 0.0f);
    }
    d.material = glm::vec4(displayGain, float(displayTonemap), 0.0f, scene.material.shininess);
    std::memcpy(res.buffer(Res::drawParams).mapped, &d, sizeof(d));
    drawLights = options.generalDrawShader ? passes::DrawLights{} : passes::drawLightsOf(d);
    // The CPU path deforms on the host and keeps the whole image; a deformed frame that left
    // meshBounds (the reach of the sampled poses) switches to it for good (renderFrame).
    drawObjectArea = options.drawWholeImage || options.cpuReference || drawWholeImage
                         ? passes::wholeImageArea(scene.imageSize)
                         : passes::drawAreaOf(d.model, d.viewProjection, meshBounds, scene.imageSize);
    drawLevel = passes::chooseDrawLevel(drawLevels, d.model, meshBounds, scene.camera.position, scene.camera.fovYDegrees,
                                        scene.imageSize.y);
    if (drawLevel < drawLevels.levels.size()) {
        res.info.drawFirstIndex = drawLevels.levels[drawLevel].firstIndex;
        res.info.drawIndexCount = drawLevels.levels[drawLevel].indexCount;
        const float pixel = passes::pixelSizeAtBounds(d.model, meshBounds, scene.camera.position, scene.camera.fovYDegrees,
                                                      scene.imageSize.y);
        drawErrorPixels = pixel > 0.0f ? drawLevels.levels[drawLevel].error * passes::maxScaleOf(d.model) / pixel : 0.0f;
    }
    // The triangles of the level drawn decide per-vertex lighting: a coarser level's are longer.
    const float levelMedianEdge = drawLevel > 0 ? drawLevels.levels[drawLevel].medianEdge : medianEdge;
    drawLights.perVertex = options.vertexLighting >= 0
                               ? options.vertexLighting == 1
                               : passes::useVertexLighting(ctx.properties.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU, levelMedianEdge,
                                                           d.model, meshBounds, scene.camera.position,
                                                           scene.camera.fovYDegrees, scene.imageSize.y);
    culling = passes::chooseCulling(scene.mesh.outwardClosed, d.model, meshBounds, scene.camera.position,
                                    scene.camera.nearPlane, scene.camera.fovYDegrees, aspect, scene.camera.imageShift);
    if (scene.technique.screenSpace()) {
        // The blur takes the draw's linear diffuse colour with the eye distance in alpha, over the
        // whole image (alpha 0 marks the background, which an area drawn last frame would not clear);
        // no specular reflection (it would be blurred), the display look after the blur.
        d.albedo.w = 0.0f;
        std::memcpy(res.buffer(Res::drawParams).mapped, &d, sizeof(d));
        drawLights.depthInAlpha = true;
        drawLights.perVertex = false;
        drawObjectArea = passes::wholeImageArea(scene.imageSize);
        shader::ScreenSpaceParams ss = screenSpaceKernel;
        ss.size = glm::ivec4(scene.imageSize.x, scene.imageSize.y, ss.size.z, 0);
        ss.projection.x = float(scene.imageSize.y) / (2.0f * std::tan(glm::radians(scene.camera.fovYDegrees) * 0.5f));
        ss.projection.z = d.material.x;
        ss.projection.w = d.material.y;
        std::memcpy(res.buffer(Res::screenSpaceParams).mapped, &ss, sizeof(ss));
    }
}

shader::DensityWarp Renderer::Impl::densityWarp() const {
    if (!animated || !res.info.heterogeneous) return shader::DensityWarp{};
    return densityWarpAt(deformFrame, scene.mesh, scene.time);
}

void Renderer::Impl::prepareDeform() {
    if (!animated || !deformDirty || options.cpuReference) return;
    Pose pose;
    shader::DeformParams params = deformParamsAt(deformFrame, scene.mesh, scene.time, &pose);
    passes::writeDeformFrame(res, params, deformFrame.animated ? &pose : nullptr);
    if (res.info.heterogeneous) { // only the warp: the deform pass writes the grid's origin on the GPU
        res.info.grid.densityWarp = densityWarp();
        std::memcpy(static_cast<char*>(res.buffer(Res::gridParams).mapped) + offsetof(shader::GridParams, densityWarp),
                    &res.info.grid.densityWarp, sizeof(shader::DensityWarp));
    }
    (void)graph.touch(passes::graphId(Res::deform));
    deformDirty = false;
}

bool Renderer::Impl::collectDeform(bool& leftDrawBounds) {
    leftDrawBounds = false;
    if (!animated || options.cpuReference) return true;
    shader::DeformBounds b = passes::readDeformBounds(res);
    if (b.status.x != 0) return false;
    spec.origin = glm::vec3(b.origin);
    res.info.grid.origin = glm::vec4(spec.origin, spec.voxelSize);
    const glm::vec3 lo(shader::orderedFloat(b.minBits.x), shader::orderedFloat(b.minBits.y), shader::orderedFloat(b.minBits.z));
    const glm::vec3 hi(shader::orderedFloat(b.maxBits.x), shader::orderedFloat(b.maxBits.y), shader::orderedFloat(b.maxBits.z));
    leftDrawBounds = !(glm::all(glm::greaterThanEqual(lo, meshBounds.min)) && glm::all(glm::lessThanEqual(hi, meshBounds.max)));
    return true;
}

void Renderer::Impl::prepareSubmit() {
    // A continuation goes on from what the last submit left, unless a pass before it writes the step
    // map again in this submit: the light pass reruns with a forced propagate (it cleared what
    // propagate overwrote), and soft-min starts again from every new exact step map.
    const graph::ResourceId stepMap = passes::graphId(Res::stepMap);
    const bool propagateRestarts = !continuing.propagate || graph.rewrittenBefore(propagatePass, stepMap);
    propagateRounds = {propagateRestarts ? 0 : propagationRoundsRecorded, roundsPerSubmit, propagateRestarts};
    const bool softminRestarts = !continuing.softmin || graph.rewrittenBefore(softminPass, stepMap);
    softminSweeps = {softminSweepsPerSubmit, scene.propagation.temperature, softminRestarts};
    // A fluence buffer the solve has never run on holds no fluence yet: start it at 0.
    fluenceSolve = {fluenceCyclesPerSubmit, !continuing.fluence, !graph.hasRun(fluencePass), lightFrame().list.count.x};
    if (scene.propagation.multi()) {
        const glm::vec3 centre = spec.origin + glm::vec3(spec.dims) * (spec.voxelSize * 0.5f);
        reference::clusterFrame(lightFrame().list, centre, multiClusters.tangent, multiClusters.bitangent);
    }
    if (nearSurfaceShade())
        fluenceView.eye = glm::vec3(glm::inverse(scene.transform.matrix()) * glm::vec4(scene.camera.position, 1.0f));
    drawFrame = {passes::chooseDrawArea(drawObjectArea, drawDirtyArea), scene.background, culling, drawLights.depthInAlpha ? 0.0f : 1.0f};
}

void Renderer::Impl::noteWhatRan() {
    auto ran = [&](const char* pass) {
        const std::vector<std::string>& names = graph.lastReport().ran;
        return std::find(names.begin(), names.end(), pass) != names.end();
    };
    if (ran("propagate")) propagationRoundsRecorded = propagateRounds.first + propagateRounds.count;
    if (ran("softmin")) softminSweepsRecorded = (softminSweeps.restart ? 0 : softminSweepsRecorded) + softminSweeps.count;
    if (ran("fluence")) fluenceCyclesRecorded = (fluenceSolve.restart ? 0 : fluenceCyclesRecorded) + fluenceSolve.cycles;
    if (ran("draw")) {
        drawPixels = uint64_t(drawFrame.area.extent.width) * drawFrame.area.extent.height;
        drawDirtyArea = drawObjectArea;
    }
    continuing = {};
}

Status Renderer::Impl::submitOnce(FrameStats& stats) {
    prepareSubmit();
    VK_CHECK(vkResetCommandBuffer(cmd, 0));
    VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    VK_CHECK(vkBeginCommandBuffer(cmd, &bi));
    const bool timed = options.timePasses && timer.pool != VK_NULL_HANDLE;
    if (timed) gpu::resetPassTimer(cmd, timer);
    gpu::VulkanExecutor executor(ctx, cmd, graphResources, timed ? &timer : nullptr);
    Status s = graph.execute(executor);
    VK_CHECK(vkEndCommandBuffer(cmd));
    if (!s) return s.error();
    VK_CHECK(vkResetFences(ctx.device, 1, &fence));
    VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    si.commandBufferCount = 1;
    si.pCommandBuffers = &cmd;
    VkResult r = gpu::noteDeviceLost(ctx, vkQueueSubmit(ctx.queue, 1, &si, fence));
    if (r == VK_ERROR_DEVICE_LOST) return makeError("rendering a frame: the Vulkan device was lost");
    if (r != VK_SUCCESS) return makeError(std::string("rendering a frame: vkQueueSubmit failed with ") + gpu::resultName(r));
    if (!(s = gpu::waitForFence(ctx, fence, 120.0, "rendering a frame"))) return s;
    noteWhatRan();
    stats.passesTimed = timed;
    const graph::FrameReport& report = graph.lastReport();
    for (PassTiming& p : stats.passes) {
        for (const std::string& ran : report.ran)
            if (ran == p.name) p.ran = true;
    }
    // Untimed (or no timestamps on the device): every pass keeps 0 ms.
    if (timed) {
        const std::vector<double> ms = gpu::readPassTimes(ctx, timer);
        for (graph::PassId pid : graph.executionOrder()) {
            std::string_view name = graph.passName(pid);
            for (PassTiming& p : stats.passes)
                if (p.name == name) p.gpuMs += ms[pid.index];
        }
    }
    ++stats.submits;
    return {};
}

Expected<bool> Renderer::Impl::continueSoftmin() {
    if (!res.info.softmin) return false;
    bool ran = false;
    for (const std::string& name : graph.lastReport().ran) ran |= name == "softmin";
    if (!ran) return false;
    const auto* control = static_cast<const shader::SoftminControl*>(res.buffer(Res::softminControl).mapped);
    if (passes::softminConverged(*control)) {
        // Next frame: a little more than this one needed, so it usually converges in one submit.
        softminSweepsPerSubmit = std::max<uint32_t>(4, control->state.x + 2);
        return false;
    }
    // s only decreases and every sweep that changes something finalises at least one more
    // level of the DAG, so no solution needs more sweeps than voxels (plus one that finds
    // nothing to do). More means a bug: stop rather than hang.
    const uint64_t cap = uint64_t(spec.voxelCount()) * res.info.channels + 2;
    if (softminSweepsRecorded > cap)
        return makeError("soft-min propagation did not converge within " + std::to_string(cap) + " sweeps (this is a bug)");
    softminSweepsPerSubmit = std::min<uint32_t>(softminSweepsPerSubmit * 2, 1024);
    continuing.softmin = true;
    Status f = graph.forceRun(softminPass);
    if (!f) return f.error();
    return true;
}

Expected<bool> Renderer::Impl::continueFluence(FrameStats& stats) {
    if (!res.info.fluence) return false;
    bool ran = false;
    for (const std::string& name : graph.lastReport().ran) ran |= name == "fluence";
    if (!ran) return false;
    const auto* control = static_cast<const shader::FluenceControl*>(res.buffer(Res::fluenceControl).mapped);
    stats.fluenceCycles = control->state.x;
    stats.fluenceResidual = control->residual.x;
    stats.fluenceStartResidual = control->residual.w;
    stats.fluenceCapped = control->state.z != 0;
    stats.fluenceLostSamples = control->state.w;
    if (passes::fluenceFinished(*control)) {
        // Next frame: one cycle more than the most any of the last frames needed (the warm start
        // from this frame's fluence usually needs fewer), so it usually finishes in one submit.
        recentFluenceCycles[recentFluenceCyclesNext++ % recentFluenceCycles.size()] = control->state.x;
        const uint32_t most = *std::max_element(recentFluenceCycles.begin(), recentFluenceCycles.end());
        fluenceCyclesPerSubmit = std::max<uint32_t>(2, most + 1);
        return false;
    }
    // The check stops the solve at the hard cap, so it cannot need more cycles than that: more
    // means a bug. Stop rather than hang.
    if (control->state.x > uint32_t(scene.propagation.maxCycles) || fluenceCyclesRecorded > uint32_t(scene.propagation.maxCycles) + 1)
        return makeError("the fluence solve did not stop at its cap of " + std::to_string(scene.propagation.maxCycles) +
                         " V-cycles (" + std::to_string(control->state.x) + " run, " + std::to_string(fluenceCyclesRecorded) +
                         " recorded; this is a bug)");
    fluenceCyclesPerSubmit = std::min<uint32_t>(fluenceCyclesPerSubmit * 2, uint32_t(scene.propagation.maxCycles));
    continuing.fluence = true;
    Status f = graph.forceRun(fluencePass);
    if (!f) return f.error();
    return true;
}

// The compute passes' pipelines for the scene (the GPU path only).
Status Renderer::Impl::createComputePasses() {
    if (!voxelTechnique()) { // the baselines' own, and the deform pass
        if (scene.technique.screenSpace()) {
            auto ss = passes::createScreenSpacePass(ctx);
            if (!ss) return ss.error();
            screenSpace = *ss;
        }
        auto t = passes::createThicknessPass(ctx, scene.technique.thickness() || scene.technique.transmittance);
        if (!t) return t.error();
        thickness = *t;
        if (animated) {
            auto dp = passes::createDeformPass(ctx, deformFrame.animated, passes::weldIsIdentity(scene.mesh));
            if (!dp) return dp.error();
            deformPass = *dp;
        }
        return {};
    }
    auto v = passes::createVoxelizePass(ctx, res.info.heterogeneous);
    if (!v) return v.error();
    voxelize = *v;
    auto l = passes::createLightPass(ctx, lightTypes);
    if (!l) return l.error();
    light = *l;
    auto p = passes::createPropagatePass(ctx, res.info.heterogeneous,
                                         options.propagationSweepPairs > 0 ? uint32_t(options.propagationSweepPairs) : 4u,
                                         options.propagateRgbTogether && res.info.channels == 3);
    if (!p) return p.error();
    propagate = *p;
    if (res.info.softmin) {
        auto sm = passes::createSoftminPass(ctx, res.info.heterogeneous);
        if (!sm) return sm.error();
        softmin = *sm;
    }
    if (scene.propagation.multi()) {
        auto mp = passes::createMultiPass(ctx, res.info.perLightMaps);
        if (!mp) return mp.error();
        multi = *mp;
    }
    auto r = passes::createRadiancePass(ctx, res.info.stepMaps, scene.propagation.multi() && !res.info.perLightMaps);
    if (!r) return r.error();
    radiance = *r;
    if (res.info.fluence) {
        auto f = passes::createFluencePass(ctx, res.info.channels, res.info.heterogeneous);
        if (!f) return f.error();
        fluence = *f;
    }
    auto sh = passes::createShadePass(ctx, res.info.channels == 3);
    if (!sh) return sh.error();
    shade = *sh;
    if (animated) {
        auto dp = passes::createDeformPass(ctx, deformFrame.animated, passes::weldIsIdentity(scene.mesh));
        if (!dp) return dp.error();
        deformPass = *dp;
    }
    return {};
}

// The frame's submits on the GPU path: one, and a continuation for as long as the propagation,
// the soft-min sweeps or the fluence solve needs more than was recorded. Returns the propagation
// rounds that ran (0 if propagate did not run).
Expected<uint32_t> Renderer::Impl::submitUntilDone(FrameStats& stats) {
    if (recentRounds[0] == 0) {
        // No frame has propagated yet: record about as many rounds as the scanned meshes need
        // across their grid (half its bricks on the longest axis, plus four: 8 at N = 32, 20 at
        // N = 128, where the bunny needs 16), so that a first frame seldom needs a second submit.
        const glm::ivec3 dims(spec.dims);
        const uint32_t bricks = uint32_t(std::max({dims.x, dims.y, dims.z}) + STEPMAP_BRICK - 1) / STEPMAP_BRICK;
        roundsPerSubmit = std::max(roundsPerSubmit, bricks / 2 + 4);
    }
    uint32_t totalRounds = 0;
    for (;;) {
        Status s = submitOnce(stats);
        if (!s) return s.error();
        bool propagated = false;
        for (const std::string& ran : graph.lastReport().ran) propagated |= ran == "propagate";
        if (!propagated) {
            Expected<bool> more = continueSoftmin();
            if (!more) return more.error();
            if (*more) continue;
            Expected<bool> moreFluence = continueFluence(stats);
            if (!moreFluence) return moreFluence.error();
            if (*moreFluence) continue;
            break;
        }
        const auto* control = static_cast<const shader::PropagateControl*>(res.buffer(Res::propagateControl).mapped);
        const bool converged = passes::propagateConverged(*control, propagationRoundsRecorded);
        totalRounds = control->state.x;
        stats.propagationBrickVisits = control->state.z;
        if (std::getenv("STEPMAP_DEBUG_PROPAGATE"))
            std::fprintf(stderr, "propagate: %u rounds recorded, %u run, %u brick visits; lists %u %u\n",
                         propagationRoundsRecorded, control->state.x, control->state.z, control->list0.w, control->list1.w);
        if (converged) {
            Expected<bool> more = continueSoftmin();
            if (!more) return more.error();
            if (*more) continue;
            break;
        }
        // The hard cap: in round r every voxel whose shortest path has r steps is final (its
        // predecessor's brick queued it, or relaxed it locally), so no exact step map needs more
        // rounds than there are solid voxels, plus one that finds nothing to do. More means a bug:
        // stop rather than hang.
        const auto* vc = static_cast<const shader::GridCounters*>(res.buffer(Res::voxelCounters).mapped);
        uint32_t cap = vc->voxels.x + 2;
        if (propagationRoundsRecorded > cap)
            return makeError("propagation did not converge within " + std::to_string(cap) + " rounds (this is a bug)");
        roundsPerSubmit = std::min<uint32_t>(roundsPerSubmit * 2, 1024);
        continuing.propagate = true; // the next submit goes on from the work lists this one left
        Status f = graph.forceRun(propagatePass);
        if (!f) return f.error();
    }
    // Next frame: record a little more than the most any of the last frames needed, so it
    // usually converges in one submit. A deforming mesh's rounds move by a few from frame to frame
    // (14-19 for the bunny at N = 128), and a frame that needs more than were recorded runs its
    // radiance, shade and draw again after the continuation; an empty round costs one indirect
    // dispatch of no workgroups and a barrier.
    if (totalRounds > 0) {
        recentRounds[recentRoundsNext++ % recentRounds.size()] = totalRounds;
        const uint32_t most = *std::max_element(recentRounds.begin(), recentRounds.end());
        roundsPerSubmit = std::max<uint32_t>(4, most + 2);
    }

    return totalRounds;
}

Renderer::Renderer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Renderer::~Renderer() = default;

int Renderer::channels() const { return int(impl_->res.info.channels); }

Expected<std::unique_ptr<Renderer>> Renderer::create(gpu::Context& ctx, const Scene& scene, const RenderOptions& options) {
    if (scene.mesh.triangleCount() == 0) return makeError("the mesh has no triangles to draw");
    if (scene.resolution < 2) return makeError("resolution " + std::to_string(scene.resolution) + " is too small: N must be >= 2");
    if (scene.imageSize.x <= 0 || scene.imageSize.y <= 0) return makeError("image size must be positive");
    if (options.msaaSamples != 1 && options.msaaSamples != 2 && options.msaaSamples != 4 && options.msaaSamples != 8)
        return makeError("MSAA samples must be 1, 2, 4 or 8");
    if (options.lightTrianglePairs < -1 || options.lightTrianglePairs > 1)
        return makeError("lightTrianglePairs must be -1 (choose), 0 or 1");
    if (options.litMesh < -1 || options.litMesh > 1) return makeError("litMesh must be -1 (choose), 0 (the mesh) or 1 (simplified)");
    if (options.drawMesh < -1 || options.drawMesh > 1)
        return makeError("drawMesh must be -1 (choose), 0 (the mesh) or 1 (simplified levels)");
    if (options.vertexLighting < -1 || options.vertexLighting > 1)
        return makeError("vertexLighting must be -1 (choose), 0 (per pixel) or 1 (per vertex)");
    if (scene.lights().size() > STEPMAP_MAX_LIGHTS)
        return makeError("the scene has " + std::to_string(scene.lights().size()) + " lights; at most " +
                         std::to_string(STEPMAP_MAX_LIGHTS) + " are supported");
    if (scene.technique.thickness() && (scene.technique.mapSize < kMinThicknessMap || scene.technique.mapSize > kMaxThicknessMap))
        return makeError("thickness map size " + std::to_string(scene.technique.mapSize) + " is out of range [" +
                         std::to_string(kMinThicknessMap) + ", " + std::to_string(kMaxThicknessMap) + "]");
    auto impl = std::make_unique<Impl>(ctx);
    Impl& m = *impl;
    m.scene = scene;
    if (!scene.technique.voxel()) {
        // A baseline has no voxel grid and no propagation: its placeholder grid is coarse (N = 16;
        // the deform pass still places it, and a deforming mesh's reach, which sizes the light
        // depth maps, has a margin of two of its voxels), and the voxel methods' settings are left out.
        m.scene.resolution = 16;
        m.scene.propagation = PropagationSettings{};
    }
    m.options = options;
    m.res.info.channels = scene.material.isGrey() ? 1 : 3;
    m.res.info.heterogeneous = scene.material.isHeterogeneous();
    m.res.info.robustVoxelization = scene.mesh.boundaryEdges > 0; // a watertight mesh does not pay for it
    m.res.info.softmin = m.scene.propagation.softmin();
    m.res.info.fluence = m.scene.propagation.fluence();
    const reference::StepMapPlan plan = reference::planStepMaps(m.scene.propagation, int(scene.lights().size()));
    m.res.info.stepMaps = uint32_t(plan.maps);
    m.res.info.perLightMaps = plan.perLight;
    m.res.info.triangleCount = uint32_t(scene.mesh.triangleCount());
    m.res.info.weldedVertexCount = uint32_t(scene.mesh.weldedPositions.size());
    m.res.info.drawIndexCount = uint32_t(scene.mesh.indices.size());
    m.res.info.drawVertexCount = uint32_t(scene.mesh.positions.size());
    m.res.info.drawVerticesAreWelded = passes::weldIsIdentity(scene.mesh);
    m.res.info.technique = scene.technique.kind;
    Bounds bounds = scene.mesh.bounds();
    if (!(glm::max(bounds.extent().x, glm::max(bounds.extent().y, bounds.extent().z)) > 0.0f))
        return makeError("the mesh has no extent: all vertices are at one point");
    m.animated = scene.deform.kind != DeformKind::None;
    m.meshBounds = bounds;
    m.medianEdge = passes::medianLongestEdge(scene.mesh);
    if (m.animated) {
        auto frame = makeDeformFrame(scene.mesh, scene.deform, m.scene.resolution, std::max(0, options.deformMarginVoxels));
        if (!frame) return frame.error();
        m.deformFrame = *frame;
        m.spec = m.deformFrame.window; // the capacity; the origin follows the mesh every frame
        m.res.info.skinned = m.deformFrame.animated;
        if (const MeshAnimation* anim = m.res.info.skinned ? scene.mesh.animation.get() : nullptr) {
            m.res.info.jointCount = uint32_t(anim->jointNodes.size());
            m.res.info.morphTargets = uint32_t(anim->morphTargets);
        }
        // Back-face culling asks whether the camera is outside the mesh: for a moving mesh, outside
        // every place the deformation takes it.
        m.meshBounds = m.deformFrame.reach;
    } else {
        m.spec = fitGrid(bounds, m.scene.resolution);
    }
    // Several step maps multiply the per-channel buffers' size (counted as more channels: an upper bound).
    if (!gridFits(ctx, m.spec, int(m.res.info.stepMapPlanes()), m.res.info.heterogeneous)) {
        int best = largestFittingResolution(ctx, bounds, int(m.res.info.stepMapPlanes()), m.res.info.heterogeneous);
        GridFootprint f = gridFootprint(m.spec, int(m.res.info.stepMapPlanes()), m.res.info.heterogeneous);
        return makeError("resolution " + std::to_string(m.scene.resolution) + " needs a " + std::to_string(m.spec.dims.x) + "x" +
                         std::to_string(m.spec.dims.y) + "x" + std::to_string(m.spec.dims.z) + " grid (" +
                         std::to_string(f.total >> 20) + " MiB) which does not fit this device (" +
                         ctx.properties.deviceName + "); the largest resolution that fits is " + std::to_string(best));
    }
    VkSampleCountFlagBits samples = VkSampleCountFlagBits(options.msaaSamples);
    if (!(ctx.properties.limits.framebufferColorSampleCounts & samples)) return makeError("this device does not support that MSAA sample count");

    m.lit = passes::makeLitMesh(scene.mesh, m.spec.voxelSize, options.litMesh);
    m.res.info.triangleCount = uint32_t(m.lit.indices.size() / 3);
    const bool cpuDevice = ctx.properties.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU;
    m.drawLevels = passes::makeDrawLevels(scene.mesh, options.drawMesh == 1 || (options.drawMesh == -1 && cpuDevice));
    Status s = m.createBuffers();
    if (!s) return s.error();
    m.allocatedVoxels = m.spec.voxelCount();
    m.allocatedColumnWords = uint64_t(m.spec.dims.x) * m.spec.dims.y * ((m.spec.dims.z + 31) / 32);
    m.writeGridParams();
    m.writeDrawParams();
    // The memory first, the pipelines (which take lavapipe longest) last: what cannot be had is
    // found before any time goes into compiling. On any failure `impl` frees what was made.
    auto t = passes::createDrawTargets(ctx, {uint32_t(scene.imageSize.x), uint32_t(scene.imageSize.y)}, passes::kColourFormat,
                                       samples,
                                       VK_IMAGE_USAGE_TRANSFER_SRC_BIT | (scene.technique.screenSpace() ? VkImageUsageFlags(VK_IMAGE_USAGE_STORAGE_BIT) : VkImageUsageFlags(0)));
    if (!t) return t.error();
    m.targets = *t;
    m.drawDirtyArea = passes::wholeImageArea(scene.imageSize); // nothing cleared yet
    auto cmd = gpu::allocateCommandBuffer(ctx, "renderer frame");
    if (!cmd) return cmd.error();
    m.cmd = *cmd;
    auto fence = gpu::createFence(ctx, "renderer frame");
    if (!fence) return fence.error();
    m.fence = *fence;
    auto d = passes::createDrawPass(ctx, passes::kColourFormat, samples, m.drawLights);
    if (!d) return d.error();
    m.draw = *d;
    if (!options.cpuReference)
        if (Status made = m.createComputePasses(); !made) return made.error();

    s = m.buildGraph();
    if (!s) return s.error();
    auto timer = gpu::createPassTimer(ctx, uint32_t(m.graph.executionOrder().size() + 8));
    if (!timer) return timer.error();
    m.timer = *timer;

    std::unique_ptr<Renderer> renderer(new Renderer(std::move(impl)));
    renderer->gridSpec_ = renderer->impl_->spec;
    renderer->imageSize_ = scene.imageSize;
    return renderer;
}

Status Renderer::renderFrame() {
    Impl& m = *impl_;
    FrameStats stats;
    m.drawPixels = 0; // set when the draw runs (noteWhatRan)
    stats.grid = m.spec;
    stats.triangles = uint32_t(m.scene.mesh.triangleCount());
    stats.litTriangles = m.res.info.triangleCount;
    stats.litMeshError = m.lit.error;
    stats.drawTriangles = m.res.info.drawIndexCount / 3;
    stats.drawErrorPixels = m.drawErrorPixels;
    stats.weldedVertices = m.res.info.weldedVertexCount;
    stats.degenerateTriangles = m.scene.mesh.degenerateTriangles;
    stats.boundaryEdges = m.scene.mesh.boundaryEdges;
    stats.bufferBytes = m.bufferBytes;
    stats.vertexLighting = m.drawLights.perVertex;
    stats.densityBytes = m.res.info.heterogeneous ? m.scene.material.density.values.size() * 4 : 0;
    stats.stepCostBytes = m.res.info.heterogeneous ? m.spec.voxelCount() * 4 * m.res.info.channels : 0;
    for (graph::PassId pid : m.graph.executionOrder()) stats.passes.push_back({std::string(m.graph.passName(pid)), 0.0, false});
    // The lights may have changed number or types since the last frame (setLights, setRadianceOnly).
    if (Status s = passes::useDrawLights(m.ctx, m.draw, m.drawLights); !s) return s;
    if (!m.options.cpuReference)
        if (Status s = passes::useLightTypes(m.ctx, m.light, m.lightTypes); !s) return s;

    stats.time = m.scene.time;
    if (m.options.cpuReference) {
        if (m.cpuDirty && m.animated) {
            Expected<bool> fits = m.deformOnCpuPath();
            if (!fits) return fits.error();
            if (!*fits) return growGrid();
            stats.grid = m.spec;
        }
        if (m.cpuDirty) {
            Status s = m.voxelTechnique() ? m.runCpuStages(stats) : m.runCpuBaseline(stats);
            if (!s) return s;
        }
        Status s = m.submitOnce(stats);
        if (!s) return s;
        auto count = [](const std::vector<uint8_t>& v) { uint32_t n = 0; for (uint8_t x : v) n += x; return n; };
        stats.solidVoxels = count(m.cpuGrid.solid);
        stats.surfaceVoxels = count(m.cpuGrid.surface);
        for (float a : m.cpuGrid.a) stats.sourceVoxels += std::isfinite(a) ? 1u : 0u;
        stats.unshadedVertices = m.cpuUnshaded;
        stats.drawPixels = m.drawPixels;
        stats_ = stats;
        gridSpec_ = m.spec;
        return {};
    }

    m.prepareDeform();
    Expected<uint32_t> rounds = m.submitUntilDone(stats);
    if (!rounds) return rounds.error();
    const uint32_t totalRounds = *rounds;

    bool leftDrawBounds = false;
    if (!m.collectDeform(leftDrawBounds)) return growGrid();
    if (leftDrawBounds && !m.drawWholeImage) {
        // The draw's area came from meshBounds, and this pose went past it (poses between the
        // sampled ones): draw the frame again over the whole image, and from now on.
        m.drawWholeImage = true;
        m.writeDrawParams();
        if (Status f = m.graph.forceRun(m.drawPass); !f) return f;
        if (Status s = m.submitOnce(stats); !s) return s;
    }
    stats.drawPixels = m.drawPixels;
    stats.grid = m.spec;
    gridSpec_ = m.spec;

    if (!m.voxelTechnique()) { // no voxel pass wrote the counters
        stats_ = stats;
        return {};
    }
    const auto* vc = static_cast<const shader::GridCounters*>(m.res.buffer(Res::voxelCounters).mapped);
    const auto* sc = static_cast<const shader::GridCounters*>(m.res.buffer(Res::sourceCounters).mapped);
    const auto* hc = static_cast<const shader::GridCounters*>(m.res.buffer(Res::shadeCounters).mapped);
    stats.solidVoxels = vc->voxels.x;
    stats.surfaceVoxels = vc->voxels.y;
    stats.sourceVoxels = m.res.info.fluence ? 0 : sc->voxels.z; // the fluence method has no step-map sources
    stats.unshadedVertices = hc->voxels.w;
    stats.propagationRounds = totalRounds ? totalRounds : stats_.propagationRounds;
    if (!totalRounds) stats.propagationBrickVisits = stats_.propagationBrickVisits;
    stats_ = stats;
    return {};
}

Status Renderer::readImage(std::vector<float>& rgba) const {
    const Impl& m = *impl_;
    size_t n = size_t(m.scene.imageSize.x) * m.scene.imageSize.y * 4;
    rgba.resize(n);
    const uint16_t* half = static_cast<const uint16_t*>(m.res.buffer(Res::readback).mapped);
    for (size_t i = 0; i < n; ++i) rgba[i] = glm::unpackHalf1x16(half[i]);
    return {};
}

Status Renderer::readImageHalf(uint16_t* rgbaHalf, size_t count) const {
    const Impl& m = *impl_;
    size_t n = size_t(m.scene.imageSize.x) * m.scene.imageSize.y * 4;
    if (count != n)
        return makeError("readImageHalf: room for " + std::to_string(count) + " half floats, the image has " +
                         std::to_string(n));
    std::memcpy(rgbaHalf, m.res.buffer(Res::readback).mapped, n * sizeof(uint16_t));
    return {};
}

Expected<reference::VoxelGrid> Renderer::readGrid() const {
    const Impl& m = *impl_;
    if (!m.voxelTechnique())
        return makeError(std::string("readGrid: the ") + techniqueName(m.scene.technique.kind) + " technique has no voxel grid");
    if (m.options.cpuReference) return m.cpuGrid;
    reference::VoxelGrid g;
    g.spec = m.spec;
    g.channels = int(m.res.info.channels);
    size_t v = m.spec.voxelCount(), c = m.res.info.channels;
    std::vector<uint32_t> flags(v);
    std::vector<glm::uvec4> accum(v);
    g.a.resize(v);
    g.w.resize(v * c);
    g.radiance.resize(v * c);
    Status s;
    if (!(s = gpu::downloadBuffer(m.ctx, m.res.buffer(Res::voxelFlags), flags.data(), v * 4))) return s.error();
    if (m.res.info.fluence) {
        // No step map: the light's power per voxel and the fluence instead (a and w stay +inf).
        std::fill(g.a.begin(), g.a.end(), std::numeric_limits<float>::infinity());
        std::fill(g.w.begin(), g.w.end(), std::numeric_limits<float>::infinity());
        std::vector<uint64_t> fixed(v * c);
        if (!(s = gpu::downloadBuffer(m.ctx, m.res.buffer(Res::fluenceSource), fixed.data(), fixed.size() * 8))) return s.error();
        const double unit = double(m.spec.voxelSize) * double(m.spec.voxelSize) / STEPMAP_FLUENCE_FIXED_SCALE;
        g.fluenceSource.resize(fixed.size());
        for (size_t i = 0; i < fixed.size(); ++i) g.fluenceSource[i] = double(fixed[i]) * unit;
        g.fluence.resize(v * c);
        if (!(s = gpu::downloadBuffer(m.ctx, m.res.buffer(Res::fluencePhi), g.fluence.data(), g.fluence.size() * 4))) return s.error();
        for (size_t i = 0; i < v; ++i)
            if (!(flags[i] & STEPMAP_FLAG_SOLID))
                for (size_t ch = 0; ch < c; ++ch) g.fluence[ch * v + i] = 0.0f; // cells outside the system keep old values
        if (m.scene.propagation.singleScattering) {
            const size_t lights = size_t(m.lightFrame().list.count.x);
            g.fluenceLightDepth.resize(lights * v);
            if (!(s = gpu::downloadBuffer(m.ctx, m.res.buffer(Res::fluenceLightDepth), g.fluenceLightDepth.data(), g.fluenceLightDepth.size() * 4)))
                return s.error();
            for (size_t l = 0; l < lights; ++l)
                for (size_t i = 0; i < v; ++i)
                    if (!(flags[i] & STEPMAP_FLAG_SOLID)) g.fluenceLightDepth[l * v + i] = 0.0f; // written at the solid voxels only
        }
    } else {
        if (!(s = gpu::downloadBuffer(m.ctx, m.res.buffer(Res::lightSums), accum.data(), v * 16))) return s.error();
        if (!(s = gpu::downloadBuffer(m.ctx, m.res.buffer(Res::sourceDepth), g.a.data(), v * 4))) return s.error();
    }
    if (m.scene.propagation.multi()) {
        g.maps = int(m.res.info.stepMaps);
        g.w.resize(v * c * m.res.info.stepMaps);
        g.mapSources.resize(v * m.res.info.stepMaps);
        if (!(s = gpu::downloadBuffer(m.ctx, m.res.buffer(Res::mapSources), g.mapSources.data(), g.mapSources.size() * 4))) return s.error();
        g.mapWeights = passes::multiWeights(m.res);
    }
    if (!m.res.info.fluence &&
        !(s = gpu::downloadBuffer(m.ctx, m.res.info.softmin ? m.res.buffer(Res::softStepMap) : m.res.buffer(Res::stepMap), g.w.data(), g.w.size() * 4)))
        return s.error();
    if (m.res.info.softmin) {
        g.exactW.resize(v * c);
        if (!(s = gpu::downloadBuffer(m.ctx, m.res.buffer(Res::stepMap), g.exactW.data(), v * 4 * c))) return s.error();
    }
    // A frame computes the radiance of the surface voxels only (all that shade reads); the grid
    // returned has every voxel's, from the same shader run over the whole grid.
    s = gpu::submitAndWait(m.ctx, [&](VkCommandBuffer cmd) {
        gpu::computeToComputeBarrier(m.ctx, cmd);
        if (m.res.info.fluence) passes::recordFluenceExitanceWholeGrid(m.ctx, cmd, m.fluence, m.res);
        else passes::recordRadianceWholeGrid(m.ctx, cmd, m.radiance, m.res);
        gpu::computeToTransferBarrier(m.ctx, cmd);
    });
    if (!s) return s.error();
    if (!(s = gpu::downloadBuffer(m.ctx, m.res.buffer(Res::voxelRadiance), g.radiance.data(), v * 4 * c))) return s.error();
    for (float& r : g.radiance) r = std::fabs(r); // the sign bit marks voxels that are not surface voxels
    g.solid.resize(v);
    g.surface.resize(v);
    g.lambertSum.resize(v);
    g.areaSum.resize(v);
    double scale = STEPMAP_LIGHT_FIXED_SCALE / (double(m.spec.voxelSize) * double(m.spec.voxelSize));
    for (size_t i = 0; i < v; ++i) {
        g.solid[i] = (flags[i] & STEPMAP_FLAG_SOLID) ? 1 : 0;
        g.surface[i] = (flags[i] & STEPMAP_FLAG_SURFACE) ? 1 : 0;
        g.lambertSum[i] = (double(accum[i].y) * 4294967296.0 + double(accum[i].x)) / scale;
        g.areaSum[i] = (double(accum[i].w) * 4294967296.0 + double(accum[i].z)) / scale;
    }
    if (m.res.info.heterogeneous) {
        g.cost.resize(v * c);
        if (!(s = gpu::downloadBuffer(m.ctx, m.res.buffer(Res::stepCost), g.cost.data(), v * 4 * c))) return s.error();
    } else {
        g.cost.assign(v * c, 0.0f);
        for (size_t ch = 0; ch < c; ++ch)
            for (size_t i = 0; i < v; ++i) g.cost[ch * v + i] = g.solid[i] ? m.res.info.grid.medium[1 + int(ch)] : 0.0f;
    }
    return g;
}

namespace {

// A vec4-per-vertex radiance buffer as `channels` floats per vertex.
Expected<std::vector<float>> readPackedRadiance(const gpu::Context& ctx, const gpu::Buffer& buffer, size_t vertices, size_t c) {
    std::vector<glm::vec4> packed(vertices);
    Status s = gpu::downloadBuffer(ctx, buffer, packed.data(), packed.size() * 16);
    if (!s) return s.error();
    std::vector<float> out(packed.size() * c);
    for (size_t i = 0; i < packed.size(); ++i)
        for (size_t ch = 0; ch < c; ++ch) out[i * c + ch] = packed[i][int(ch)];
    return out;
}

} // namespace

Expected<std::vector<uint32_t>> Renderer::readLightDepthMaps() const {
    const Impl& m = *impl_;
    if (m.voxelTechnique()) return makeError("readLightDepthMaps: only the thickness and screen-space techniques have light depth maps");
    if (m.options.cpuReference) return m.cpuLightDepthMaps;
    const size_t texels = size_t(m.scene.technique.mapSize) * size_t(m.scene.technique.mapSize) * m.res.info.thicknessLights;
    std::vector<uint32_t> out(texels);
    if (Status s = gpu::downloadBuffer(m.ctx, m.res.buffer(Res::lightDepthMaps), out.data(), out.size() * 4); !s) return s.error();
    return out;
}

Expected<std::vector<float>> Renderer::readFrameRadiance() const {
    const Impl& m = *impl_;
    if (!m.voxelTechnique())
        return makeError(std::string("readFrameRadiance: the ") + techniqueName(m.scene.technique.kind) + " technique has no voxel radiance");
    if (m.options.cpuReference) return makeError("readFrameRadiance: the CPU path keeps no radiance buffer");
    std::vector<float> out(m.spec.voxelCount() * m.res.info.channels);
    if (Status s = gpu::downloadBuffer(m.ctx, m.res.buffer(Res::voxelRadiance), out.data(), out.size() * 4); !s) return s.error();
    return out;
}

Expected<std::vector<float>> Renderer::readDrawRadiance() const {
    const Impl& m = *impl_;
    if (m.res.info.drawVerticesAreWelded) return readVertexRadiance(); // the draw reads vertexRadiance itself
    return readPackedRadiance(m.ctx, m.res.buffer(Res::drawRadiance), m.res.info.drawVertexCount, m.res.info.channels);
}

Expected<std::vector<float>> Renderer::readVertexRadiance() const {
    const Impl& m = *impl_;
    return readPackedRadiance(m.ctx, m.res.buffer(Res::vertexRadiance), m.res.info.weldedVertexCount, m.res.info.channels);
}

void Renderer::setLight(const Light& light) {
    Impl& m = *impl_;
    m.scene.light = light;
    m.writeGridParams();
    m.writeDrawParams();
    m.cpuDirty = true;
    (void)m.graph.touch(passes::graphId(Res::light));
}

Status Renderer::setLights(const std::vector<Light>& lights) {
    Impl& m = *impl_;
    if (lights.empty()) return makeError("setLights: at least one light is needed");
    if (lights.size() > STEPMAP_MAX_LIGHTS)
        return makeError("setLights: " + std::to_string(lights.size()) + " lights; at most " + std::to_string(STEPMAP_MAX_LIGHTS) +
                         " are supported");
    const reference::StepMapPlan plan = reference::planStepMaps(m.scene.propagation, int(lights.size()));
    if (uint32_t(plan.maps) != m.res.info.stepMaps || plan.perLight != m.res.info.perLightMaps)
        return makeError("setLights: with several step maps (one per light) a change of the light count needs a new Renderer");
    m.scene.light = lights[0];
    m.scene.moreLights.assign(lights.begin() + 1, lights.end());
    m.writeGridParams();
    m.writeDrawParams();
    m.cpuDirty = true;
    (void)m.graph.touch(passes::graphId(Res::light));
    return {};
}

void Renderer::setPassTiming(bool timePasses) { impl_->options.timePasses = timePasses; }

void Renderer::setCamera(const Camera& camera) {
    Impl& m = *impl_;
    m.scene.camera = camera;
    m.writeDrawParams();
    if (m.scene.propagation.viewDependent()) m.cpuDirty = true; // the vertices' radiance depends on the camera
    (void)m.graph.touch(passes::graphId(Res::view));
}

VkImage Renderer::colourImage() const { return impl_->targets.colour.image; }

Status Renderer::setMaterial(const Material& material) {
    Impl& m = *impl_;
    const Material& old = m.scene.material;
    if (material.isGrey() != old.isGrey())
        return makeError("setMaterial: switching between grey and RGB coefficients needs a new Renderer");
    const bool newField = material.density.dims != old.density.dims || material.density.values != old.density.values ||
                          material.density.boxMin != old.density.boxMin || material.density.boxMax != old.density.boxMax;
    if (newField) {
        if (material.isHeterogeneous() != old.isHeterogeneous())
            return makeError("setMaterial: switching between a homogeneous and a heterogeneous medium needs a new Renderer");
        if (material.density.values.size() != old.density.values.size())
            return makeError("setMaterial: a density field of " + std::to_string(material.density.values.size()) +
                             " samples (the renderer holds " + std::to_string(old.density.values.size()) + ") needs a new Renderer");
        Status up = gpu::uploadBuffer(m.ctx, m.res.buffer(Res::density), material.density.values.data(), material.density.values.size() * 4);
        if (!up) return up;
        (void)m.graph.touch(passes::graphId(Res::density));
    }
    bool medium = newField || material.sigmaS != old.sigmaS || material.sigmaA != old.sigmaA || material.g != old.g ||
                  material.calibration != old.calibration; // the calibration sets the step cost and the radiance scale
    bool lightInput = material.transmittance != old.transmittance;
    bool look = material.colour != old.colour || material.specular != old.specular || material.shininess != old.shininess ||
                material.radianceScaleOverride != old.radianceScaleOverride;
    m.scene.material = material;
    m.writeGridParams();
    m.writeDrawParams();
    if (medium || lightInput) m.cpuDirty = true;
    if (medium) (void)m.graph.touch(passes::graphId(Res::medium));
    if (lightInput) (void)m.graph.touch(passes::graphId(Res::light));
    if (look) (void)m.graph.touch(passes::graphId(Res::look));
    return {};
}

void Renderer::setRadianceOnly(bool radianceOnly) {
    Impl& m = *impl_;
    if (m.radianceOnly == radianceOnly) return;
    m.radianceOnly = radianceOnly;
    m.writeDrawParams();
    (void)m.graph.touch(passes::graphId(Res::look));
}

void Renderer::setDisplayLook(float exposureEv, Tonemap tonemap) {
    Impl& m = *impl_;
    const float gain = std::exp2(exposureEv);
    if (m.displayGain == gain && m.displayTonemap == int(tonemap)) return;
    m.displayGain = gain;
    m.displayTonemap = int(tonemap);
    m.writeDrawParams();
    (void)m.graph.touch(passes::graphId(Res::look));
}

void Renderer::setTransform(const Transform& transform) {
    Impl& m = *impl_;
    m.scene.transform = transform;
    m.writeGridParams();
    m.writeDrawParams();
    m.cpuDirty = true;
    (void)m.graph.touch(passes::graphId(Res::view));
    (void)m.graph.touch(passes::graphId(Res::light)); // the light's direction in the object's frame changed
    (void)m.graph.touch(passes::graphId(Res::medium));     // the scale changes the step cost
}

// --- Deformation ---------------------------------------------------------------------------

Status Renderer::recreate(const RenderOptions& options) {
    Impl& m = *impl_;
    auto fresh = create(m.ctx, m.scene, options);
    if (!fresh) return fresh.error();
    impl_ = std::move((*fresh)->impl_);
    gridSpec_ = impl_->spec;
    imageSize_ = impl_->scene.imageSize;
    return {};
}

Status Renderer::growGrid() {
    RenderOptions o = impl_->options;
    o.deformMarginVoxels = std::max(1, o.deformMarginVoxels) * 2 + 1;
    if (o.deformMarginVoxels > 64)
        return makeError("the deformed mesh keeps leaving its voxel grid even with a margin of 64 voxels (this is a bug)");
    Status s = recreate(o);
    if (!s) return s;
    s = renderFrame();
    stats_.gridGrew = true;
    return s;
}

void Renderer::setTime(double seconds) {
    Impl& m = *impl_;
    if (seconds == m.scene.time) return;
    m.scene.time = seconds;
    if (!m.animated) return;
    m.deformDirty = true;
    m.cpuDirty = true;
}

double Renderer::time() const { return impl_->scene.time; }

Status Renderer::setDeform(const DeformSettings& settings) {
    Impl& m = *impl_;
    if (settings == m.scene.deform) return {};
    Status s = checkDeform(settings, m.scene.mesh);
    if (!s) return s;
    DeformSettings speedOnly = m.scene.deform;
    speedOnly.speed = settings.speed;
    if (m.animated && speedOnly == settings) {
        // The same set of poses, played at another rate: the grid's capacity still holds.
        m.scene.deform = settings;
        m.deformFrame.settings = settings;
        m.deformDirty = true;
        m.cpuDirty = true;
        return {};
    }
    // Another procedural deformer, amplitude or axis: other poses, so another grid. When it fits
    // the grid buffers already made, only the grid and the parameters change (a live slider).
    const bool procedural = [](DeformKind k) { return k == DeformKind::Twist || k == DeformKind::Bend || k == DeformKind::Breathe; }(settings.kind);
    if (m.animated && procedural && !m.deformFrame.animated) {
        auto frame = makeDeformFrame(m.scene.mesh, settings, m.scene.resolution, std::max(0, m.options.deformMarginVoxels));
        if (!frame) return frame.error();
        const GridSpec& g = frame->window;
        uint64_t words = uint64_t(g.dims.x) * g.dims.y * ((g.dims.z + 31) / 32);
        if (g.voxelCount() <= m.allocatedVoxels && words <= m.allocatedColumnWords) {
            m.scene.deform = settings;
            m.deformFrame = *frame;
            m.meshBounds = m.deformFrame.reach;
            m.spec = g;
            m.writeGridParams();
            m.writeDrawParams();
            m.graph.invalidateAll();
            m.deformDirty = true;
            m.cpuDirty = true;
            gridSpec_ = m.spec;
            return {};
        }
    }
    // Otherwise (a larger grid, or to or from None or a glTF animation: other buffers and
    // pipelines) re-create everything for it.
    DeformSettings previous = m.scene.deform;
    m.scene.deform = settings;
    s = recreate(m.options);
    if (!s) impl_->scene.deform = previous;
    return s;
}

const DeformSettings& Renderer::deform() const { return impl_->scene.deform; }

bool Renderer::animated() const { return impl_->animated; }

double Renderer::period() const { return impl_->animated ? deformPeriod(impl_->scene.deform, impl_->scene.mesh) : 0.0; }

Expected<std::vector<glm::vec3>> Renderer::readDeformedPositions() const {
    const Impl& m = *impl_;
    if (!m.animated) return m.scene.mesh.weldedPositions;
    if (m.options.cpuReference) return m.cpuDeformed.weldedPositions;
    std::vector<glm::vec4> packed(m.res.info.weldedVertexCount);
    Status s = gpu::downloadBuffer(m.ctx, m.res.buffer(Res::weldedPositions), packed.data(), packed.size() * 16);
    if (!s) return s.error();
    std::vector<glm::vec3> out(packed.size());
    for (size_t i = 0; i < out.size(); ++i) out[i] = glm::vec3(packed[i]);
    return out;
}

Expected<std::vector<glm::vec3>> Renderer::readDrawPositions() const {
    const Impl& m = *impl_;
    if (!m.animated) return m.scene.mesh.positions;
    // The deform pass writes it on the GPU path; deformOnCpuPath uploads it on the CPU path.
    std::vector<glm::vec3> out(m.scene.mesh.positions.size());
    Status s = gpu::downloadBuffer(m.ctx, m.res.buffer(Res::drawPositions), out.data(), out.size() * 12);
    if (!s) return s.error();
    return out;
}

Expected<std::vector<glm::vec3>> Renderer::readDeformedNormals() const {
    const Impl& m = *impl_;
    if (!m.animated) return m.scene.mesh.normals;
    if (m.options.cpuReference) return m.cpuDeformed.normals;
    std::vector<glm::vec3> out(m.scene.mesh.positions.size());
    Status s = gpu::downloadBuffer(m.ctx, m.res.buffer(Res::drawNormals), out.data(), out.size() * 12);
    if (!s) return s.error();
    return out;
}

} // namespace stepmap
