// The renderer: wires the passes of the scene's technique into the frame graph for one scene and runs frames.
// Headless first: a frame ends in an offscreen colour image that can be read back; the app draws
// the same image into its window.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "core/error.h"
#include "core/grid.h"
#include "gpu/context.h"
#include "reference/reference.h"
#include "render/image_look.h"
#include "scene/scene.h"

namespace stepmap {

struct RenderOptions {
    // Run voxelize, light, propagate, radiance and shade with the CPU reference (engine/reference)
    // instead of the GPU passes; the draw pass stays on the GPU.
    bool cpuReference = false;
    int msaaSamples = 1; // 1, 2, 4 or 8
    // Deforming scenes: voxels of margin around the largest bounds the deformation was seen to
    // reach when the grid was sized (the renderer grows it by itself if a pose still leaves it).
    int deformMarginVoxels = 1;
    // Propagation: forward + backward sweep pairs a brick may take per visit before it goes back on
    // the work list instead (0: the default, 4). The result does not depend on it; the tests use 1
    // to exercise the re-queueing.
    int propagationSweepPairs = 0;
    // RGB materials: propagate the three colour channels as one vec3 step map per brick visit
    // (propagate_bricks_rgb.comp) instead of one work item per channel plane. Same result either
    // way; off by default: on lavapipe it was not faster (docs/benchmarks.md) and its
    // pipeline takes about twice as long to compile.
    bool propagateRgbTogether = false;
    // Draw with the fragment shader's general loop over any lights instead of one compiled for the
    // scene's lights (passes/draw.h DrawLights). Slower on lavapipe; the tests compare the two.
    bool generalDrawShader = false;
    // Clear and draw the whole image every frame instead of only the part the object can cover
    // (passes::chooseDrawArea). The same image either way; the tests compare the two.
    bool drawWholeImage = false;
    // The light pass: -1 chooses by the size of the triangles against a voxel
    // (passes::useTrianglePairs), 0 takes one triangle a thread, 1 two. Same result either way;
    // the tests run both.
    int lightTrianglePairs = -1;
    // The draw's lighting: 0 (the default) lights every pixel, 1 every vertex, -1 chooses frame by
    // frame (passes::useVertexLighting: per vertex on a CPU device when the mesh's triangles are at
    // most a few pixels on screen, else per pixel). The subsurface radiance is per vertex either
    // way; lit per vertex, the highlights are interpolated too. That is faster on lavapipe (about
    // half the rasterizer's work for the scanned meshes at 800x600) and, for a finely divided
    // mesh, within the golden images' tolerance of per-pixel lighting; a coarser mesh gets softer
    // highlights and back-lit rims.
    int vertexLighting = 0;
    // The triangles the voxel grid is built and lit from (passes/lit_mesh.h): 0 (the default) the
    // mesh's own; 1 a simplified copy within a fifth of a voxel of the mesh's surface, with
    // triangles of about half a voxel's face; -1 the simplified copy when it has at most half the
    // triangles (a mesh much finer than the grid), else the mesh's own. The draw and the
    // per-vertex shading always take the whole mesh. The simplified copy makes voxelize and light
    // several times faster for the scanned meshes at N <= 64 but changes the image: eq. (2) weighs
    // every triangle touching a voxel by its whole area, so larger triangles average the light's
    // facing over more of the surface (the scanned bunny at N = 32 comes out about 5 % darker;
    // docs/benchmarks.md). Off by default for that reason.
    int litMesh = 0;
    // The triangles the draw rasterizes (passes/draw_levels.h): 0 (the default) the mesh's own; 1
    // a chain of simplified copies, drawing frame by frame the coarsest whose measured distance
    // from the mesh's surface appears at most a pixel on screen where the object is nearest (the
    // whole mesh when the camera comes close enough); -1 that chain on a CPU device (lavapipe),
    // the mesh's own elsewhere. Deform and shade still move and shade every vertex. Making the
    // chain takes a few hundred milliseconds for the scanned meshes, once per renderer. The image
    // differs along the silhouette and in the highlights by a few levels (docs/benchmarks.md).
    int drawMesh = 0;
    // GPU timestamps before and after every pass, for FrameStats::passes' gpuMs. They are not
    // free: lavapipe waits for all the work before each one. Timed frames of the deforming bunny
    // took 0.6 ms (N = 32) and 3.2 ms (N = 64) longer than the untimed frames run in turn with
    // them (docs/benchmarks.md), so the bench and the viewer time only the frames
    // whose pass times they use (Renderer::setPassTiming).
    bool timePasses = true;
    // The screen-space technique: false leaves out its blur pass, so the image read back is the
    // draw's input to it (linear colour, the eye distance in alpha, 0 on the background). The tests
    // compare the blur with its CPU reference on that image.
    bool screenSpaceBlur = true;
};

struct PassTiming {
    std::string name;
    double gpuMs = 0.0; // 0 when the pass did not run this frame
    bool ran = false;
};

struct FrameStats {
    std::vector<PassTiming> passes; // in execution order
    double cpuReferenceMs = 0.0;    // time of the CPU path's stages (cpuReference only)
    GridSpec grid;
    uint32_t triangles = 0;
    uint32_t litTriangles = 0;      // the triangles voxelize and light read (RenderOptions::litMesh)
    float litMeshError = 0.0f;      // a simplified lit mesh's distance from the mesh's surface, as meshoptimizer estimates it (object units)
    uint32_t drawTriangles = 0;     // the triangles the draw rasterized this frame (RenderOptions::drawMesh)
    // Their measured distance from the mesh's surface (passes/draw_levels.h) in pixels where the
    // object is nearest the camera; 0 for the mesh itself.
    float drawErrorPixels = 0.0f;
    // The pixels the draw cleared and rasterized this frame (passes::chooseDrawArea: from the
    // image's top-left corner to the far corner of the rectangle the object can cover, joined with
    // last frame's), 0 when the draw did not run.
    uint64_t drawPixels = 0;
    uint32_t weldedVertices = 0;
    uint32_t degenerateTriangles = 0;
    uint32_t boundaryEdges = 0;
    uint32_t solidVoxels = 0;
    uint32_t surfaceVoxels = 0;
    uint32_t sourceVoxels = 0;
    uint32_t unshadedVertices = 0;
    uint32_t propagationRounds = 0;      // propagation rounds that had bricks to visit (all channels at once)
    uint32_t propagationBrickVisits = 0; // (channel, brick) visits over those rounds
    uint32_t submits = 0;           // command buffers this frame needed (more when propagation continued)
    // The fluence method: V-cycles run this frame (0 when the solve did not run), the relative
    // residual |b - A phi| / |b| they reached and the one the warm start began from, whether the
    // hard cap stopped them before the tolerance, and the light samples no solid voxel could take.
    uint32_t fluenceCycles = 0;
    float fluenceResidual = 0.0f;
    float fluenceStartResidual = 0.0f;
    bool fluenceCapped = false;
    uint32_t fluenceLostSamples = 0;
    double time = 0.0;              // the deformation time this frame shows
    bool gridGrew = false;          // the deformed mesh outgrew the grid's capacity, which was re-created
    bool vertexLighting = false;    // the draw lit the vertices, not the pixels (RenderOptions::vertexLighting)
    bool passesTimed = false;       // passes' gpuMs were measured (RenderOptions::timePasses, a device with timestamps)
    // GPU memory: every buffer of the grid and the mesh (not the deform pass's own, nor images),
    // and within it the density field's samples and the per-voxel step costs, both 0 for a
    // homogeneous medium (16-byte placeholders stand in for them, counted in bufferBytes).
    uint64_t bufferBytes = 0;
    uint64_t densityBytes = 0;
    uint64_t stepCostBytes = 0;
};

class Renderer {
  public:
    // Checks the scene against the device (grid size, memory) and creates every GPU object.
    static Expected<std::unique_ptr<Renderer>> create(gpu::Context& ctx, const Scene& scene, const RenderOptions& options);
    ~Renderer();
    Renderer(const Renderer&) = delete;
    Renderer& operator=(const Renderer&) = delete;

