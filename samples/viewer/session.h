// The scene being shown and its Renderer, kept in line with the ViewerState. The window and the
// headless mode both drive a Session, so they render through the same code.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "controls.h"
#include "models.h"
#include "render/renderer.h"

namespace stepmap::viewer {

class Session {
  public:
    Session(gpu::Context& ctx, std::vector<ModelEntry> models) : ctx_(ctx), models_(std::move(models)) {}

    // Bring the renderer in line with `state` for an image of `imageSize`: a new Renderer when the
    // model, N, grey/RGB, GPU/CPU path, image size or static/deforming changed, or the density
    // field's sample count (or to or from uniform); otherwise only the live changes (material, a
    // density field with the renderer's sample count, deformer, camera, light, radiance-only view). On a new model the
    // deformer follows it: a glTF animation plays when the file has one. On an error the previous
    // renderer stays.
    Status sync(ViewerState& state, glm::ivec2 imageSize);

    // Advance the clock by dt seconds (not while paused, except one frame for a step request), move
    // the object, render one frame, and read the voxel grid back when a debug view shows it and the
    // grid changed.
    Status frame(ViewerState& state, double dt);

    // The deform kinds the current model offers.
    std::vector<DeformKind> deformKinds() const { return deformKinds_; }

    const std::vector<ModelEntry>& models() const { return models_; }
    // Whether model `model` is a scene file with a density field of its own.
    bool sceneHasDensity(int model) const {
        return model >= 0 && model < int(models_.size()) && models_[size_t(model)].scene &&
               models_[size_t(model)].scene->material.isHeterogeneous();
    }
    Renderer* renderer() { return renderer_.get(); }
    const Scene& scene() const { return scene_; }
    double time() const { return time_; }
    // The passes of the last frame that timed them on the GPU: one frame in kTimedFrameEvery, since
    // the timestamps themselves cost lavapipe time (RenderOptions::timePasses), and the FPS shown
    // is that of every frame. Empty before the first.
    static constexpr int kTimedFrameEvery = 10;
    const std::vector<PassTiming>& timedPasses() const { return timedPasses_; }
    bool deviceHasTimestamps() const { return ctx_.hasTimestamps; }
    // The grid of the last frame when a debug view is on, else null.
    const reference::VoxelGrid* grid() const { return grid_ ? &*grid_ : nullptr; }
    // The transform the object has this frame (for projecting voxels in the overlays).
    const Transform& transform() const { return transform_; }

  private:
    Expected<Mesh> meshFor(int model);
    // The scene for the state (the model's scene or the default, with every setting applied);
    // `density`: the field already baked for the state's density settings, else it is baked here.
    Expected<Scene> sceneFor(ViewerState& state, glm::ivec2 imageSize, std::optional<DensityField> density = {});
    // --res auto / --budget-ms for the current state: sets the resolution and the reason.
    Status chooseResolution(ViewerState& state, glm::ivec2 imageSize);
    // The lights of the settings in the world, about the object's centre.
    std::vector<Light> lightsOf(const Settings& settings) const;
    // Hands the renderer the settings' lights when they changed.
    Status syncLights(const Settings& settings);

    gpu::Context& ctx_;
    std::vector<ModelEntry> models_;
    std::map<int, Mesh> meshes_; // loaded models, by index
    std::unique_ptr<Renderer> renderer_;
    Scene scene_;
    Transform base_;      // the model's rest transform
    Transform transform_; // where the motion has it now
    std::optional<Settings> applied_;
    glm::ivec2 imageSize_{0};
    Camera camera_;
    std::vector<Light> lights_;
    glm::vec3 centre_{0.0f}; // the object's centre at rest (world), what the lights are placed about
    std::vector<DeformKind> deformKinds_;
    double spinDegrees_ = 0.0;
    bool spinApplied_ = false;
    double time_ = 0.0;
    std::optional<reference::VoxelGrid> grid_;
    bool gridStale_ = true;
    uint64_t framesSinceRenderer_ = 0; // frames of this renderer: the first and every kTimedFrameEvery-th are timed
    std::vector<PassTiming> timedPasses_;
};

// `base` (the model's scene material) with the settings' sigma_s, sigma_a (grey uses the .x
// components), T, colour and calibration; the density field stays base's.
Material materialOf(const Settings& settings, const Material& base);

} // namespace stepmap::viewer
