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
    auto ctx = gpu::createContext(copt);
    if (!ctx) return fail(ctx.error().message);
    int code = 0;
    {
        Session session(**ctx, std::move(models));
        Status s = session.sync(state, o.size);
        if (!s) code = fail(s.error().message);
        // The folder is made only once the scene renders, so a failed start leaves nothing behind.
        if (code == 0 && (fs::create_directories(out, ec), ec))
            code = fail("--out " + o.outDir + ": cannot create the folder: " + ec.message());
        double totalMs = 0.0;
        std::vector<float> rgba;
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
            if (s) s = session.renderer()->readImage(rgba);
            char name[32];
            std::snprintf(name, sizeof name, "frame_%04d.png", i);
            if (s) s = writeImage(out / name, rgba, o.size.x, o.size.y);
            if (!s) code = fail("frame " + std::to_string(i) + ": " + s.error().message);
        }
        if (code == 0)
            std::fprintf(stderr, "stepmap-viewer: wrote %d frames to %s (%dx%d, N=%d, %s), %.1f ms a frame\n",
                         o.frames, o.outDir.c_str(), o.size.x, o.size.y, state.settings.resolution,
                         session.models()[size_t(state.settings.model)].name.c_str(), totalMs / o.frames);
    }
    if (code == 0 && gpu::validationMessageCount() > 0)
        code =
            fail(std::to_string(gpu::validationMessageCount()) + " Vulkan validation message(s), see above");
    gpu::destroyContext(*ctx);
    return code;
}

} // namespace stepmap::viewer
