// --headless: the same Session as the window, rendered offscreen to PNG frames.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "app.h"
#include "render/image_io.h"
#include "session.h"
#include "soak_report.h"
#include "viewer_log.h"

namespace stepmap::viewer {

namespace fs = std::filesystem;

namespace {

double msSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

} // namespace

int runHeadless(const Options& o, ViewerState& state, std::vector<ModelEntry> models,
                const std::vector<ScriptAction>& script) {
    std::error_code ec;
    fs::path out(o.outDir);
    if (fs::exists(out, ec) && !fs::is_directory(out, ec))
        return fail("--out " + o.outDir + ": exists and is not a folder");
    auto created = createRenderContexts(o, o.devices);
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
            if (state.devices > 0 && size_t(state.devices) != contexts.size()) {
                // "devices N": the frames before this one written, then N new contexts and a new
                // session on them for the same settings, as --devices N would start.
                while (s && session->inFlight() > 0) {
                    s = session->showOldest(state.settings);
                    if (s) s = writeShown();
                }
                if (!s) {
                    code = fail(s.error().message);
                    break;
                }
                const Session::Clock clock = session->clock();
                session.reset();
                destroyContexts();
                created = createRenderContexts(o, state.devices);
                if (!created) {
                    code = fail(created.error().message);
                    break;
                }
                contexts = std::move(*created);
                session = std::make_unique<Session>(contexts, models);
                session->setClock(clock);
                shownBase = i;
            }
            state.devices = 0;
            auto syncStart = std::chrono::steady_clock::now();
            s = session->sync(state, o.size);
            const double syncMs = msSince(syncStart);
            auto t0 = std::chrono::steady_clock::now();
            const Session::Clock frameClock = session->clock(); // before this frame's step
            if (s) s = session->frame(state, i == 0 ? 0.0 : o.dt);
            if (!s && s.error().kind == ErrorKind::OutOfMemory && contexts.size() == 1) {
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
            if (!s && anyDeviceLost(contexts) && recoveries < kMaxDeviceRecoveries && contexts.size() == 1) {
                // The device is gone with everything on it: a new context and renderer for the
                // same scene, and this frame again.
                std::fprintf(stderr, "stepmap-viewer: frame %d: %s; recreating the Vulkan context and the renderer\n",
                             i, s.error().message.c_str());
                ++recoveries;
                const int devices = int(contexts.size());
                session.reset();
                destroyContexts();
                created = createRenderContexts(o, devices);
                if (!created) {
                    code = fail("after a lost device: " + created.error().message);
                    break;
                }
                contexts = std::move(*created);
                session = std::make_unique<Session>(contexts, models);
                session->setClock(frameClock); // this frame again, from where it started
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
                         contexts.size() > 1
                             ? (", " + std::to_string(contexts.size()) + " devices in turn").c_str()
                             : "",
                         totalMs / o.frames, allMs / o.frames);
    }
    if (code == 0 && gpu::validationMessageCount() > 0)
        code =
            fail(std::to_string(gpu::validationMessageCount()) + " Vulkan validation message(s), see above");
    destroyContexts();
    return code;
}

} // namespace stepmap::viewer