    // Run one frame: every pass whose inputs changed, then the draw and the readback.
    Status renderFrame();

    // The last frame's image: linear RGBA floats, width * height * 4, top row first.
    Status readImage(std::vector<float>& rgba) const;
    // The same image as it came off the GPU: RGBA half floats (passes::kColourFormat), width *
    // height * 4 of them, top row first, copied into `rgbaHalf` (which must hold that many). The
    // viewer hands a second device's frames to the window's device this way.
    Status readImageHalf(uint16_t* rgbaHalf, size_t count) const;
    // Every grid field of the last frame (from the GPU buffers, or the CPU path's grid). The GPU
    // path's radiance comes from the radiance shader run over the whole grid for this call: a
    // frame computes it at the surface voxels only (see readFrameRadiance).
    Expected<reference::VoxelGrid> readGrid() const;
    // The voxel radiance as the last frame left it for shade, `channels` blocks of voxelCount()
    // floats: I at the surface voxels, -0.0 (STEPMAP_RADIANCE_NOT_SURFACE) at every other voxel.
    // Read it before readGrid(), which overwrites the buffer with every voxel's value. Not for the
    // CPU path (an error there).
    Expected<std::vector<float>> readFrameRadiance() const;
    // The thickness technique: the last frame's light depth maps, mapSize^2 texels per light, light
    // after light, each the bits of the nearest face's depth or STEPMAP_THICKNESS_EMPTY
    // (reference::thicknessMaps). An error for the other techniques.
    Expected<std::vector<uint32_t>> readLightDepthMaps() const;
    // Per welded vertex radiance of the last frame, `channels` floats each (1 grey, 3 RGB).
    Expected<std::vector<float>> readVertexRadiance() const;

