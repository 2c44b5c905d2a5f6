#include "passes/fluence.h"

#include <algorithm>
#include <array>
#include <cstddef>
#include <vector>

#include "reference/fluence.h"

namespace stepmap::passes {

namespace {

uint32_t groupsFor(uint64_t threads) { return uint32_t((threads + STEPMAP_WG_LINEAR - 1) / STEPMAP_WG_LINEAR); }

} // namespace

Expected<FluencePass> createFluencePass(const gpu::Context& ctx, uint32_t channels, bool heterogeneous) {
    const auto SB = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, UB = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER,
               TB = VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER;
    const std::vector<VkDescriptorType> bindings{UB, UB, SB, SB, SB, SB, SB, SB, SB, SB, SB, TB, TB, UB, TB, SB, TB, TB, TB, TB, SB};
    // shade_fluence.comp's own: welded positions, vertex radiance, draw normals, normal refs, counters, radiance texels.
    std::vector<VkDescriptorType> shadeBindings = bindings;
    shadeBindings.insert(shadeBindings.end(), {SB, SB, SB, SB, SB, TB});
    FluencePass pass;
    struct Entry {
        gpu::ComputePipeline* pipeline;
        const char* shader;
        uint32_t workgroup;
        bool flag; // fluence_exitance's SURFACE_ONLY
    };
    const Entry entries[] = {
        {&pass.shadow, "fluence_source.comp", STEPMAP_WG_LINEAR, true},
        {&pass.depth, "fluence_source.comp", STEPMAP_WG_LINEAR, true},
        {&pass.source, "fluence_source.comp", STEPMAP_WG_LINEAR, false},
        {&pass.operatorRows, "fluence_operator.comp", STEPMAP_WG_LINEAR, true},
        {&pass.coarsen, "fluence_coarsen.comp", STEPMAP_WG_LINEAR, true},
        {&pass.smooth, "fluence_smooth.comp", STEPMAP_WG_LINEAR, true},
        {&pass.restrictResidual, "fluence_restrict.comp", STEPMAP_WG_LINEAR, true},
        {&pass.prolong, "fluence_prolong.comp", STEPMAP_WG_LINEAR, true},
        {&pass.norm, "fluence_norm.comp", STEPMAP_WG_LINEAR, true},
        {&pass.check, "fluence_check.comp", STEPMAP_FLUENCE_WG_CHECK, true},
        {&pass.exitance, "fluence_exitance.comp", STEPMAP_WG_LINEAR, true},
        {&pass.exitanceWhole, "fluence_exitance.comp", STEPMAP_WG_LINEAR, false},
        {&pass.shade, "shade_fluence.comp", STEPMAP_WG_LINEAR, true},
    };
    for (const Entry& e : entries) {
        std::vector<uint32_t> constants{/* CHANNELS = */ channels, /* HETEROGENEOUS = */ heterogeneous};
        if (e.pipeline == &pass.exitance || e.pipeline == &pass.exitanceWhole) constants.push_back(/* SURFACE_ONLY = */ e.flag);
        // fluence_source.comp's MODE: 0 the source, 1 the surface voxels' marches, 2 the light-depth volume.
        if (e.pipeline == &pass.source) constants.push_back(0);
        if (e.pipeline == &pass.shadow) constants.push_back(1);
        if (e.pipeline == &pass.depth) constants.push_back(2);
        auto p = gpu::createComputePipeline(ctx, {e.shader, e.pipeline == &pass.shade ? shadeBindings : bindings, sizeof(shader::FluencePush),
                                                  {e.workgroup, 1, 1}, constants});
        if (!p) {
            destroyFluencePass(ctx, pass);
            return p.error();
        }
        *e.pipeline = *p;
    }
    return pass;
}

void destroyFluencePass(const gpu::Context& ctx, FluencePass& p) {
    for (gpu::ComputePipeline* q : {&p.shadow, &p.depth, &p.source, &p.operatorRows, &p.coarsen, &p.smooth, &p.restrictResidual, &p.prolong,
                                    &p.norm, &p.check, &p.exitance, &p.exitanceWhole, &p.shade})
        gpu::destroyComputePipeline(ctx, *q);
}

FluenceLevels fluenceLevels(glm::ivec3 gridDims) {
    FluenceLevels L;
    glm::ivec3 d = gridDims;
    for (;;) {
        L.dims[L.count] = d;
        L.first[L.count] = L.totalCells;
        L.totalCells += uint64_t(d.x) * uint64_t(d.y) * uint64_t(d.z);
        ++L.count;
        if (std::max({d.x, d.y, d.z}) <= STEPMAP_FLUENCE_COARSEST_CELLS || L.count == STEPMAP_FLUENCE_MAX_LEVELS) break;
        d = (d + 1) / 2;
    }
    return L;
}

shader::FluenceParams fluenceParams(const Material& objectMaterial, const PropagationSettings& settings, glm::ivec3 gridDims,
                                    uint32_t channels) {
    const reference::FluenceMedium m = reference::fluenceMedium(objectMaterial);
    shader::FluenceParams p{};
    p.reducedExtinction = glm::vec4(m.reducedExtinction, m.robinA);
    p.absorption = glm::vec4(m.absorption, m.transmittance);
    p.extinction = glm::vec4(m.extinction, settings.tolerance);
    const FluenceLevels L = fluenceLevels(gridDims);
    const uint64_t voxels = uint64_t(gridDims.x) * gridDims.y * gridDims.z;
    p.levels = glm::ivec4(int(L.count), settings.maxCycles, int(groupsFor(voxels * channels)), 0);
    p.terms = glm::ivec4(settings.unscattered ? 1 : 0, settings.singleScattering ? 1 : 0, settings.directionalExit ? 1 : 0, 0);
    p.phase = glm::vec4(m.phaseG, 0.0f, 0.0f, 0.0f);
    for (uint32_t l = 0; l < L.count; ++l) {
        p.levelDims[l] = glm::ivec4(L.dims[l], L.dims[l].x * L.dims[l].y * L.dims[l].z);
        p.levelFirst[l] = glm::uvec4(uint32_t(L.first[l]), 0, 0, 0);
    }
    return p;
}

uint64_t fluenceSourceBytes(uint64_t voxels, uint32_t channels) { return voxels * channels * 8; }
uint64_t fluenceCellBytes(glm::ivec3 gridDims, uint32_t channels, uint32_t bytesPerCell) {
    return fluenceLevels(gridDims).totalCells * channels * bytesPerCell;
}
uint64_t fluenceShadowBytes(uint64_t voxels) { return voxels * STEPMAP_MAX_LIGHTS * 4 * 2; }
uint64_t fluenceLightDepthBytes(uint64_t voxels) { return voxels * STEPMAP_MAX_LIGHTS * 4; }

std::vector<uint32_t> weldedNormalRefs(const std::vector<uint32_t>& weldIndex, size_t weldedCount) {
    std::vector<uint32_t> refs(weldedCount + 1 + weldIndex.size(), 0);
    for (uint32_t w : weldIndex)
        if (w < weldedCount) ++refs[w + 1];
    for (size_t w = 0; w < weldedCount; ++w) refs[w + 1] += refs[w];
    std::vector<uint32_t> next(refs.begin(), refs.begin() + std::ptrdiff_t(weldedCount));
    for (size_t r = 0; r < weldIndex.size(); ++r)
        if (weldIndex[r] < weldedCount) refs[weldedCount + 1 + next[weldIndex[r]]++] = uint32_t(r);
    return refs;
}
uint64_t fluencePartialsBytes(uint64_t voxels, uint32_t channels) { return uint64_t(groupsFor(voxels * channels)) * 8; }

namespace {

// The 21 buffers every fluence step binds, in fluence_common.glsl's order. `Resources`: a
// RecordContext (a pass's record code) or the FrameResources (readGrid, outside the graph).
template <class Resources> std::array<gpu::BufferBinding, 21> solveBindings(Resources& r) {
    return {&r.buffer(Res::gridParams), &r.buffer(Res::fluenceParams), &r.buffer(Res::voxelFlags),
            &r.buffer(Res::stepCost), &r.buffer(Res::fluenceSource), &r.buffer(Res::fluenceMatrix),
            &r.buffer(Res::fluencePhi), &r.buffer(Res::fluenceRhs), &r.buffer(Res::fluenceControl),
            &r.buffer(Res::fluencePartials), &r.buffer(Res::voxelRadiance), r.texels(Res::weldedPositions),
            r.texels(Res::weldedIndices), &r.buffer(Res::lightList), r.texels(Res::surfaceBits),
            &r.buffer(Res::fluenceShadow), r.texels(Res::voxelFlags), r.texels(Res::fluenceMatrix),
            r.texels(Res::fluencePhi), r.texels(Res::fluenceRhs), &r.buffer(Res::fluenceLightDepth)};
}

template <class Resources>
void bind(const gpu::Context& ctx, VkCommandBuffer cmd, const gpu::ComputePipeline& pipeline, Resources& r, uint32_t level = 0,
          uint32_t colour = 0, uint32_t afterCycle = 0) {
    const shader::FluencePush push{{level, colour, afterCycle, 0}, glm::vec4(0.0f)};
    const auto bindings = solveBindings(r);
    gpu::bindCompute(ctx, cmd, pipeline, bindings, &push);
}

// The solve's own buffers, which every step binds: each step declares how it uses each of them.
constexpr Res kSolveBuffers[] = {Res::fluenceSource, Res::fluenceMatrix,  Res::fluencePhi,    Res::fluenceRhs,
                                 Res::fluenceControl, Res::fluencePartials, Res::voxelRadiance, Res::fluenceShadow,
                                 Res::fluenceLightDepth};

// A step of the solve: it writes `written` (StorageReadWrite), reads its indirect dispatch's
// arguments from fluenceControl when `indirect`, and binds the rest of the solve's buffers as reads.
// `written` is what the step's shader can write in any of its variants, as the validation layer's
// synchronization checks see a pipeline (fluence_source.comp's modes share their code).
graph::StepId solveStep(PassDeclaration& pass, const char* name, std::initializer_list<Res> written, bool indirect) {
    StepDeclaration step = pass.step(name);
    for (Res r : kSolveBuffers) {
        const bool writes = std::find(written.begin(), written.end(), r) != written.end();
        if (writes) step.write(r, Usage::StorageReadWrite);
        else step.read(r, Usage::StorageRead);
    }
    if (indirect) step.read(Res::fluenceControl, Usage::IndirectRead);
    return step;
}

void dispatchSlot(RecordContext& r, int slot) {
    vkCmdDispatchIndirect(r.cmd(), r.buffer(Res::fluenceControl).buffer,
                          offsetof(shader::FluenceControl, args) + sizeof(glm::uvec4) * size_t(slot));
}

// The indirect dispatches of every step of the solve, for the grid's levels.
shader::FluenceControl initialControl(const FrameInfo& f) {
    shader::FluenceControl c{};
    const shader::FluenceParams& p = f.fluenceHost;
    const uint64_t ch = f.channels;
    for (int l = 0; l < p.levels.x; ++l) {
        const glm::ivec4 d = p.levelDims[l];
        c.args[STEPMAP_FLUENCE_SLOT_SMOOTH(l)] = glm::uvec4(groupsFor(uint64_t((d.x + 1) / 2) * d.y * d.z * ch), 1, 1, 0);
        if (l + 1 < p.levels.x) {
            c.args[STEPMAP_FLUENCE_SLOT_RESTRICT(l)] = glm::uvec4(groupsFor(uint64_t(p.levelDims[l + 1].w) * ch), 1, 1, 0);
            c.args[STEPMAP_FLUENCE_SLOT_PROLONG(l)] = glm::uvec4(groupsFor(uint64_t(d.w) * ch), 1, 1, 0);
        }
    }
    c.args[STEPMAP_FLUENCE_SLOT_NORM] = glm::uvec4(uint32_t(p.levels.z), 1, 1, 0);
    c.args[STEPMAP_FLUENCE_SLOT_CHECK] = glm::uvec4(1, 1, 1, 0);
    return c;
}

void smoothSweep(RecordContext& r, const FluencePass& p, uint32_t level, bool redFirst) {
    for (uint32_t k = 0; k < 2; ++k) {
        r.step(p.steps.smooth);
        bind(r.ctx(), r.cmd(), p.smooth, r, level, redFirst ? k : 1 - k);
        dispatchSlot(r, STEPMAP_FLUENCE_SLOT_SMOOTH(int(level)));
    }
}

void convergenceTest(RecordContext& r, const FluencePass& p, bool afterCycle) {
    r.step(p.steps.norm);
    bind(r.ctx(), r.cmd(), p.norm, r);
    dispatchSlot(r, STEPMAP_FLUENCE_SLOT_NORM);
    r.step(p.steps.check);
    bind(r.ctx(), r.cmd(), p.check, r, 0, 0, afterCycle ? 1 : 0);
    dispatchSlot(r, STEPMAP_FLUENCE_SLOT_CHECK);
}

// One V(1,1) cycle: a sweep down each level, the residual restricted to the next; several sweeps on
// the coarsest; back up, each level corrected from the coarser one and swept again.
void vCycle(RecordContext& r, const FluencePass& p) {
    const uint32_t levels = uint32_t(r.info().fluenceHost.levels.x);
    for (uint32_t l = 0; l + 1 < levels; ++l) {
        smoothSweep(r, p, l, true);
        r.step(p.steps.restrictResidual);
        bind(r.ctx(), r.cmd(), p.restrictResidual, r, l);
        dispatchSlot(r, STEPMAP_FLUENCE_SLOT_RESTRICT(int(l)));
    }
    for (uint32_t s = 0; s < STEPMAP_FLUENCE_COARSEST_SWEEPS; ++s) smoothSweep(r, p, levels - 1, true);
    for (uint32_t l = levels - 1; l-- > 0;) {
        r.step(p.steps.prolong);
        bind(r.ctx(), r.cmd(), p.prolong, r, l);
        dispatchSlot(r, STEPMAP_FLUENCE_SLOT_PROLONG(int(l)));
        smoothSweep(r, p, l, false);
    }
}

// The source (the light's power in the solid voxels), the finest level's system and the coarser
// levels' operators, then a first convergence test.
void recordSystem(RecordContext& r, const FluencePass& p, const FluenceSolve& solve) {
    const FrameInfo& f = r.info();
    VkCommandBuffer cmd = r.cmd();
    const uint64_t voxels = f.voxelCount();
    r.step(p.steps.clear);
    vkCmdFillBuffer(cmd, r.buffer(Res::fluenceSource).buffer, 0, VK_WHOLE_SIZE, 0);
    if (solve.clearFluence) vkCmdFillBuffer(cmd, r.buffer(Res::fluencePhi).buffer, 0, VK_WHOLE_SIZE, 0);
    const shader::FluenceControl init = initialControl(f);
    vkCmdUpdateBuffer(cmd, r.buffer(Res::fluenceControl).buffer, 0, sizeof init, &init);
    r.step(p.steps.shadow);
    bind(r.ctx(), cmd, p.shadow, r);
    gpu::dispatchThreads(cmd, p.shadow, {uint32_t(f.grid.dims.x * f.grid.dims.y) * uint32_t(solve.lightCount), 1, 1});
    if (f.fluenceHost.terms.y != 0) { // the light-depth volume, for shade's single scattering
        bind(r.ctx(), cmd, p.depth, r);
        gpu::dispatchThreads(cmd, p.depth, {uint32_t(voxels) * uint32_t(solve.lightCount), 1, 1});
    }
    r.step(p.steps.source);
    bind(r.ctx(), cmd, p.source, r);
    gpu::dispatchThreads(cmd, p.source, {f.triangleCount, 1, 1});
    r.step(p.steps.operatorRows);
    bind(r.ctx(), cmd, p.operatorRows, r);
    gpu::dispatchThreads(cmd, p.operatorRows, {uint32_t(voxels * f.channels), 1, 1});
    for (int l = 0; l + 1 < f.fluenceHost.levels.x; ++l) {
        r.step(p.steps.coarsen);
        bind(r.ctx(), cmd, p.coarsen, r, uint32_t(l));
        gpu::dispatchThreads(cmd, p.coarsen, {uint32_t(f.fluenceHost.levelDims[l + 1].w) * f.channels, 1, 1});
    }
    convergenceTest(r, p, false);
}

void recordFluence(RecordContext& r, const FluencePass& p, const FluenceSolve& solve) {
    const FrameInfo& f = r.info();
    if (solve.restart) recordSystem(r, p, solve);
    for (uint32_t k = 0; k < solve.cycles; ++k) {
        vCycle(r, p);
        convergenceTest(r, p, true);
    }
    r.step(p.steps.clearRadiance);
    vkCmdFillBuffer(r.cmd(), r.buffer(Res::voxelRadiance).buffer, 0, VK_WHOLE_SIZE, STEPMAP_RADIANCE_NOT_SURFACE);
    r.step(p.steps.exitance);
    bind(r.ctx(), r.cmd(), p.exitance, r);
    gpu::dispatchThreads(r.cmd(), p.exitance, {uint32_t(f.grid.dims.x * f.grid.dims.y) * f.channels, 1, 1});
}

void declareSolveSteps(PassDeclaration& pass, FluencePass& p) {
    p.steps.clear = pass.step("clear").write({Res::fluenceSource, Res::fluencePhi, Res::fluenceControl}, Usage::TransferDst);
    // fluence_source.comp: the surface voxels' marches and the light-depth volume, then the source
    // (which counts the samples it lost in the control block).
    const std::initializer_list<Res> sourceShader = {Res::fluenceSource, Res::fluenceShadow, Res::fluenceLightDepth,
                                                     Res::fluenceControl};
    p.steps.shadow = solveStep(pass, "shadow", sourceShader, false);
    p.steps.source = solveStep(pass, "source", sourceShader, false);
    p.steps.operatorRows = solveStep(pass, "operator", {Res::fluenceMatrix, Res::fluenceRhs}, false);
    p.steps.coarsen = solveStep(pass, "coarsen", {Res::fluenceMatrix}, false);
    p.steps.norm = solveStep(pass, "norm", {Res::fluencePartials}, true);
    p.steps.check = solveStep(pass, "check", {Res::fluenceControl}, true);
    p.steps.smooth = solveStep(pass, "smooth", {Res::fluencePhi}, true);
    p.steps.restrictResidual = solveStep(pass, "restrict", {Res::fluencePhi, Res::fluenceRhs}, true);
    p.steps.prolong = solveStep(pass, "prolong", {Res::fluencePhi}, true);
    p.steps.clearRadiance = pass.step("clearRadiance").write(Res::voxelRadiance, Usage::TransferDst);
    p.steps.exitance = solveStep(pass, "exitance", {Res::voxelRadiance}, false);
}

void recordFluenceShade(RecordContext& r, const FluencePass& p, const ShadePass& shade, const FluenceView& view) {
    r.step(p.steps.shadeClear);
    vkCmdFillBuffer(r.cmd(), r.buffer(Res::shadeCounters).buffer, 0, VK_WHOLE_SIZE, 0);
    r.step(p.steps.shade);
    const shader::FluencePush push{{0, 0, 0, 0}, glm::vec4(view.eye, 1.0f)};
    // The solve's buffers, then shade_fluence.comp's own (bindings 21-26).
    std::vector<gpu::BufferBinding> bindings;
    for (const gpu::BufferBinding& b : solveBindings(r)) bindings.push_back(b);
    for (gpu::BufferBinding b : {gpu::BufferBinding(&r.buffer(Res::weldedPositions)), gpu::BufferBinding(&r.buffer(Res::vertexRadiance)),
                                 gpu::BufferBinding(&r.buffer(Res::drawNormals)), gpu::BufferBinding(&r.buffer(Res::weldedNormalRefs)),
                                 gpu::BufferBinding(&r.buffer(Res::shadeCounters)), gpu::BufferBinding(r.texels(Res::voxelRadiance))})
        bindings.push_back(b);
    gpu::bindCompute(r.ctx(), r.cmd(), p.shade, bindings, &push);
    gpu::dispatchThreads(r.cmd(), p.shade, {r.info().weldedVertexCount, 1, 1});
    recordShadeToDraw(r, shade, p.steps.shadeToDraw);
}

} // namespace

graph::PassId addFluencePass(PassGraph& graph, FluencePass& p, const FluenceSolve& solve) {
    PassDeclaration pass = graph.addPass("fluence", [&p, &solve](RecordContext& r) { recordFluence(r, p, solve); });
    pass.read({Res::geometry, Res::light, Res::medium}, Usage::ParameterRead)
        .read({Res::gridParams, Res::fluenceParams, Res::lightList}, Usage::UniformRead)
        .read({Res::weldedPositions, Res::weldedIndices, Res::voxelFlags, Res::surfaceBits, Res::stepCost},
              Usage::StorageRead)
        .write({Res::fluenceSource, Res::fluenceMatrix, Res::fluencePhi, Res::fluenceRhs, Res::fluenceControl,
                Res::fluencePartials, Res::fluenceShadow},
               Usage::StorageReadWrite)
        .write({Res::fluenceLightDepth, Res::voxelRadiance}, Usage::StorageWrite);
    declareSolveSteps(pass, p);
    return pass;
}

graph::PassId addFluenceShadePass(PassGraph& graph, FluencePass& p, ShadePass& shade, const FluenceView& view) {
    PassDeclaration pass =
        graph.addPass("shade", [&p, &shade, &view](RecordContext& r) { recordFluenceShade(r, p, shade, view); });
    // It reads the camera (the way to the eye), the draw's normals and the light-depth volume
    // besides what shade reads, and binds the rest of the solve's buffers.
    pass.read({Res::geometry, Res::view, Res::light, Res::medium}, Usage::ParameterRead)
        .read({Res::gridParams, Res::fluenceParams, Res::lightList}, Usage::UniformRead)
        .read({Res::weldedPositions, Res::weldedIndices, Res::drawNormals, Res::weldedNormalRefs, Res::voxelFlags,
               Res::surfaceBits, Res::stepCost, Res::voxelRadiance},
              Usage::StorageRead)
        .write({Res::vertexRadiance, Res::shadeCounters}, Usage::StorageWrite);
    for (Res r : kSolveBuffers) pass.read(r, Usage::StorageRead);
    p.steps.shadeClear = pass.step("clear").write(Res::shadeCounters, Usage::TransferDst);
    p.steps.shade = pass.step("shade")
                        .write(Res::vertexRadiance, Usage::StorageWrite)
                        .write(Res::shadeCounters, Usage::StorageReadWrite);
    p.steps.shadeToDraw = declareShadeToDraw(graph, pass);
    return pass;
}

void recordFluenceExitanceWholeGrid(const gpu::Context& ctx, VkCommandBuffer cmd, const FluencePass& p,
                                    const FrameResources& r) {
    bind(ctx, cmd, p.exitanceWhole, r);
    gpu::dispatchThreads(cmd, p.exitanceWhole, {r.info.voxelCount() * r.info.channels, 1, 1});
}

} // namespace stepmap::passes
