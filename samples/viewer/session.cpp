#include "session.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "scene/mesh_io.h"

namespace stepmap::viewer {

namespace {

// Everything but the density field, which may change live (Session::sync).
bool needsNewRenderer(const Settings& a, const Settings& b) {
    bool softA = a.propagation == PropagationMethod::Softmin, softB = b.propagation == PropagationMethod::Softmin;
    // Several step maps keep one map per light (or per cluster of one light's sources): a new
    // cluster count or number of lights is a new set of maps.
    bool multi = a.propagation == PropagationMethod::Multi && b.propagation == PropagationMethod::Multi;
    return a.model != b.model || a.resolution != b.resolution || a.rgb != b.rgb ||
           a.cpuReference != b.cpuReference || a.vertexLighting != b.vertexLighting ||
           a.litMesh != b.litMesh || a.drawMesh != b.drawMesh || deformNeedsNewRenderer(a.motion.deform, b.motion.deform) ||
           a.propagation != b.propagation || (softA && softB && a.temperature != b.temperature) ||
           (multi && (a.clusters != b.clusters || a.lights.size() != b.lights.size()));
}

void printLines(const std::string& text) {
    for (size_t start = 0; start < text.size();) {
        size_t end = std::min(text.find('\n', start), text.size());
        std::fprintf(stderr, "stepmap-viewer: %s\n", text.substr(start, end - start).c_str());
        start = end + 1;
    }
}

bool showsGrid(DebugView v) {
    return v != DebugView::None;
}

// The renderer options the panel's settings choose (the same for choosing N and for rendering).
RenderOptions renderOptionsOf(const Settings& s) {
    RenderOptions options;
    options.cpuReference = s.cpuReference;
    options.vertexLighting = s.vertexLighting;
    options.litMesh = s.litMesh;
    options.drawMesh = s.drawMesh;
    return options;
}

} // namespace

Material materialOf(const Settings& s, const Material& base) {
    Material m = base;
    m.sigmaS = s.rgb ? s.sigmaS : glm::vec3(s.sigmaS.x);
    m.sigmaA = s.rgb ? s.sigmaA : glm::vec3(s.sigmaA.x);
    m.transmittance = s.transmittance;
    m.colour = s.colour;
    m.calibration = s.calibration;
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

Expected<Scene> Session::sceneFor(ViewerState& state, glm::ivec2 imageSize, std::optional<DensityField> density) {
    const Settings& s = state.settings;
    auto mesh = meshFor(s.model);
    if (!mesh) return mesh.error();
    const ModelEntry& entry = models_[size_t(s.model)];
    Scene scene = entry.scene ? *entry.scene : defaultScene();
    // The default tilt is for the torus (its ring faces the camera); other models start upright.
    if (!entry.scene && entry.source != "procedural:torus") scene.transform.rotationDegrees = glm::vec3(0.0f);
    scene.meshSource = entry.source;
    scene.mesh = std::move(*mesh);
    centre_ = glm::vec3(scene.transform.matrix() * glm::vec4(scene.mesh.bounds().center(), 1.0f));
    scene.resolution = s.resolution;
    scene.imageSize = imageSize;
    const DensityField sceneField = scene.material.density;
    scene.material = materialOf(s, scene.material);
    scene.material.density = density ? std::move(*density) : bakeDensity(s.density, scene.mesh, sceneField);
    scene.camera = state.camera.camera();
    std::vector<Light> lights = lightsOf(s);
    scene.light = lights.front();
    scene.moreLights.assign(lights.begin() + 1, lights.end());
    scene.propagation.method = s.propagation;
    scene.propagation.temperature = s.propagation == PropagationMethod::Softmin ? s.temperature : 0.0f;
    scene.propagation.clusters = s.clusters;
    scene.deform = s.motion.deform;
    scene.time = time_;
    return scene;
}

std::vector<Light> Session::lightsOf(const Settings& s) const {
    std::vector<Light> lights;
    for (const LightEdit& l : s.lights)
        lights.push_back(l.light(centre_));
    if (lights.empty()) lights.push_back(Light{});
    return lights;
}

Status Session::chooseResolution(ViewerState& state, glm::ivec2 imageSize) {
    state.chooseResolution = false;
    ResolutionRequest request = state.autoRequest;
    if (!request.chooses()) request.automatic = true; // the A key alone: the accuracy table
    auto scene = sceneFor(state, imageSize);
    if (!scene) return scene.error();
    const RenderOptions options = renderOptionsOf(state.settings);
    auto choice = stepmap::chooseResolution(ctx_, *scene, options, request, [](const std::string& line) { printLines(line); });
    if (!choice) {
        state.resolutionReason = choice.error().message;
        return choice.error();
    }
    printLines(choice->reason);
    state.resolutionReason = choice->reason;
    state.settings.resolution = choice->resolution;
    return {};
}

Status Session::syncLights(const Settings& s) {
    std::vector<Light> lights = lightsOf(s);
    bool same = lights.size() == lights_.size();
    for (size_t i = 0; same && i < lights.size(); ++i) {
        const Light &a = lights[i], &b = lights_[i];
        same = a.type == b.type && a.direction == b.direction && a.position == b.position && a.colour == b.colour &&
               a.intensity == b.intensity && a.spotAngleDegrees == b.spotAngleDegrees && a.spotSoftDegrees == b.spotSoftDegrees;
    }
    if (same) return {};
    if (Status st = renderer_->setLights(lights); !st) return st;
    lights_ = std::move(lights);
    scene_.light = lights_.front();
    scene_.moreLights.assign(lights_.begin() + 1, lights_.end());
    return {};
}

Status Session::sync(ViewerState& state, glm::ivec2 imageSize) {
    Settings& s = state.settings;
    if (state.chooseResolution) {
        if (Status st = chooseResolution(state, imageSize); !st) return st;
    }
    if (applied_ && applied_->model == s.model && s.motion.deform.kind == DeformKind::Animation &&
        std::find(deformKinds_.begin(), deformKinds_.end(), DeformKind::Animation) == deformKinds_.end())
        s.motion.deform.kind = DeformKind::None; // the D key cycles past the animation of a mesh without one
    bool rebuild = !renderer_ || !applied_ || needsNewRenderer(*applied_, s) || imageSize != imageSize_;
    // A new density field with as many samples as the renderer's goes to it live
    // (Renderer::setMaterial); to or from uniform, or another sample count, is a new renderer.
    std::optional<DensityField> liveField, baked;
    if (!rebuild && !(applied_->density == s.density)) {
        const ModelEntry& entry = models_[size_t(s.model)];
        DensityField field =
            bakeDensity(s.density, scene_.mesh, entry.scene ? entry.scene->material.density : DensityField{});
        rebuild = field.values.empty() || field.values.size() != scene_.material.density.values.size();
        (rebuild ? baked : liveField) = std::move(field);
    }
    if (rebuild) {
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
        auto built = sceneFor(state, imageSize, std::move(baked));
        if (!built) return built.error();
        Scene scene = std::move(*built);
        Transform rest = scene.transform;
        scene.transform = spunTransform(rest, spinDegrees_);
        auto renderer = Renderer::create(ctx_, scene, renderOptionsOf(s));
        if (!renderer) return renderer.error();
        renderer_ = std::move(*renderer);
        framesSinceRenderer_ = 0;
        timedPasses_.clear();
        renderer_->setRadianceOnly(s.radianceOnly);
        scene_ = std::move(scene);
        base_ = rest;
        transform_ = scene_.transform;
        deformKinds_ = std::move(kinds);
        applied_ = s;
        imageSize_ = imageSize;
        camera_ = scene_.camera;
        lights_ = scene_.lights();
        gridStale_ = true;
        spinApplied_ = true;
        return {};
    }
    if (!(s.motion.deform == renderer_->deform()) && renderer_->animated()) {
        Status st = renderer_->setDeform(s.motion.deform);
        if (!st) return st;
    }
    Material m = materialOf(s, scene_.material);
    if (liveField) m.density = std::move(*liveField);
    if (liveField || m.sigmaS != scene_.material.sigmaS || m.sigmaA != scene_.material.sigmaA ||
        m.transmittance != scene_.material.transmittance || m.colour != scene_.material.colour ||
        m.calibration != scene_.material.calibration) {
        Status st = renderer_->setMaterial(m);
        if (!st) return st;
        scene_.material = m;
    }
    Camera c = state.camera.camera();
    if (c.position != camera_.position || c.target != camera_.target) {
        renderer_->setCamera(c);
        camera_ = c;
    }
    if (Status st = syncLights(s); !st) return st;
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
        for (LightEdit& l : state.settings.lights) // the moving light
            if (l.orbit)
                l.angles.azimuthDegrees = float(std::fmod(l.angles.azimuthDegrees + dt * state.settings.orbitDegreesPerSecond, 360.0));
        if (s.motion.spin)
            spinDegrees_ = std::fmod(spinDegrees_ + dt * double(s.motion.spinDegreesPerSecond), 360.0);
    }
    if (Status st = syncLights(state.settings); !st) return st;
    renderer_->setTime(time_);
    if ((advance && s.motion.spin) || !spinApplied_) {
        transform_ = spunTransform(base_, spinDegrees_);
        renderer_->setTransform(transform_);
        spinApplied_ = true;
    }
    renderer_->setPassTiming(framesSinceRenderer_++ % kTimedFrameEvery == 0);
    Status st = renderer_->renderFrame();
    if (!st) return st;
    if (renderer_->stats().passesTimed) timedPasses_ = renderer_->stats().passes;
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
