// The renderer: wires the six passes into the frame graph for one scene and runs frames.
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
#include "scene/scene.h"

namespace stepmap {

struct RenderOptions {
    // Run voxelize, light, propagate, radiance and shade with the CPU reference (engine/reference)
    // instead of the GPU passes; the draw pass stays on the GPU.
    bool cpuReference = false;
    int msaaSamples = 1; // 1, 2, 4 or 8
    // Propagation: forward + backward sweep pairs a brick may take per visit before it goes back on
    // the work list instead (0: the default, 4). The result does not depend on it; the tests use 1
    // to exercise the re-queueing.
    int propagationSweepPairs = 0;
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
    // Every grid field of the last frame (from the GPU buffers, or the CPU path's grid).
    Expected<reference::VoxelGrid> readGrid() const;
    // Per welded vertex radiance of the last frame, `channels` floats each (1 grey, 3 RGB).
    Expected<std::vector<float>> readVertexRadiance() const;

    const FrameStats& stats() const { return stats_; }
    const GridSpec& grid() const { return gridSpec_; }
    glm::ivec2 imageSize() const { return imageSize_; }
    int channels() const;

    // Live changes; each marks only the passes that depend on it to run again.
    void setLight(const DirectionalLight& light);
    void setCamera(const Camera& camera);
    void setTransform(const Transform& transform);

  private:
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
