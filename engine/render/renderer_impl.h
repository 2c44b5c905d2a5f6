// Internal to engine/render: the state of one Renderer (its GPU objects, frame graph and the CPU
// reference path's grid), shared by the files that implement it:
//   renderer.cpp        the public Renderer: create, renderFrame, the reads and the live setters,
//                       and the per-frame host work (parameters, submits, continuations);
//   renderer_graph.cpp  the GPU buffers (sized from passes/frame_resources.h) and the frame graph:
//                       one line per pass, each declared by its unit in engine/passes;
//   renderer_cpu.cpp    the CPU reference path (RenderOptions::cpuReference): the stages in
//                       engine/reference, and the deformed frame they see.
// Include only from those files.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "core/error.h"
#include "gpu/graph_vulkan.h"
#include "graph/framegraph.h"
#include "passes/deform.h"
#include "passes/draw.h"
#include "passes/draw_levels.h"
#include "passes/fluence.h"
#include "passes/frame_resources.h"
#include "passes/light.h"
#include "passes/lit_mesh.h"
#include "passes/multi.h"
#include "passes/pass_graph.h"
#include "passes/propagate.h"
#include "passes/radiance.h"
#include "passes/readback.h"
#include "passes/shade.h"
#include "passes/softmin.h"
#include "passes/screen_space.h"
#include "passes/thickness.h"
#include "passes/voxelize.h"
#include "reference/reference.h"
#include "render/deform_frame.h"
#include "render/light_list.h"
#include "render/renderer.h"

namespace stepmap {

using passes::Res;

struct Renderer::Impl {
    gpu::Context& ctx;
    Scene scene;
    RenderOptions options;
    passes::FrameResources res;
    passes::VoxelizePass voxelize;
    passes::LightPass light;
    passes::PropagatePass propagate;
    passes::SoftminPass softmin;
    passes::MultiPass multi; // several step maps only
    passes::RadiancePass radiance;
    passes::FluencePass fluence; // the fluence method only
    passes::ShadePass shade;
    passes::ThicknessPass thickness; // the thickness and screen-space techniques
    passes::ScreenSpacePass screenSpace; // the screen-space technique's blur
    shader::ScreenSpaceParams screenSpaceKernel{}; // its taps for the material (writeGridParams); writeDrawParams adds the view
    passes::DrawPass draw;
    passes::DrawTargets targets;
    VkCommandBuffer cmd = VK_NULL_HANDLE;
    VkFence fence = VK_NULL_HANDLE;
    gpu::PassTimer timer;

    graph::FrameGraph graph;
    std::vector<gpu::GraphResource> graphResources;
    graph::PassId propagatePass, softminPass, fluencePass, drawPass;
    // What the next submit's passes record, chosen by prepareSubmit() before each submit (never
    // inside a record callback); the pass units read them when they record.
    passes::PropagateRounds propagateRounds;
    passes::SoftminSweeps softminSweeps;
    passes::FluenceSolve fluenceSolve;
    passes::FluenceView fluenceView;
    passes::MultiClusters multiClusters;
    passes::DrawFrame drawFrame;
    // Which solves the next submit continues (set by renderFrame's continuations when a solve needs
    // more, cleared after each submit); any other run of those passes starts afresh.
    struct {
        bool propagate = false, softmin = false, fluence = false;
    } continuing;
    // The soft-min sweeps recorded per submit, and since the last restart.
    uint32_t softminSweepsPerSubmit = 16;
    uint32_t softminSweepsRecorded = 0;
    // The fluence method: V-cycles recorded per submit (a little more than the last frames needed),
    // and since the last restart.
    uint32_t fluenceCyclesPerSubmit = 8;
    std::array<uint32_t, 8> recentFluenceCycles{};
    uint32_t recentFluenceCyclesNext = 0;
    uint32_t fluenceCyclesRecorded = 0;

    uint32_t roundsPerSubmit = 8;
    // The propagation rounds the last frames needed (0: no frame yet), for roundsPerSubmit.
    std::array<uint32_t, 8> recentRounds{};
    uint32_t recentRoundsNext = 0;
    uint32_t propagationRoundsRecorded = 0; // rounds recorded since the restart (the next one's index)
    reference::VoxelGrid cpuGrid; // the CPU path's grid (cpuReference)
    std::vector<uint32_t> cpuLightDepthMaps; // the CPU path's light depth maps (the thickness technique)
    bool cpuDirty = true;
    uint32_t cpuUnshaded = 0;
    // Deformation: only for a deforming scene (a static mesh has no deform pass or buffers).
    bool animated = false;
    DeformFrame deformFrame;
    passes::DeformPass deformPass;
    bool deformDirty = true;
    reference::DeformedMesh cpuDeformed; // the CPU path's last deformed frame
    bool radianceOnly = false; // debug view: the draw shows vertex radiance alone
    float displayGain = 1.0f;  // setDisplayLook: 2^EV and the STEPMAP_TONEMAP_* the draw applies
    int displayTonemap = STEPMAP_TONEMAP_NONE;
    uint64_t allocatedVoxels = 0, allocatedColumnWords = 0; // what the grid buffers were made for

