#include "session.h"

#include "scene/mesh_io.h"

namespace stepmap::viewer {

namespace {

bool needsNewRenderer(const Settings& a, const Settings& b) {
    return a.model != b.model || a.resolution != b.resolution || a.rgb != b.rgb || a.cpuReference != b.cpuReference;
}

bool showsGrid(DebugView v) { return v != DebugView::None; }

} // namespace

Material materialOf(const Settings& s) {
    Scene defaults = defaultScene();
    Material m = defaults.material;
    m.sigmaS = s.rgb ? s.sigmaS : glm::vec3(s.sigmaS.x);
    m.sigmaA = s.rgb ? s.sigmaA : glm::vec3(s.sigmaA.x);
    m.transmittance = s.transmittance;
    m.colour = s.colour;
    return m;
}

Expected<Mesh> Session::meshFor(int model) {
    if (model < 0 || model >= int(models_.size())) return makeError("no model number " + std::to_string(model));
    if (auto it = meshes_.find(model); it != meshes_.end()) return it->second;
    auto mesh = loadModel(models_[size_t(model)]);
    if (!mesh) return mesh.error();
    meshes_[model] = *mesh;
    return mesh;
}

Status Session::sync(const ViewerState& state, glm::ivec2 imageSize) {
    const Settings& s = state.settings;
    if (!renderer_ || !applied_ || needsNewRenderer(*applied_, s) || imageSize != imageSize_) {
        auto mesh = meshFor(s.model);
        if (!mesh) return mesh.error();
        Scene scene = defaultScene();
        // The default tilt is for the torus (its ring faces the camera); other models start upright.
        if (models_[size_t(s.model)].source != "procedural:torus") scene.transform.rotationDegrees = glm::vec3(0.0f);
        scene.meshSource = models_[size_t(s.model)].source;
        scene.mesh = std::move(*mesh);
        scene.resolution = s.resolution;
        scene.imageSize = imageSize;
        scene.material = materialOf(s);
        scene.camera = state.camera.camera();
        scene.light.direction = state.light.direction();
        RenderOptions options;
        options.cpuReference = s.cpuReference;
        auto renderer = Renderer::create(ctx_, scene, options);
        if (!renderer) return renderer.error();
        renderer_ = std::move(*renderer);
        renderer_->setRadianceOnly(s.radianceOnly);
        scene_ = std::move(scene);
        base_ = scene_.transform;
        transform_ = base_;
        applied_ = s;
        imageSize_ = imageSize;
        camera_ = scene_.camera;
        lightDirection_ = scene_.light.direction;
        gridStale_ = true;
        motionApplied_.reset();
        return {};
    }
    Material m = materialOf(s);
    if (m.sigmaS != scene_.material.sigmaS || m.sigmaA != scene_.material.sigmaA ||
        m.transmittance != scene_.material.transmittance || m.colour != scene_.material.colour) {
        Status st = renderer_->setMaterial(m);
        if (!st) return st;
        scene_.material = m;
    }
    Camera c = state.camera.camera();
    if (c.position != camera_.position || c.target != camera_.target) {
        renderer_->setCamera(c);
        camera_ = c;
    }
    glm::vec3 d = state.light.direction();
    if (d != lightDirection_) {
        DirectionalLight light = scene_.light;
        light.direction = d;
        renderer_->setLight(light);
        scene_.light = light;
        lightDirection_ = d;
    }
    renderer_->setRadianceOnly(s.radianceOnly);
    applied_ = s;
    return {};
}

Status Session::frame(ViewerState& state, double dt) {
    if (!renderer_) return makeError("no renderer (sync failed)");
    const Settings& s = state.settings;
    bool advance = !s.paused || state.step;
    if (state.step && s.paused) dt = dt > 0.0 ? dt : 1.0 / 30.0;
    state.step = false;
    if (advance) time_ += dt * double(s.motion.speed);
    bool motionChanged = !motionApplied_ || motionApplied_->kind != s.motion.kind ||
                         motionApplied_->amplitude != s.motion.amplitude || motionApplied_->speed != s.motion.speed;
    if (advance || motionChanged) {
        transform_ = applyMotion(*renderer_, s.motion, base_, time_);
        motionApplied_ = s.motion;
    }
    Status st = renderer_->renderFrame();
    if (!st) return st;
    for (const PassTiming& p : renderer_->stats().passes)
        if (p.ran && (p.name == "voxelize" || p.name == "propagate")) gridStale_ = true;
    if (s.cpuReference) gridStale_ = true;
    if (!showsGrid(s.debugView)) {
        grid_.reset();
        gridStale_ = true;
    } else if (gridStale_ || !grid_) {
        auto g = renderer_->readGrid();
        if (!g) return g.error();
        grid_ = std::move(*g);
        gridStale_ = false;
    }
    return {};
}

} // namespace stepmap::viewer
