// --headless: the same Session as the window, rendered offscreen to PNG frames.
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "app.h"
#include "render/image_io.h"
#include "session.h"
#include "viewer_log.h"

namespace stepmap::viewer {

namespace fs = std::filesystem;

int runHeadless(const Options& o, ViewerState& state, std::vector<ModelEntry> models,
                const std::vector<ScriptAction>& script) {
    std::error_code ec;
    fs::path out(o.outDir);
    if (fs::exists(out, ec) && !fs::is_directory(out, ec))
        return fail("--out " + o.outDir + ": exists and is not a folder");
    gpu::ContextOptions copt;
    copt.deviceSubstring = o.device;
    copt.validation = o.validation;
    // One context per --devices, each a device of its own (on lavapipe, its own threads).
    std::vector<gpu::Context*> contexts;
    auto destroyContexts = [&contexts] {
        for (gpu::Context* c : contexts) gpu::destroyContext(c);
    };
    for (int d = 0; d < o.devices; ++d) {
        auto ctx = gpu::createContext(copt);
        if (!ctx) {
            destroyContexts();
            return fail(d == 0 ? ctx.error().message
                               : "--devices " + std::to_string(o.devices) + ": device " + std::to_string(d + 1) + ": " +
                                     ctx.error().message);
        }
        contexts.push_back(*ctx);
    }
    int code = 0;
    {
        Session session(contexts, std::move(models));
        Status s = session.sync(state, o.size);
        if (!s) code = fail(s.error().message);
        // The folder is made only once the scene renders, so a failed start leaves nothing behind.
        if (code == 0 && (fs::create_directories(out, ec), ec))
            code = fail("--out " + o.outDir + ": cannot create the folder: " + ec.message());
        double totalMs = 0.0;
        std::vector<float> rgba;
        const auto loopStart = std::chrono::steady_clock::now();
        int64_t written = -1; // the last frame written (with several devices they come a frame late)
        auto writeShown = [&]() -> Status {
            if (session.shownFrame() <= written) return {};
            written = session.shownFrame();
            Status st = session.renderer()->readImage(rgba);
            char name[32];
            std::snprintf(name, sizeof name, "frame_%04d.png", int(written));
            if (st) st = writeImage(out / name, rgba, o.size.x, o.size.y);
            if (!st) return makeError("frame " + std::to_string(written) + ": " + st.error().message);
            return {};
        };
        for (int i = 0; code == 0 && i < o.frames; ++i) {
            if (Status applied = applyScript(script, i, state); !applied) {
                code = fail(applied.error().message);
                break;
            }
            if (!(s = session.sync(state, o.size))) {
                code = fail("frame " + std::to_string(i) + ": " + s.error().message);
                break;
            }
            auto t0 = std::chrono::steady_clock::now();
            s = session.frame(state, i == 0 ? 0.0 : o.dt);
            totalMs +=
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
            if (!s) {
                code = fail("frame " + std::to_string(i) + ": " + s.error().message);
                break;
            }
            if (!(s = writeShown())) code = fail(s.error().message);
        }
        if (code == 0) {
            auto t0 = std::chrono::steady_clock::now();
            while (s && session.inFlight() > 0) {
                s = session.showOldest(state.settings);
                if (s) s = writeShown();
            }
            totalMs +=
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
            if (!s) code = fail(s.error().message);
        }
        // With several devices a frame renders while the last one's file is written, so the time
        // spent waiting for the renderers is less than a frame's rendering; the time in all says
        // how fast the frames came.
        const double allMs =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - loopStart).count();
        if (code == 0)
            std::fprintf(stderr,
                         "stepmap-viewer: wrote %d frames to %s (%dx%d, N=%d, %s%s), %.1f ms a frame rendering "
                         "(waited for), %.1f ms a frame in all\n",
                         o.frames, o.outDir.c_str(), o.size.x, o.size.y, state.settings.resolution,
                         session.models()[size_t(state.settings.model)].name.c_str(),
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
