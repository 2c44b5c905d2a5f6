#include "session.h"

#include <algorithm>
#include <cmath>

#include "scene/mesh_io.h"

namespace stepmap::viewer {

namespace {

bool needsNewRenderer(const Settings& a, const Settings& b) {
    return a.model != b.model || a.resolution != b.resolution || a.rgb != b.rgb ||
           a.cpuReference != b.cpuReference || deformNeedsNewRenderer(a.motion.deform, b.motion.deform);
}

bool showsGrid(DebugView v) {
    return v != DebugView::None;
}

} // namespace

Material materialOf(const Settings& s, const Material& base) {
    Material m = base;
    m.sigmaS = s.rgb ? s.sigmaS : glm::vec3(s.sigmaS.x);
    m.sigmaA = s.rgb ? s.sigmaA : glm::vec3(s.sigmaA.x);
    m.transmittance = s.transmittance;
    m.colour = s.colour;
    return m;
}

Expected<Mesh> Session::meshFor(int model) {
    if (model < 0 || model >= int(models_.size()))
        return makeError("no model number " + std::to_string(model));
    if (auto it = meshes_.find(model); it != meshes_.end()) return it->second;
    auto mesh = loadModel(models_[size_t(model)]);
    if (!mesh) return mesh.error();
    meshes_[model] = *mesh;
    return mesh;
}

Status Session::sync(ViewerState& state, glm::ivec2 imageSize) {
    Settings& s = state.settings;
    if (applied_ && applied_->model == s.model && s.motion.deform.kind == DeformKind::Animation &&
        std::find(deformKinds_.begin(), deformKinds_.end(), DeformKind::Animation) == deformKinds_.end())
        s.motion.deform.kind = DeformKind::None; // the D key cycles past the animation of a mesh without one
    if (!renderer_ || !applied_ || needsNewRenderer(*applied_, s) || imageSize != imageSize_) {
        auto mesh = meshFor(s.model);
        if (!mesh) return mesh.error();
        std::vector<DeformKind> kinds = deformKindsFor(*mesh);
        bool hasAnimation = kinds.back() == DeformKind::Animation;
        const ModelEntry& entry = models_[size_t(s.model)];
        // (A scene file's own deformation is already in the settings when it is the first model.)
        if ((applied_ && applied_->model != s.model) || (!applied_ && !entry.scene)) {
            // A glTF file's own animation is what it is for; other meshes keep the chosen deformer.
            if (hasAnimation)
                s.motion.deform.kind = DeformKind::Animation;
            else if (s.motion.deform.kind == DeformKind::Animation)
                s.motion.deform.kind = DeformKind::Twist;
        }
        if (s.motion.deform.kind == DeformKind::Animation && !hasAnimation)
            s.motion.deform.kind = DeformKind::None;
        Scene scene = entry.scene ? *entry.scene : defaultScene();
        // The default tilt is for the torus (its ring faces the camera); other models start upright.
        if (!entry.scene && entry.source != "procedural:torus")
            scene.transform.rotationDegrees = glm::vec3(0.0f);
        scene.meshSource = entry.source;
        scene.mesh = std::move(*mesh);
        scene.resolution = s.resolution;
        scene.imageSize = imageSize;
        scene.material = materialOf(s, scene.material);
        scene.camera = state.camera.camera();
        scene.light.direction = state.light.direction();
        scene.deform = s.motion.deform;
        scene.time = time_;
        Transform rest = scene.transform;
        scene.transform = spunTransform(rest, spinDegrees_);
        RenderOptions options;
        options.cpuReference = s.cpuReference;
        auto renderer = Renderer::create(ctx_, scene, options);
        if (!renderer) return renderer.error();
        renderer_ = std::move(*renderer);
        renderer_->setRadianceOnly(s.radianceOnly);
        scene_ = std::move(scene);
        base_ = rest;
        transform_ = scene_.transform;
        deformKinds_ = std::move(kinds);
        applied_ = s;
        imageSize_ = imageSize;
        camera_ = scene_.camera;
        lightDirection_ = scene_.light.direction;
        gridStale_ = true;
        spinApplied_ = true;
        return {};
    }
    if (!(s.motion.deform == renderer_->deform()) && renderer_->animated()) {
        Status st = renderer_->setDeform(s.motion.deform);
        if (!st) return st;
    }
    Material m = materialOf(s, scene_.material);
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
    if (state.step && s.paused) dt = 1.0 / 30.0;
    state.step = false;
    if (advance) {
        time_ += dt;
        if (s.motion.spin)
            spinDegrees_ = std::fmod(spinDegrees_ + dt * double(s.motion.spinDegreesPerSecond), 360.0);
    }
    renderer_->setTime(time_);
    if ((advance && s.motion.spin) || !spinApplied_) {
        transform_ = spunTransform(base_, spinDegrees_);
        renderer_->setTransform(transform_);
        spinApplied_ = true;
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
