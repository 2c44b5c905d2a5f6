// Measuring one row of stepmap-bench (measure.h).
#include "measure.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>

#include "reference/reference.h"
#include "render/alternate_frames.h"
#include "render/renderer.h"
#include "scene/density.h"

namespace stepmap::bench {

namespace {

double median(std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double msSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// What --deform applies to a model: its own glTF animation, else a twist.
DeformSettings benchDeform(const Mesh& mesh) {
    DeformSettings d;
    if (mesh.animation && !mesh.animation->animations.empty()) {
        d.kind = DeformKind::Animation;
        d.speed = 1.0f;
    } else {
        d.kind = DeformKind::Twist;
        d.amplitude = 0.8f;
        d.speed = 0.5f;
    }
    return d;
}

// The row's name for the method options.
std::string methodName(const cli::MethodChoice& m) {
    std::string name;
    if (m.multi > 0 || m.propagation == "multi") name += "/multi" + std::to_string(m.multi > 0 ? m.multi : 4);
    if (m.softmin >= 0.0f || m.propagation == "softmin") {
        char t[32];
        std::snprintf(t, sizeof t, "%g", m.softmin >= 0.0f ? m.softmin : 0.05f);
        name += std::string("/softmin") + t;
    }
    if (m.propagation == "fluence")
        name += "/fluence" +
                (m.fluenceTerms.empty() || m.fluenceTerms == "all" ? std::string() : "-" + m.fluenceTerms);
    if (!m.calibration.empty()) name += "/" + m.calibration;
    return name;
}

// The parts of frames a row's timed full frames split into.
struct Timed {
    std::vector<double> perPass[kPassCount];
    std::vector<double> wall, outside;
};

// What measuring one row works on.
struct RowRun {
    const Settings& set;
    const Scene& scene;
    Renderer& r;
    Row& row;
    std::string name; // "torus N=32": starts the error messages
};

// Runs W + K frames, `change` before each, none of them timing its passes; returns the K measured
// wall times. `requireAll`: every pass must have run (the forced frames). With `timed`, each of
// those frames is followed by one more (after `change` again) that times its passes: each pass's
// GPU ms go to perPass, the frame's wall time to timed->wall and its part outside the passes to
// timed->outside. The timestamps themselves cost lavapipe several ms a frame, so the frame times
// come from the untimed frames; taking the two kinds in turn keeps a slow spell of the machine from
// falling on one kind only.
Expected<std::vector<double>> runFrames(RowRun& run, const std::function<void()>& change, bool requireAll,
                                        Timed* timed = nullptr) {
    std::vector<double> wall;
    for (int i = 0; i < run.set.warmup + run.set.frames; ++i) {
        for (int kind = 0; kind < (timed ? 2 : 1); ++kind) {
            const bool timing = kind == 1;
            run.r.setPassTiming(timing);
            change();
            auto start = std::chrono::steady_clock::now();
            Status s = run.r.renderFrame();
            double ms = msSince(start);
            if (!s) return makeError(run.name + ": " + s.error().message);
            if (requireAll)
                for (const PassTiming& p : run.r.stats().passes)
                    if (!p.ran)
                        return makeError(
                            "pass " + p.name +
                            " did not run in a forced full frame: the measurement would be wrong");
            if (i < run.set.warmup) continue;
            if (!timing) {
                wall.push_back(ms);
                continue;
            }
            double inPasses = 0.0;
            for (const PassTiming& p : run.r.stats().passes)
                inPasses += p.gpuMs;
            timed->wall.push_back(ms);
            timed->outside.push_back(ms - inPasses);
            for (int c = 0; c < kPassCount; ++c)
                for (const PassTiming& p : run.r.stats().passes)
                    if (p.name == kPasses[c]) timed->perPass[c].push_back(p.gpuMs);
        }
    }
    return wall;
}

std::string ranPasses(const Renderer& r) {
    std::string ran;
    for (const PassTiming& p : r.stats().passes)
        if (p.ran) ran += (ran.empty() ? "" : "+") + p.name;
    return ran;
}

// (a) Full frames. setTransform with the unchanged transform touches the geometry-dependent
// parameters (view, light, medium), and voxelize reads `medium`, so every pass runs again.
// Deforming: the time moves on by 1/60 s instead, which re-runs deform and everything after it.
// The untimed frames give the frame times, the timed ones between them the passes' times.
Status measureFullFrames(RowRun& run, bool hasTimestamps) {
    Timed timed;
    auto full = runFrames(
        run,
        [&] {
            if (run.set.deform)
                run.r.setTime(run.r.time() + 1.0 / 60.0);
            else
                run.r.setTransform(run.scene.transform);
        },
        true, &timed);
    if (!full) return full.error();
    const std::vector<double>& frameMs = *full;
    const FrameStats& st = run.r.stats();
    Row& row = run.row;
    row.dims = st.grid.dims;
    row.triangles = st.triangles;
    row.litTriangles = st.litTriangles;
    row.drawTriangles = st.drawTriangles;
    row.drawPixels = st.drawPixels;
    row.solid = st.solidVoxels;
    row.surface = st.surfaceVoxels;
    row.sources = st.sourceVoxels;
    row.rounds = run.scene.propagation.fluence() ? st.fluenceCycles : st.propagationRounds;
    row.submits = st.submits;
    row.vertexLighting = st.vertexLighting;
    row.frameMs = median(frameMs);
    row.frameMin = *std::min_element(frameMs.begin(), frameMs.end());
    row.frameMax = *std::max_element(frameMs.begin(), frameMs.end());
    row.fps = 1000.0 / row.frameMs;
    if (!hasTimestamps) return {};
    row.outsideMs = median(timed.outside);
    row.timedFrameMs = median(timed.wall);
    for (int c = 0; c < kPassCount; ++c) {
        const std::vector<double>& ms = timed.perPass[c];
        if (ms.empty()) continue;
        row.passMs[c] = median(ms);
        row.passMinMs[c] = *std::min_element(ms.begin(), ms.end());
    }
    return {};
}

// The CPU reference on this very grid (same solid, cost and sources), before the static frames so
// the GPU's step map is the one the full frames computed. The baseline techniques have no grid.
Status measureDijkstra(RowRun& run) {
    if (!run.scene.technique.voxel()) return {};
    auto grid = run.r.readGrid();
    if (!grid) return makeError(run.name + ": reading the grid: " + grid.error().message);
    Row& row = run.row;
    std::vector<float> gpuW = grid->w;
    std::vector<double> dijkstraMs;
    for (int i = 0; i < run.set.dijkstraRuns; ++i) {
        auto t0 = std::chrono::steady_clock::now();
        reference::propagate(run.scene.propagation, *grid);
        dijkstraMs.push_back(msSince(t0));
    }
    row.dijkstraMs = median(dijkstraMs);
    if (row.passMs[kPropagateColumn] && row.dijkstraMs > 0)
        row.ratio = *row.passMs[kPropagateColumn] / row.dijkstraMs;
    const float cutoffDepth = run.scene.propagation.cutoffDepth();
    for (size_t i = 0; i < gpuW.size(); ++i) {
        float cpu = grid->w[i], gpu = gpuW[i];
        double d = cpu < cutoffDepth ? std::fabs(double(gpu) - cpu) / std::max(std::fabs(double(cpu)), 1e-6)
                                     : (gpu < cutoffDepth ? std::numeric_limits<double>::infinity() : 0.0);
        row.wMaxRelDiff = std::max(row.wMaxRelDiff, d);
    }
    if (row.wMaxRelDiff > 1e-4)
        std::fprintf(stderr,
                     "stepmap-bench: warning: %s: GPU step map differs from Dijkstra's (max relative %.3g)\n",
                     run.name.c_str(), row.wMaxRelDiff);
    return {};
}

// (b) the static steady state (nothing changes, the frame graph skips what it can), (c) only the
// view changes (an orbiting camera over a static object: draw + readback), (d) only the light
// moves (a static mesh: everything but voxelize reruns).
Status measurePartialFrames(RowRun& run) {
    Row& row = run.row;
    auto steady = runFrames(
        run, [] {}, false);
    if (!steady) return steady.error();
    row.steadyPasses = ranPasses(run.r);
    row.steadyMs = median(*steady);
    row.steadyFps = 1000.0 / row.steadyMs;

    auto view = runFrames(
        run, [&] { run.r.setCamera(run.scene.camera); }, false);
    if (!view) return view.error();
    row.viewPasses = ranPasses(run.r);
    row.viewMs = median(*view);
    row.viewFps = 1000.0 / row.viewMs;

    DirectionalLight moving = run.scene.light;
    int step = 0;
    auto lit = runFrames(
        run,
        [&] {
            float angle = 0.02f * float(++step);
            moving.direction =
                glm::normalize(run.scene.light.direction + glm::vec3(std::sin(angle), 0.0f, 0.0f) * 0.2f);
            run.r.setLight(moving);
        },
        false);
    if (!lit) return lit.error();
    row.lightPasses = ranPasses(run.r);
    row.lightMs = median(*lit);
    row.lightFps = 1000.0 / row.lightMs;
    return {};
}

// A renderer of the row's scene on each further device, its first frame rendered (it pays for the
// first use of its pipelines and buffers, as (a)'s does). Empty, after a warning, when one cannot
// be made and --devices was not given.
Expected<std::vector<std::unique_ptr<Renderer>>>
makeMoreRenderers(RowRun& run, const std::vector<gpu::Context*>& moreDevices, const RenderOptions& options) {
    std::vector<std::unique_ptr<Renderer>> more;
    for (gpu::Context* device : moreDevices) {
        auto another = Renderer::create(*device, run.scene, options);
        if (!another) {
            if (run.set.devicesGiven)
                return makeError(run.name + ", another device: " + another.error().message);
            // Without --devices, a row that does not fit a second time (device memory) keeps its
            // one-device figures.
            std::fprintf(stderr, "stepmap-bench: warning: %s: no alternate-frame timing: %s\n",
                         run.name.c_str(), another.error().message.c_str());
            return std::vector<std::unique_ptr<Renderer>>{};
        }
        if (Status s = (*another)->renderFrame(); !s)
            return makeError(run.name + ", another device: " + s.error().message);
        more.push_back(std::move(*another));
    }
    return more;
}

// The times at which the full frames, rendered by `turn` in turn, came back.
Expected<std::vector<double>> runTurns(RowRun& run, const std::vector<Renderer*>& turn) {
    auto frames = AlternateFrames::create(turn);
    if (!frames) return frames.error();
    const double start = run.r.time();
    const int total = run.set.warmup + run.set.frames;
    int submitted = 0;
    // Frame k sets, deforming, the time start + (k + 1) / 60 s, else the unchanged transform, so
    // that every pass runs again.
    auto submitNext = [&] {
        const int k = submitted++;
        (*frames)->submit([&run, start, k](Renderer& each) -> Status {
            if (run.set.deform)
                each.setTime(start + double(k + 1) / 60.0);
            else
                each.setTransform(run.scene.transform);
            return {};
        });
    };
    // Two frames queued per device, so that no device waits for another's frame to be collected
    // (the frames come back in order, as a viewer would show them).
    for (size_t i = 0; i < 2 * turn.size() && submitted < total; ++i)
        submitNext();
    std::vector<double> doneMs;
    auto t0 = std::chrono::steady_clock::now();
    while ((*frames)->inFlight() > 0) {
        auto frame = (*frames)->wait();
        if (!frame) return frame.error();
        if (!frame->status) return makeError(run.name + ": " + frame->status.error().message);
        for (const PassTiming& p : frame->stats.passes)
            if (!p.ran)
                return makeError(
                    "pass " + p.name +
                    " did not run in a forced full frame of alternate-frame rendering: the measurement would "
                    "be wrong");
        doneMs.push_back(msSince(t0));
        if (submitted < total) submitNext();
    }
    frames->reset(); // stops the threads before the renderers go
    return doneMs;
}

// (e) The full frames of (a) again, untimed, with alternate-frame rendering
// (render/alternate_frames.h): this renderer and one more on each further device take the frames
// in turn, each on a thread of its own, so one frame's passes run while the frame before it is
// drawn. Each frame is the one a single renderer would draw.
Status measureAlternateFrames(RowRun& run, const std::vector<gpu::Context*>& moreDevices,
                              const RenderOptions& options) {
    auto more = makeMoreRenderers(run, moreDevices, options);
    if (!more) return more.error();
    if (more->empty()) return {};
    std::vector<Renderer*> turn{&run.r};
    for (const auto& each : *more)
        turn.push_back(each.get());
    // Untimed, and lit by the scene's light (part (d) moved this renderer's), once for all frames.
    for (Renderer* each : turn) {
        each->setPassTiming(false);
        each->setLight(run.scene.light);
    }
    auto doneMs = runTurns(run, turn);
    if (!doneMs) return doneMs.error();
    // One frame's share of a whole turn (n frames, one per device), so that the uneven spacing of
    // frames finishing close together on different devices averages out within the turn.
    const size_t n = turn.size();
    const std::vector<double>& done = *doneMs;
    std::vector<double> perFrame;
    for (size_t k = std::max<size_t>(size_t(run.set.warmup), n); k < done.size(); ++k)
        perFrame.push_back((done[k] - done[k - n]) / double(n));
    if (perFrame.empty() && done.size() >= 2)
        perFrame.push_back((done.back() - done.front()) / double(done.size() - 1));
    run.row.afrDevices = int(n);
    if (!perFrame.empty()) {
        run.row.afrFrameMs = median(perFrame);
        run.row.afrFps = 1000.0 / *run.row.afrFrameMs;
    }
    return {};
}

} // namespace

Expected<Scene> benchScene(const Model& model, int res, const Settings& set) {
    Scene scene = model.scene ? *model.scene : defaultScene();
    if (!model.scene) {
        scene.mesh = model.mesh;
        scene.meshSource = model.source;
    }
    scene.resolution = res;
    if (!model.scene || set.size.given) scene.imageSize = set.size.size;
    if (Status ok = set.method.applyTo(scene); !ok) return ok.error();
    if (set.deform) scene.deform = benchDeform(scene.mesh);
    if (set.density == "core")
        scene.material.density = bakeCoreDensity(scene.mesh.bounds(), 32, CoreDensity{});
    if (set.density == "veins")
        scene.material.density = bakeVeinDensity(scene.mesh.bounds(), 32, VeinDensity{});
    return scene;
}

std::string rowName(const Model& model, const Settings& set) {
    const cli::DrawChoices& d = set.draw;
    return model.name + (set.density == "none" ? "" : "/" + set.density) + methodName(set.method) +
           (set.rgbTogether ? "/vec3" : "") +
           (d.vertexLighting == 1    ? "/vertex-lit"
            : d.vertexLighting == -1 ? "/auto-lit"
                                     : "") +
           (d.litMesh == 1    ? "/simplified"
            : d.litMesh == -1 ? "/auto-mesh"
                              : "") +
           (d.drawMesh == 1    ? "/draw-simplified"
            : d.drawMesh == -1 ? "/draw-auto"
                               : "");
}

Expected<Row> measure(gpu::Context& ctx, const std::vector<gpu::Context*>& moreDevices, const Model& model,
                      int res, const Settings& set) {
    auto scene = benchScene(model, res, set);
    if (!scene) return scene.error();
    const std::string name = model.name + " N=" + std::to_string(res);
    Row row;
    row.deform = deformKindName(scene->deform.kind);
    row.model = rowName(model, set);
    row.source = model.source;
    row.device = ctx.properties.deviceName;
    row.res = res;
    auto t0 = std::chrono::steady_clock::now();
    RenderOptions options;
    options.propagateRgbTogether = set.rgbTogether;
    set.draw.applyTo(options);
    auto created = Renderer::create(ctx, *scene, options);
    if (!created) return makeError(name + ": " + created.error().message);
    row.setupMs = msSince(t0);
    RowRun run{set, *scene, **created, row, name};

    // The first frame alone: it also pays for first use of every pipeline and buffer.
    t0 = std::chrono::steady_clock::now();
    if (Status s = run.r.renderFrame(); !s) return makeError(name + ": " + s.error().message);
    row.firstFrameMs = msSince(t0);
    if (Status s = measureFullFrames(run, ctx.hasTimestamps); !s) return s.error();
    if (Status s = measureDijkstra(run); !s) return s.error();
    if (Status s = measurePartialFrames(run); !s) return s.error();
    if (!moreDevices.empty()) {
        if (Status s = measureAlternateFrames(run, moreDevices, options); !s) return s.error();
    }
    return row;
}

} // namespace stepmap::bench