    GridSpec spec;
    Bounds meshBounds;
    passes::DrawCulling culling;
    passes::DrawLights drawLights; // what the draw's shaders are specialised for, and lit per vertex or per pixel
    float medianEdge = 0.0f;       // passes::medianLongestEdge of the mesh, for the draw's lighting
    passes::LightTypes lightTypes; // what the light pass's accumulate shader is specialised for
    // Two triangles a thread in the light pass (RenderOptions::lightTrianglePairs), and the voxel
    // size that choice was made for.
    bool lightPairs();
    bool pairs = false;
    float pairsVoxelSize = -1.0f;
    // The triangles voxelize and light read (the mesh's, or a simplified copy: passes/lit_mesh.h),
    // for the voxel size the renderer was made with.
    passes::LitMesh lit;
    // The GPU's order of the lit mesh's triangles (passes::spatialTriangleOrder): weldedIndices holds
    // triangle triangleOrder[k] at position k.
    std::vector<uint32_t> triangleOrder;
    // The triangles the draw may rasterize (the mesh's own, and simplified levels when
    // RenderOptions::drawMesh asks), all in drawIndices, and the level writeDrawParams chose for
    // this view.
    passes::DrawLevels drawLevels;
    size_t drawLevel = 0;
    float drawErrorPixels = 0.0f; // that level's error on screen (FrameStats::drawErrorPixels)
    // The draw's area (passes::drawAreaOf): where the object can be this frame (from meshBounds,
    // writeDrawParams), and where the colour image may hold anything but the background (the
    // object's area of the last frame drawn; the whole image before the first). The draw clears
    // and rasterizes from the image's corner to the far corner of the two (passes::chooseDrawArea).
    // `drawWholeImage` once a deformed frame left meshBounds.
    VkRect2D drawObjectArea{};
    VkRect2D drawDirtyArea{};
    bool drawWholeImage = false;
    uint64_t drawPixels = 0; // the last draw's area, FrameStats::drawPixels
    uint64_t bufferBytes = 0; // createBuffers' total, for the stats

    explicit Impl(gpu::Context& c) : ctx(c) {}
    ~Impl(); // waits for the device, then destroys every GPU object

    const GridSpec& gridSpecOf() const { return spec; }
    // Cost per object-space unit: the coefficients are per world unit and the object is scaled.
    Material objectMaterial() const;
    // The scene's lights for this frame (checked in create: at least one, at most STEPMAP_MAX_LIGHTS).
    LightFrame lightFrame() const;
    // The host copies of GridParams and the light list (and the several maps' lights), into their buffers.
    void writeGridParams();
    // DrawParams into its buffer; chooses the draw's light specialisation, per-vertex or per-pixel
    // lighting and face culling.
    void writeDrawParams();
    // Where the voxels of this frame look up the density field: back in the rest pose for a
    // deforming mesh (density_warp.h), as they are for a static one.
    shader::DensityWarp densityWarp() const;
    // Host work before a frame of a deforming scene: this frame's parameters and pose.
    void prepareDeform();
    // After a frame: the grid origin the GPU chose (for readGrid, the host copy of GridParams and
    // the stats). False if the deformed mesh did not fit the grid's capacity. `leftDrawBounds`:
    // whether the deformed vertices went past meshBounds, which the draw's area came from.
    bool collectDeform(bool& leftDrawBounds);
    bool voxelTechnique() const { return scene.technique.voxel(); }
    // The thickness technique's parameters for this frame (reference::thicknessParams).
    shader::ThicknessParams thicknessParams() const;
    // Records the frame graph's passes that need to run, submits and waits; adds to `stats`.
    Status submitOnce(FrameStats& stats);
    // The frame's submits on the GPU path, continuations included; the propagation rounds that ran.
    Expected<uint32_t> submitUntilDone(FrameStats& stats);
    // Before a submit: what each iterative pass records (a restart or a continuation, how many
    // rounds, sweeps or cycles), the cluster frame, the eye, the draw's area.
    void prepareSubmit();
    // After a submit: the rounds, sweeps and cycles now recorded and the area drawn, from the
    // passes that ran; the continuations are done.
    void noteWhatRan();
    // After a submit: if the soft-min pass ran and its recorded sweeps were not enough, force it
    // to run again (continuing, with twice the sweeps) and return true: the caller submits again.
    Expected<bool> continueSoftmin();
    // After a submit: if the fluence solve ran and neither converged nor reached its cap, force it
    // to run again (continuing, with more cycles) and return true: the caller submits again.
    // Fills the frame's fluence figures in `stats` either way.
    Expected<bool> continueFluence(FrameStats& stats);

    // The compute passes' pipelines (the GPU path), the deform pass's too for a deforming scene.
    Status createComputePasses();

    // --- renderer_graph.cpp ---
    // What the buffers' sizes depend on, for spec, the mesh and the options.
    passes::BufferSizes bufferSizes() const;
    // Every buffer of the resource table (passes/frame_resources.h) sized for spec, the mesh data uploaded.
    Status createBuffers();
    // Registers every resource, adds every pass (the GPU passes only without cpuReference) and
    // compiles the graph.
    Status buildGraph();
    bool nearSurfaceShade() const; // the fluence method with a term that depends on the camera: shade_fluence.comp

    // --- renderer_cpu.cpp ---
    // The CPU path's deformed frame: positions for the stages, the grid around them, and the draw
    // buffers. False if the deformed mesh did not fit the grid's capacity.
    Expected<bool> deformOnCpuPath();
    // The CPU reference stages for this frame; uploads their vertex radiance for the draw.
    Status runCpuStages(FrameStats& stats);
    // The baseline techniques' stages on the CPU path (reference/thickness.h); uploads the radiance the draw reads.
    Status runCpuBaseline(FrameStats& stats);
};

} // namespace stepmap
