// --headless: the same Session as the window, rendered offscreen to PNG frames.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "app.h"
#include "gpu/allocation.h"
#include "gpu/live_objects.h"
#include "render/image_io.h"
#include "session.h"
#include "viewer_log.h"

namespace stepmap::viewer {

namespace fs = std::filesystem;

namespace {

double msSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

const char* propagationName(PropagationMethod m) {
    switch (m) {
    case PropagationMethod::Softmin: return "softmin";
    case PropagationMethod::Multi: return "multi";
    case PropagationMethod::Fluence: return "fluence";
    default: return "exact";
    }
}

// One --soak-report line: the frame, its times, the scene as the settings have it, and what is alive.
void writeSoakSample(std::FILE* report, int frame, double syncMs, double frameMs, const ViewerState& state,
                     Session& session) {
    const Settings& s = state.settings;
    std::fprintf(report,
                 "{\"frame\": %d, \"sync_ms\": %.3f, \"frame_ms\": %.3f, \"model\": \"%s\", \"n\": %d, "
                 "\"propagation\": \"%s\", \"calibration\": \"%s\", \"density\": \"%s\", \"lights\": %zu, "
                 "\"deform\": \"%s\", \"rgb\": %s, \"validation\": %u, \"allocations\": %llu, \"usage\": %s}\n",
                 frame, syncMs, frameMs, session.models()[size_t(s.model)].name.c_str(), s.resolution,
                 propagationName(s.propagation), calibrationName(s.calibration), densityKindName(s.density.kind),
                 s.lights.size(), deformKindName(s.motion.deform.kind), s.rgb ? "true" : "false",
                 gpu::validationMessageCount(), static_cast<unsigned long long>(gpu::allocationCount()),
                 gpu::usageJson(gpu::liveObjects(), gpu::memoryBudget(session.rendererContext()), gpu::processUsage())
                     .c_str());
    std::fflush(report);
}

// One context per --devices, each a device of its own (on lavapipe, its own threads).
Expected<std::vector<gpu::Context*>> createContexts(const Options& o) {
    gpu::ContextOptions copt;
    copt.deviceSubstring = o.device;
    copt.validation = o.validation;
    std::vector<gpu::Context*> contexts;
    for (int d = 0; d < o.devices; ++d) {
        auto ctx = gpu::createContext(copt);
        if (!ctx) {
            for (gpu::Context* c : contexts) gpu::destroyContext(c);
            return makeError(d == 0 ? ctx.error().message
                                    : "--devices " + std::to_string(o.devices) + ": device " + std::to_string(d + 1) +
                                          ": " + ctx.error().message);
        }
        contexts.push_back(*ctx);
    }
    return contexts;
}

bool anyLost(const std::vector<gpu::Context*>& contexts) {
    for (const gpu::Context* c : contexts)
        if (gpu::deviceLost(*c)) return true;
    return false;
}

// How many times in a row a lost device is recreated before the run gives up.
constexpr int kMaxRecoveries = 3;

} // namespace

int runHeadless(const Options& o, ViewerState& state, std::vector<ModelEntry> models,
                const std::vector<ScriptAction>& script) {
    std::error_code ec;
    fs::path out(o.outDir);
    if (fs::exists(out, ec) && !fs::is_directory(out, ec))
        return fail("--out " + o.outDir + ": exists and is not a folder");
    auto created = createContexts(o);
    if (!created) return fail(created.error().message);
    std::vector<gpu::Context*> contexts = std::move(*created);
    auto destroyContexts = [&contexts] {
        for (gpu::Context* c : contexts) gpu::destroyContext(c);
        contexts.clear();
    };
    int code = 0;
    {
        auto session = std::make_unique<Session>(contexts, models);
        Status s = session->sync(state, o.size);
        if (!s) code = fail(s.error().message);
        // The folder is made only once the scene renders, so a failed start leaves nothing behind.
        if (code == 0 && (fs::create_directories(out, ec), ec))
            code = fail("--out " + o.outDir + ": cannot create the folder: " + ec.message());
        std::FILE* report = nullptr;
        if (code == 0 && !o.soakReport.empty() && !(report = std::fopen(o.soakReport.c_str(), "w")))
            code = fail("--soak-report " + o.soakReport + ": cannot write the file");
        double totalMs = 0.0;
        std::vector<float> rgba;
        const auto loopStart = std::chrono::steady_clock::now();
        int64_t written = -1; // the last frame written (with several devices they come a frame late)
        int64_t shownBase = 0; // frames before the session now running (a lost device starts a new one)
        auto writeShown = [&]() -> Status {
            if (shownBase + session->shownFrame() <= written) return {};
            written = shownBase + session->shownFrame();
            Status st = session->renderer()->readImage(rgba);
            char name[32];
            std::snprintf(name, sizeof name, "frame_%04d.png", int(written));
            if (st) st = writeImage(out / name, rgba, o.size.x, o.size.y);
            if (!st) return makeError("frame " + std::to_string(written) + ": " + st.error().message);
            return {};
        };
        int recoveries = 0;
        Settings good = state.settings; // what the last frame was drawn with
        bool retry = false; // frame i again, on a new context: its script actions ran already
        for (int i = 0; code == 0 && i < o.frames; ++i) {
            Status applied = retry ? Status{} : applyScript(script, i, state);
            retry = false;
            if (!applied) {
                code = fail(applied.error().message);
                break;
            }
            auto syncStart = std::chrono::steady_clock::now();
            s = session->sync(state, o.size);
            const double syncMs = msSince(syncStart);
            auto t0 = std::chrono::steady_clock::now();
            if (s) s = session->frame(state, i == 0 ? 0.0 : o.dt);
            if (!s && s.error().kind == ErrorKind::OutOfMemory && o.devices == 1) {
                // An allocation failed while the scene grew (a new renderer, a pipeline for more
                // lights): the renderer that drew the last frame is intact. Back to the settings it
                // drew, and this frame with them.
                std::fprintf(stderr, "stepmap-viewer: frame %d: %s; keeping the previous scene\n", i,
                             s.error().message.c_str());
                state.settings = good;
                s = session->sync(state, o.size);
                if (s) s = session->frame(state, i == 0 ? 0.0 : o.dt);
            }
            const double frameMs = msSince(t0);
            totalMs += frameMs;
            if (!s && anyLost(contexts) && recoveries < kMaxRecoveries && o.devices == 1) {
                // The device is gone with everything on it: a new context and renderer for the
                // same scene, and this frame again.
                std::fprintf(stderr, "stepmap-viewer: frame %d: %s; recreating the Vulkan context and the renderer\n",
                             i, s.error().message.c_str());
                ++recoveries;
                session.reset();
                destroyContexts();
                created = createContexts(o);
                if (!created) {
                    code = fail("after a lost device: " + created.error().message);
                    break;
                }
                contexts = std::move(*created);
                session = std::make_unique<Session>(contexts, models);
                shownBase = i;
                retry = true;
                --i;
                continue;
            }
            if (!s) {
                code = fail("frame " + std::to_string(i) + ": " + s.error().message);
                break;
            }
            recoveries = 0;
            good = state.settings;
            if (!(s = writeShown())) code = fail(s.error().message);
            if (code == 0 && report) writeSoakSample(report, i, syncMs, frameMs, state, *session);
        }
        if (report) std::fclose(report);
        if (code == 0) {
            auto t0 = std::chrono::steady_clock::now();
            while (s && session->inFlight() > 0) {
                s = session->showOldest(state.settings);
                if (s) s = writeShown();
            }
            totalMs += msSince(t0);
            if (!s) code = fail(s.error().message);
        }
        // With several devices a frame renders while the last one's file is written, so the time
        // spent waiting for the renderers is less than a frame's rendering; the time in all says
        // how fast the frames came.
        const double allMs = msSince(loopStart);
        if (code == 0)
            std::fprintf(stderr,
                         "stepmap-viewer: wrote %d frames to %s (%dx%d, N=%d, %s%s), %.1f ms a frame rendering "
                         "(waited for), %.1f ms a frame in all\n",
                         o.frames, o.outDir.c_str(), o.size.x, o.size.y, state.settings.resolution,
                         session->models()[size_t(state.settings.model)].name.c_str(),
                         o.devices > 1 ? (", " + std::to_string(o.devices) + " devices in turn").c_str() : "",
                         totalMs / o.frames, allMs / o.frames);
    }
    if (code == 0 && gpu::validationMessageCount() > 0)
        code =
            fail(std::to_string(gpu::validationMessageCount()) + " Vulkan validation message(s), see above");
    destroyContexts();
    return code;
}

} // namespace stepmap::viewer