    // The last frame's colour image (linear, passes::kColourFormat, imageSize()). Once renderFrame
    // returns it is idle in VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL: the viewer blits it into its
    // swapchain image with a transfer read on the same queue, leaving the layout as it is.
    VkImage colourImage() const;

    const FrameStats& stats() const { return stats_; }
    const GridSpec& grid() const { return gridSpec_; }
    glm::ivec2 imageSize() const { return imageSize_; }
    int channels() const;

    // Live changes; each marks only the passes that depend on it to run again.
    // The first light (the others stay); setLights replaces them all (1 to STEPMAP_MAX_LIGHTS,
    // else an error). Both rerun the light pass and everything after it.
    void setLight(const Light& light);
    Status setLights(const std::vector<Light>& lights);
    void setCamera(const Camera& camera);
    void setTransform(const Transform& transform);
    // Whether the next frames time their passes (RenderOptions::timePasses). The image and every
    // other statistic are the same either way.
    void setPassTiming(bool timePasses);
    // A new material with the same channel count (grey or RGB): sigma_s, sigma_a, the calibration
    // and a new density field rerun the step cost and everything after it, T the light pass and
    // after it, colour, specular and shininess only the draw. The density field may change (kind,
    // parameters, box) as long as it keeps its number of samples (scene/density.h: the same
    // `samples` for a procedural kind, the same array shape for a volume). A change between grey
    // and RGB, between homogeneous and heterogeneous or of the field's sample count changes buffer
    // sizes or pipelines: that is an error, and the caller creates a new Renderer instead.
    Status setMaterial(const Material& material);
    // Debug view: draw the per-vertex subsurface radiance alone (no material colour, light colour or
    // specular reflection). Only the draw pass reruns.
    void setRadianceOnly(bool radianceOnly);
    // Exposure (the colour times 2^exposureEv) and tone map applied by the draw, for a display that
    // shows the colour image as it is (the viewer's window and frames). The default, 0 EV and
    // Tonemap::None, leaves the image linear, as readImage's callers (PNG and EXR writers, which
    // apply their own look to PNG) expect. Only the draw reruns.
    void setDisplayLook(float exposureEv, Tonemap tonemap);

    // --- Deformation (engine/passes/deform.*) ---
    // The time (seconds) the next frame shows; the deformation loops. Marks the deform pass (and
    // everything downstream) to run again when the renderer is animated() and the time changed.
    void setTime(double seconds);
    double time() const;
    // Switch the deformer live (kind, amplitude, speed, axis, animation index). A speed change keeps
    // everything; another procedural deformer refits the grid, in place when it fits the buffers
    // already made; anything else (to or from None or a glTF animation, or a larger grid)
    // re-creates the renderer's GPU objects for the new deformer (a static renderer has no deform
    // buffers). An animation the mesh lacks is an error, and the renderer keeps its deformer.
    Status setDeform(const DeformSettings& settings);
    const DeformSettings& deform() const;
    // Whether this renderer runs the deform pass (the scene's deform kind was not None).
    bool animated() const;
    // One loop of the current deformation in seconds (0 when static).
    double period() const;
    // The last frame's deformed positions, one per welded vertex, in the object's frame (what
    // voxelize, light and shade saw), and the drawn normals, one per render vertex. For a static
    // renderer, the mesh's own.
    Expected<std::vector<glm::vec3>> readDeformedPositions() const;
    Expected<std::vector<glm::vec3>> readDeformedNormals() const;
    // The draw's vertex positions, one per render vertex (the mesh's own for a static renderer).
    Expected<std::vector<glm::vec3>> readDrawPositions() const;
    // The radiance the draw gives each render vertex, `channels` floats each: its welded vertex's
    // readVertexRadiance() value.
    Expected<std::vector<float>> readDrawRadiance() const;

  private:
    // Re-creates everything for the current scene state with `options` (grid capacity, deformer).
    Status recreate(const RenderOptions& options);
    // A pose left the grid's capacity: re-create with a larger margin and render the frame again.
    Status growGrid();
    struct Impl;
    explicit Renderer(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
    FrameStats stats_;
    GridSpec gridSpec_;
    glm::ivec2 imageSize_{0};
};

// The largest resolution N whose grid fits the device, for `bounds` and `channels`, or 0.
int largestFittingResolution(const gpu::Context& ctx, const Bounds& bounds, int channels, bool heterogeneous);

} // namespace stepmap
