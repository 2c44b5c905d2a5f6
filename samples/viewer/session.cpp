#include "session.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#ifdef __GLIBC__
#include <malloc.h>
#endif

#include "app.h"
#include "scene/framing.h"
#include "scene/mesh_io.h"

namespace stepmap::viewer {

namespace {

// Gives the pages malloc keeps of freed memory back to the system. glibc keeps what is freed in
// its arenas, and returns it only from the top of an arena; a renderer is tens of megabytes of
// host memory on lavapipe (its device memory is host memory) freed at once, amid what lives on,
// so without this the process's resident memory stays at the largest it has been (the soak,
// docs/testing.md). It takes a few milliseconds, once per new renderer.
void releaseFreedMemory() {
#ifdef __GLIBC__
    malloc_trim(0);
#endif
}

} // namespace

void configureHostAllocator() {
#ifdef __GLIBC__
    // Blocks of 256 KiB and more get pages of their own (mmap), given back as soon as they are
    // freed. Without a fixed threshold glibc raises it to the largest block freed so far (up to
    // 32 MiB), after which lavapipe's device memory and the renderers' large arrays are carved
    // from the arenas among small blocks that live on, and the freed space then stays resident
    // (docs/testing.md, Reliability).
    mallopt(M_MMAP_THRESHOLD, 256 * 1024);
#endif
}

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

// A model chosen live is framed as stepmap-render --mesh frames it (scene/framing.h): the camera
// fitted to its bounding sphere from the three-quarter view, the first light moved behind it and to
// the side (its type, colour and intensity kept, the other lights left as they are); R returns
// there. The torus gets the default scene's view back; a scene file keeps its own.
void frameModel(ViewerState& state, const ModelEntry& entry, const Mesh& mesh, glm::ivec2 imageSize) {
    if (entry.scene) return;
    Scene scene = defaultScene();
    scene.imageSize = imageSize;
    scene.camera.fovYDegrees = state.camera.fovYDegrees;
    if (entry.source != "procedural:torus") {
        scene.mesh = mesh;
        frameMesh(scene);
    }
    state.camera = state.homeCamera = OrbitCamera::fromCamera(scene.camera);
    const glm::vec3 centre = glm::vec3(scene.transform.matrix() * glm::vec4(mesh.bounds().center(), 1.0f));
    std::vector<LightEdit>& lights = state.settings.lights;
    if (lights.empty()) lights.push_back(LightEdit{});
    lights.front().angles = LightEdit::fromLight(scene.light, centre).angles;
    state.homeLights = lights;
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

Session::Session(std::vector<gpu::Context*> contexts, std::vector<ModelEntry> models) : models_(std::move(models)) {
    replicas_.resize(std::max<size_t>(contexts.size(), 1));
    for (size_t i = 0; i < contexts.size(); ++i) replicas_[i].ctx = contexts[i];
}

Session::~Session() {
    for (Replica& r : replicas_)
        if (r.rendering.valid()) r.rendering.wait();
}

size_t Session::inFlight() const {
    size_t n = 0;
    for (const Replica& r : replicas_) n += r.rendering.valid() ? 1 : 0;
    return n;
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

Expected<Scene> Session::sceneFor(Replica& r, ViewerState& state, glm::ivec2 imageSize, std::optional<DensityField> density) {
    const Settings& s = state.settings;
    auto mesh = meshFor(s.model);
    if (!mesh) return mesh.error();
    const ModelEntry& entry = models_[size_t(s.model)];
    Scene scene = entry.scene ? *entry.scene : defaultScene();
    // The default tilt is for the torus (its ring faces the camera); other models start upright.
    if (!entry.scene && entry.source != "procedural:torus") scene.transform.rotationDegrees = glm::vec3(0.0f);
    scene.meshSource = entry.source;
    scene.mesh = std::move(*mesh);
    r.centre = glm::vec3(scene.transform.matrix() * glm::vec4(scene.mesh.bounds().center(), 1.0f));
    scene.resolution = s.resolution;
    scene.imageSize = imageSize;
    const DensityField sceneField = scene.material.density;
    scene.material = materialOf(s, scene.material);
    scene.material.density = density ? std::move(*density) : bakeDensity(s.density, scene.mesh, sceneField);
    scene.camera = shownCamera(state);
    std::vector<Light> lights = lightsOf(r, s);
    scene.light = lights.front();
    scene.moreLights.assign(lights.begin() + 1, lights.end());
    scene.propagation.method = s.propagation;
    scene.technique.kind = s.technique;
    scene.propagation.temperature = s.propagation == PropagationMethod::Softmin ? s.temperature : 0.0f;
    scene.propagation.clusters = s.clusters;
    scene.deform = s.motion.deform;
    scene.time = time_;
    return scene;
}

std::vector<Light> Session::lightsOf(const Replica& r, const Settings& s) {
    std::vector<Light> lights;
    for (const LightEdit& l : s.lights)
        lights.push_back(l.light(r.centre));
    if (lights.empty()) lights.push_back(Light{});
    return lights;
}

Status Session::chooseResolution(Replica& r, ViewerState& state, glm::ivec2 imageSize) {
    state.chooseResolution = false;
    ResolutionRequest request = state.autoRequest;
    if (!request.chooses()) request.automatic = true; // the A key alone: the accuracy table
    auto scene = sceneFor(r, state, imageSize);
    if (!scene) return scene.error();
    const RenderOptions options = renderOptionsOf(state.settings);
    auto choice = stepmap::chooseResolution(*r.ctx, *scene, options, request, [](const std::string& line) { printLines(line); });
    if (!choice) {
        state.resolutionReason = choice.error().message;
        return choice.error();
    }
    printLines(choice->reason);
    state.resolutionReason = choice->reason;
    state.settings.resolution = choice->resolution;
    return {};
}

Status Session::syncLights(Replica& r, const Settings& s) {
    std::vector<Light> lights = lightsOf(r, s);
    bool same = lights.size() == r.lights.size();
    for (size_t i = 0; same && i < lights.size(); ++i) {
        const Light &a = lights[i], &b = r.lights[i];
        same = a.type == b.type && a.direction == b.direction && a.position == b.position && a.colour == b.colour &&
               a.intensity == b.intensity && a.spotAngleDegrees == b.spotAngleDegrees && a.spotSoftDegrees == b.spotSoftDegrees;
    }
    if (same) return {};
    if (Status st = r.renderer->setLights(lights); !st) return st;
    r.lights = std::move(lights);
    r.scene.light = r.lights.front();
    r.scene.moreLights.assign(r.lights.begin() + 1, r.lights.end());
    return {};
}

Status Session::sync(ViewerState& state, glm::ivec2 imageSize) {
    Settings& s = state.settings;
    Replica& r = next(); // idle: its last frame was shown before this one was started
    if (state.chooseResolution) {
        if (Status st = chooseResolution(r, state, imageSize); !st) return st;
    }
    if (r.applied && r.applied->model == s.model && s.motion.deform.kind == DeformKind::Animation &&
        std::find(r.deformKinds.begin(), r.deformKinds.end(), DeformKind::Animation) == r.deformKinds.end())
        s.motion.deform.kind = DeformKind::None; // the D key cycles past the animation of a mesh without one
    bool rebuild = !r.renderer || !r.applied || needsNewRenderer(*r.applied, s) || imageSize != r.imageSize;
    // A renderer propagates one channel or three as its coefficients are grey or not, whatever the
    // rgb setting: RGB with equal channels is grey, so the first unequal one (or equal ones again)
    // is a new renderer, not a setMaterial (which refuses the switch).
    if (!rebuild && materialOf(s, r.scene.material).isGrey() != r.scene.material.isGrey()) rebuild = true;
    // A new density field with as many samples as the renderer's goes to it live
    // (Renderer::setMaterial); to or from uniform, or another sample count, is a new renderer.
    std::optional<DensityField> liveField, baked;
    if (!rebuild && !(r.applied->density == s.density)) {
        const ModelEntry& entry = models_[size_t(s.model)];
        DensityField field =
            bakeDensity(s.density, r.scene.mesh, entry.scene ? entry.scene->material.density : DensityField{});
        rebuild = field.values.empty() || field.values.size() != r.scene.material.density.values.size();
        (rebuild ? baked : liveField) = std::move(field);
    }
    if (rebuild) {
        auto mesh = meshFor(s.model);
        if (!mesh) return mesh.error();
        std::vector<DeformKind> kinds = deformKindsFor(*mesh);
        bool hasAnimation = kinds.back() == DeformKind::Animation;
        const ModelEntry& entry = models_[size_t(s.model)];
        // (A scene file's own deformation is already in the settings when it is the first model.)
        // Once per model change, not once per renderer: the second device's first renderer must
        // not undo a deformer chosen since the first one's.
        const bool modelChanged = fittedModel_ && *fittedModel_ != s.model;
        if (modelChanged || (!fittedModel_ && !entry.scene && entry.source != "procedural:torus")) {
            frameModel(state, entry, *mesh, imageSize);
            if (s.autoExposure) state.measureExposure = true;
        }
        if (modelChanged || (!fittedModel_ && !entry.scene)) {
            // A glTF file's own animation is what it is for; other meshes keep the chosen deformer.
            if (hasAnimation)
                s.motion.deform.kind = DeformKind::Animation;
            else if (s.motion.deform.kind == DeformKind::Animation)
                s.motion.deform.kind = DeformKind::Twist;
        }
        if (s.motion.deform.kind == DeformKind::Animation && !hasAnimation)
            s.motion.deform.kind = DeformKind::None;
        auto built = sceneFor(r, state, imageSize, std::move(baked));
        if (!built) return built.error();
        Scene scene = std::move(*built);
        Transform rest = scene.transform;
        scene.transform = spunTransform(rest, spinDegrees_);
        auto renderer = Renderer::create(*r.ctx, scene, renderOptionsOf(s));
        if (!renderer) return renderer.error();
        r.renderer = std::move(*renderer); // the last one freed
        releaseFreedMemory();
        r.framesSinceRenderer = 0;
        if (&r == &shown()) timedPasses_.clear();
        r.renderer->setRadianceOnly(s.radianceOnly);
        r.scene = std::move(scene);
        r.base = rest;
        r.transform = r.scene.transform;
        r.deformKinds = std::move(kinds);
        r.applied = s;
        r.imageSize = imageSize;
        r.camera = r.scene.camera;
        r.lights = r.scene.lights();
        r.appliedSpin = spinDegrees_;
        fittedModel_ = s.model;
        return {};
    }
    if (!(s.motion.deform == r.renderer->deform()) && r.renderer->animated()) {
        Status st = r.renderer->setDeform(s.motion.deform);
        if (!st) return st;
    }
    Material m = materialOf(s, r.scene.material);
    if (liveField) m.density = std::move(*liveField);
    if (liveField || m.sigmaS != r.scene.material.sigmaS || m.sigmaA != r.scene.material.sigmaA ||
        m.transmittance != r.scene.material.transmittance || m.colour != r.scene.material.colour ||
        m.calibration != r.scene.material.calibration) {
        Status st = r.renderer->setMaterial(m);
        if (!st) return st;
        r.scene.material = m;
    }
    Camera c = shownCamera(state);
    if (c != r.camera) {
        r.renderer->setCamera(c);
        r.camera = c;
    }
    if (Status st = syncLights(r, s); !st) return st;
    r.renderer->setRadianceOnly(s.radianceOnly);
    r.applied = s;
    return {};
}

Status Session::frame(ViewerState& state, double dt) {
    Replica& r = next();
    if (!r.renderer) return makeError("no renderer (sync failed)");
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
    if (Status st = syncLights(r, state.settings); !st) return st;
    r.renderer->setTime(time_);
    // The spin angle is the session's; each renderer takes it when it changed since its last frame.
    if (r.appliedSpin != spinDegrees_) {
        r.transform = spunTransform(r.base, spinDegrees_);
        r.renderer->setTransform(r.transform);
        r.appliedSpin = spinDegrees_;
    }
    if (state.measureExposure) {
        if (Status st = measureExposure(r, state); !st) return st;
    }
    r.renderer->setDisplayLook(state.settings.exposureEv, state.settings.tonemap);
    r.renderer->setPassTiming(r.framesSinceRenderer++ % kTimedFrameEvery == 0);
    const size_t index = size_t(started_) % replicas_.size();
    r.frameNumber = started_++;
    if (replicas_.size() == 1) {
        Status rendered = r.renderer->renderFrame();
        if (!rendered) --started_; // not a frame shown: one made again after the failure takes its number
        return show(index, s, rendered);
    }
    Renderer* renderer = r.renderer.get();
    r.rendering = std::async(std::launch::async, [renderer] { return renderer->renderFrame(); });
    if (shownFrame_ < 0) return show(index, s, {}); // the first frame: one to show
    if (inFlight() < replicas_.size()) return {};
    return showOldest(s);
}

Status Session::measureExposure(Replica& r, ViewerState& state) {
    state.measureExposure = false;
    // The frame as it is, linear (the look off); the frame shown after it draws again with the look.
    r.renderer->setDisplayLook(0.0f, Tonemap::None);
    if (Status st = r.renderer->renderFrame(); !st) return st;
    std::vector<float> rgba;
    if (Status st = r.renderer->readImage(rgba); !st) return st;
    Settings& s = state.settings;
    const AutoExposure chosen = autoExposureEv(rgba, r.scene.background, s.tonemap);
    s.exposureEv = chosen.exposureEv;
    std::fprintf(stderr, "stepmap-viewer: %s\n", autoExposureSummary(chosen, s.tonemap).c_str());
    return {};
}

Status Session::showOldest(const Settings& settings) {
    // Frames start in turn, so the oldest in flight is the first busy replica after the shown one.
    for (size_t k = 1; k <= replicas_.size(); ++k) {
        size_t i = (shownReplica_ + k) % replicas_.size();
        if (replicas_[i].rendering.valid()) return show(i, settings, {});
    }
    return makeError("no frame is rendering");
}

Status Session::show(size_t i, const Settings& s, Status rendered) {
    Replica& r = replicas_[i];
    if (r.rendering.valid()) rendered = r.rendering.get();
    if (!rendered) return rendered;
    // Another renderer's grid may be of other inputs than the one read last.
    if (i != shownReplica_) gridStale_ = true;
    shownReplica_ = i;
    shownFrame_ = r.frameNumber;
    const FrameStats& stats = r.renderer->stats();
    if (stats.passesTimed) timedPasses_ = stats.passes;
    for (const PassTiming& p : stats.passes)
        if (p.ran && (p.name == "voxelize" || p.name == "propagate")) gridStale_ = true;
    if (s.cpuReference) gridStale_ = true;
    if (!showsGrid(s.debugView)) {
        grid_.reset();
        gridStale_ = true;
    } else if (gridStale_ || !grid_) {
        auto g = r.renderer->readGrid();
        if (!g) return g.error();
        grid_ = std::move(*g);
        gridStale_ = false;
    }
    return {};
}

Expected<std::vector<gpu::Context*>> createRenderContexts(const Options& o, int devices) {
    gpu::ContextOptions copt;
    copt.deviceSubstring = o.device;
    copt.validation = o.validation;
    std::vector<gpu::Context*> contexts;
    for (int d = 0; d < devices; ++d) {
        auto ctx = gpu::createContext(copt);
        if (!ctx) {
            for (gpu::Context* c : contexts) gpu::destroyContext(c);
            if (devices == 1 && devices == o.devices) return makeError(ctx.error().message);
            return makeError(std::string(devices == o.devices ? "--devices " : "devices ") + std::to_string(devices) +
                             ": device " + std::to_string(d + 1) + ": " + ctx.error().message);
        }
        contexts.push_back(*ctx);
    }
    return contexts;
}

bool anyDeviceLost(const std::vector<gpu::Context*>& contexts) {
    for (const gpu::Context* c : contexts)
        if (gpu::deviceLost(*c)) return true;
    return false;
}

} // namespace stepmap::viewer
