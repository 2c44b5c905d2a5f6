// The scene being shown and its Renderer, kept in line with the ViewerState. The window and the
// headless mode both drive a Session, so they render through the same code.
#pragma once

#include <future>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "controls.h"
#include "models.h"
#include "render/renderer.h"

namespace stepmap::viewer {

// Sets up glibc's malloc for a process that makes and frees renderers for hours: large blocks are
// returned to the system when freed instead of kept in its arenas. Call once, first thing in main.
void configureHostAllocator();

class Session {
  public:
    // One renderer per context, taking the frames in turn (alternate-frame rendering): with two,
    // the next frame renders on the second device while the last one is shown, as stepmap-bench's
    // --devices does (render/alternate_frames.h). On lavapipe a device is a set of CPU threads, and
    // a second one fills the time the first leaves the cores idle; with n devices a frame reaches
    // the screen n - 1 frames later. At least one context; none shared.
    Session(std::vector<gpu::Context*> contexts, std::vector<ModelEntry> models);
    // Waits for the frames still rendering.
    ~Session();
    Session(const Session&) = delete;
    Session& operator=(const Session&) = delete;

    // Bring the renderer that draws the next frame in line with `state` for an image of
    // `imageSize`: a new Renderer when the model, N, grey/RGB, GPU/CPU path, image size or
    // static/deforming changed, or the density field's sample count (or to or from uniform);
    // otherwise only the live changes (material, a density field with the renderer's sample count,
    // deformer, camera, light, radiance-only view). On a new model the deformer follows it: a glTF
    // animation plays when the file has one. On an error the previous renderer stays. With several
    // devices each renderer is brought in line when its turn comes, so every frame shows the
    // state as it was when the frame began.
    Status sync(ViewerState& state, glm::ivec2 imageSize);

    // Advance the clock by dt seconds (not while paused, except one frame for a step request), move
    // the object and render one frame; then renderer() is the renderer of the frame to show, its
    // frame done, and the voxel grid is read back from it when a debug view shows it and the grid
    // changed. With one device that is this frame. With n devices the frame renders on its own
    // device while the call waits for the oldest frame in flight once n are (the first frame is
    // waited for at once, so that there is one to show; the calls until n are in flight show
    // it again).
    Status frame(ViewerState& state, double dt);
    // Wait for the oldest frame still rendering and make it the one shown (headless writes the
    // frames still in flight after the last frame() this way); an error when none is.
    Status showOldest(const Settings& settings);
    // The frame renderer() holds: its number, counting frame() calls from 0 (-1 before the first).
    int64_t shownFrame() const { return shownFrame_; }
    // Frames started and not yet shown.
    size_t inFlight() const;
    size_t devices() const { return replicas_.size(); }

    // The deform kinds the current model offers.
    std::vector<DeformKind> deformKinds() const { return shown().deformKinds; }

    const std::vector<ModelEntry>& models() const { return models_; }
    // Whether model `model` is a scene file with a density field of its own.
    bool sceneHasDensity(int model) const {
        return model >= 0 && model < int(models_.size()) && models_[size_t(model)].scene &&
               models_[size_t(model)].scene->material.isHeterogeneous();
    }
    // The renderer of the frame to show (see frame()); before the first frame, the first one made.
    Renderer* renderer() { return shown().renderer.get(); }
    // The context renderer() renders on (the window shows another context's frames through host memory).
    gpu::Context& rendererContext() { return *shown().ctx; }
    const Scene& scene() const { return shown().scene; }
    double time() const { return time_; }
    // The clock the motion runs on: the time and the object's spin. A session made on new devices
    // (headless "devices N", a lost device) takes the old one's, so the frames go on where they were.
    struct Clock {
        double time = 0.0;
        double spinDegrees = 0.0;
    };
    Clock clock() const { return {time_, spinDegrees_}; }
    void setClock(Clock c) {
        time_ = c.time;
        spinDegrees_ = c.spinDegrees;
    }
    // The passes of the last frame that timed them on the GPU: one frame in kTimedFrameEvery, since
    // the timestamps themselves cost lavapipe time (RenderOptions::timePasses), and the FPS shown
    // is that of every frame. Empty before the first.
    static constexpr int kTimedFrameEvery = 10;
    const std::vector<PassTiming>& timedPasses() const { return timedPasses_; }
    bool deviceHasTimestamps() const { return shown().ctx->hasTimestamps; }
    // The grid of the shown frame when a debug view is on, else null.
    const reference::VoxelGrid* grid() const { return grid_ ? &*grid_ : nullptr; }
    // The transform the object has in the shown frame (for projecting voxels in the overlays).
    const Transform& transform() const { return shown().transform; }

  private:
    // A renderer on one device and the state it was last brought in line with.
    struct Replica {
        gpu::Context* ctx = nullptr;
        std::unique_ptr<Renderer> renderer;
        Scene scene;
        Transform base;      // the model's rest transform
        Transform transform; // where the motion has it in this renderer's frame
        std::optional<Settings> applied;
        glm::ivec2 imageSize{0};
        Camera camera;
        std::vector<Light> lights;
        glm::vec3 centre{0.0f}; // the object's centre at rest (world), what the lights are placed about
        std::vector<DeformKind> deformKinds;
        std::optional<double> appliedSpin; // the spin angle its transform has
        uint64_t framesSinceRenderer = 0; // the first and every kTimedFrameEvery-th are timed
        std::future<Status> rendering;    // the frame in flight (several devices only)
        int64_t frameNumber = -1;         // the frame it renders or rendered last
    };

    // Auto exposure: renders r's frame without the look, reads it back and sets
    // state.settings.exposureEv from its object pixels (autoExposureEv); says what it chose.
    Status measureExposure(Replica& r, ViewerState& state);
    Replica& next() { return replicas_[size_t(started_) % replicas_.size()]; }
    const Replica& shown() const { return replicas_[shownReplica_]; }
    Expected<Mesh> meshFor(int model);
    // The scene for the state (the model's scene or the default, with every setting applied);
    // `density`: the field already baked for the state's density settings, else it is baked here.
    Expected<Scene> sceneFor(Replica& r, ViewerState& state, glm::ivec2 imageSize, std::optional<DensityField> density = {});
    // --res auto / --budget-ms for the current state: sets the resolution and the reason.
    Status chooseResolution(Replica& r, ViewerState& state, glm::ivec2 imageSize);
    // The lights of the settings in the world, about the object's centre.
    static std::vector<Light> lightsOf(const Replica& r, const Settings& settings);
    // Hands the renderer the settings' lights when they changed.
    static Status syncLights(Replica& r, const Settings& settings);
    // Make replica i's frame the one shown, waiting for it if it is in flight (else `rendered` is
    // how it went), and take its statistics and, for a debug view, its grid.
    Status show(size_t i, const Settings& settings, Status rendered);

    std::vector<Replica> replicas_;
    std::vector<ModelEntry> models_;
    std::map<int, Mesh> meshes_; // loaded models, by index
    double spinDegrees_ = 0.0;
    double time_ = 0.0;
    std::optional<int> fittedModel_; // the model the deformer setting was last fitted to (sync)
    int64_t started_ = 0;     // frames started
    size_t shownReplica_ = 0; // the replica of the frame to show
    int64_t shownFrame_ = -1;
    std::optional<reference::VoxelGrid> grid_;
    bool gridStale_ = true;
    std::vector<PassTiming> timedPasses_;
};

// `base` (the model's scene material) with the settings' sigma_s, sigma_a (grey uses the .x
// components), T, colour and calibration; the density field stays base's.
Material materialOf(const Settings& settings, const Material& base);

} // namespace stepmap::viewer
