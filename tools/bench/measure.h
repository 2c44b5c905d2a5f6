// One row of stepmap-bench: a model at one N, measured in every kind of frame.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "gpu/context.h"
#include "options.h"
#include "scene/scene.h"

namespace stepmap::bench {

// The table's pass columns, in pipeline order. A pass the renderer does not have prints "-".
inline constexpr const char* kPasses[] = {"deform",  "voxelize", "light", "propagate",
                                          "fluence", "radiance", "shade", "draw"};
inline constexpr int kPassCount = int(std::size(kPasses));
inline constexpr int kPropagateColumn = 3;

struct Model {
    std::string name;   // as given on the command line
    std::string source; // "procedural:<name>" or the glTF path
    Mesh mesh;
    std::shared_ptr<const Scene> scene; // --scene: the whole scene file, not just its mesh
};

struct Row {
    std::string model, source, device;
    std::string deform = "none"; // the deformer of the full frames
    int res = 0;
    glm::ivec3 dims{0};
    uint64_t drawPixels = 0;
    uint32_t triangles = 0, litTriangles = 0, drawTriangles = 0, solid = 0, surface = 0, sources = 0,
             rounds = 0, submits = 0;
    bool vertexLighting = false; // the draw lit the vertices (RenderOptions::vertexLighting)
    double setupMs = 0, firstFrameMs = 0;
    std::optional<double> passMs[kPassCount];    // medians over the full frames; empty: no such pass
    std::optional<double> passMinMs[kPassCount]; // the fastest full frame's time of each pass
    double frameMs = 0, frameMin = 0, frameMax = 0, fps = 0; // untimed full frames
    std::optional<double> timedFrameMs;                      // full frames with every pass timed
    // Median over the full frames of the frame's wall time minus the GPU time of all its passes
    // (the readback too): host work, submission, waits and the gaps between passes.
    std::optional<double> outsideMs;
    double steadyMs = 0, steadyFps = 0, viewMs = 0, viewFps = 0, lightMs = 0, lightFps = 0;
    // The full frames on `afrDevices` devices in turn (alternate-frame rendering): the median over
    // the measured frames of the time from the frame `afrDevices` before to this one, per frame.
    int afrDevices = 1;
    std::optional<double> afrFrameMs, afrFps;
    std::string steadyPasses, viewPasses,
        lightPasses;       // what still ran in a static, camera-only, light-only frame
    std::string resChoice; // --res auto / --budget-ms: why this N
    double dijkstraMs = 0;
    std::optional<double> ratio;
    double wMaxRelDiff = 0; // GPU step map vs Dijkstra's, below the cutoff depth
};

// The scene a row times: the model's scene file, or the default scene with the model's mesh, with
// the settings' method, deformation and density. The method's error is a usage error.
Expected<Scene> benchScene(const Model& model, int res, const Settings& set);

// The row's name: the model's, and what the settings change ("torus/fluence/vertex-lit").
std::string rowName(const Model& model, const Settings& set);

// One row: setup, the first frame, W + K full frames, the CPU Dijkstra on the GPU's grid, then
// W + K static, camera-only and light-only frames, and the full frames again on the further devices
// in turn (alternate-frame rendering) when `moreDevices` has any.
Expected<Row> measure(gpu::Context& ctx, const std::vector<gpu::Context*>& moreDevices, const Model& model,
                      int res, const Settings& set);

} // namespace stepmap::bench
