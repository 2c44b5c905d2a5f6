// The windowed viewer: GLFW window, Vulkan swapchain, the renderer's image blitted in, Dear ImGui on top.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <utility>

#define GLFW_INCLUDE_NONE
#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_vulkan.h>

#include "app.h"
#include "frame_record.h"
#include "gpu/live_objects.h"
#include "gpu/resources.h"
#include "gpu/vk_check.h"
#include "overlay.h"
#include "panel.h"
#include "render/image_io.h"
#include "session.h"
#include "soak_report.h"
#include "swapchain.h"
#include "viewer_log.h"

namespace stepmap::viewer {

namespace {

std::string gGlfwError;

void glfwError(int, const char* description) {
    gGlfwError = description ? description : "unknown GLFW error";
}

// Input state the GLFW callbacks share (through the window's user pointer).
struct WindowInput {
    ViewerState* state = nullptr;
    bool dragging = false;
    bool lightDrag = false;
    double lastX = 0.0, lastY = 0.0;
};

void onMouseButton(GLFWwindow* window, int button, int action, int mods) {
    auto* in = static_cast<WindowInput*>(glfwGetWindowUserPointer(window));
    if (action == GLFW_PRESS && ImGui::GetIO().WantCaptureMouse) return;
    if (button != GLFW_MOUSE_BUTTON_LEFT && button != GLFW_MOUSE_BUTTON_RIGHT) return;
    in->dragging = action == GLFW_PRESS;
    in->lightDrag = button == GLFW_MOUSE_BUTTON_RIGHT || (mods & GLFW_MOD_SHIFT);
    glfwGetCursorPos(window, &in->lastX, &in->lastY);
}

void onCursor(GLFWwindow* window, double x, double y) {
    auto* in = static_cast<WindowInput*>(glfwGetWindowUserPointer(window));
    if (in->dragging) handleDrag(*in->state, float(x - in->lastX), float(y - in->lastY), in->lightDrag);
    in->lastX = x;
    in->lastY = y;
}

void onScroll(GLFWwindow* window, double, double dy) {
    auto* in = static_cast<WindowInput*>(glfwGetWindowUserPointer(window));
    if (!ImGui::GetIO().WantCaptureMouse) handleScroll(*in->state, float(dy));
}

void onKey(GLFWwindow* window, int key, int, int action, int) {
    auto* in = static_cast<WindowInput*>(glfwGetWindowUserPointer(window));
    if (action != GLFW_PRESS || ImGui::GetIO().WantCaptureKeyboard) return;
    int k = 0;
    if (key == GLFW_KEY_ESCAPE)
        k = 27;
    else if (key == GLFW_KEY_TAB)
        k = '\t';
    else if (key == GLFW_KEY_SPACE)
        k = ' ';
    else if (key == GLFW_KEY_PERIOD)
        k = '.';
    else if (key == GLFW_KEY_LEFT_BRACKET)
        k = '[';
    else if (key == GLFW_KEY_RIGHT_BRACKET)
        k = ']';
    else if ((key >= GLFW_KEY_A && key <= GLFW_KEY_Z) || (key >= GLFW_KEY_0 && key <= GLFW_KEY_9))
        k = key; // ASCII
    if (k) handleKey(*in->state, k);
}

void checkVk(VkResult r) {
    if (r != VK_SUCCESS) gpu::vkCheckFailed("ImGui Vulkan backend", __FILE__, __LINE__, r);
}

std::string screenshotName(const Options& o, int& counter) {
    if (!o.screenshot.empty()) return o.screenshot;
    for (;; ++counter) {
        std::string name = "stepmap-viewer-" + std::to_string(counter) + ".png";
        std::error_code ec;
        if (!std::filesystem::exists(name, ec)) return name;
    }
}

// Opens the window (o.size), or says in one line why there is none.
int openWindow(const Options& o, GLFWwindow*& window) {
    glfwSetErrorCallback(glfwError);
    if (!glfwInit())
        return fail("cannot open a window: " + gGlfwError +
                    " (is $DISPLAY set? use --headless to render without one)");
    if (!glfwVulkanSupported()) {
        glfwTerminate();
        return fail("cannot open a window: GLFW found no Vulkan loader with window-system support");
    }
    glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
    window = glfwCreateWindow(o.size.x, o.size.y, "stepmap viewer", nullptr, nullptr);
    if (!window) {
        std::string why = gGlfwError;
        glfwTerminate();
        return fail("cannot open a window: " + why);
    }
    return 0;
}

// Dear ImGui's Vulkan backend on `ctx` and the swapchain's render pass, its fonts uploaded (its
// context and GLFW backend are made once for the window, in runWindowed).
Status setUpImGuiVulkan(gpu::Context& ctx, const Swapchain& sc, VkRenderPass renderPass, VkDescriptorPool& pool) {
    VkDescriptorPoolSize poolSize{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 16};
    VkDescriptorPoolCreateInfo pi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    pi.flags = VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT;
    pi.maxSets = 16;
    pi.poolSizeCount = 1;
    pi.pPoolSizes = &poolSize;
    VK_CHECK(vkCreateDescriptorPool(ctx.device, &pi, nullptr, &pool));
    gpu::countCreated(gpu::ObjectKind::DescriptorPool);
    ImGui_ImplVulkan_InitInfo ii{};
    ii.Instance = ctx.instance;
    ii.PhysicalDevice = ctx.physicalDevice;
    ii.Device = ctx.device;
    ii.QueueFamily = ctx.queueFamily;
    ii.Queue = ctx.queue;
    ii.DescriptorPool = pool;
    ii.MinImageCount = sc.minImageCount;
    ii.ImageCount = uint32_t(sc.images.size());
    ii.MSAASamples = VK_SAMPLE_COUNT_1_BIT;
    ii.CheckVkResultFn = checkVk;
    ii.Allocator = gpu::countingHostCallbacks(); // its objects counted (the soak report's imgui_driver_allocations)
    ImGui_ImplVulkan_Init(&ii, renderPass);
    Status s = gpu::submitAndWait(ctx, [](VkCommandBuffer cmd) { ImGui_ImplVulkan_CreateFontsTexture(cmd); });
    ImGui_ImplVulkan_DestroyFontUploadObjects();
    return s;
}

using Clock = std::chrono::steady_clock;

// What the frame loop keeps from frame to frame, and keeps when a lost device makes it start again
// on a new context: the frame count, the script's progress, the frame times, the soak report.
struct Progress {
    Clock::time_point last = Clock::now(), lastResize = Clock::now();
    int frame = 0, shotCounter = 0, timed = 0;
    int scripted = -1; // the last frame whose script actions ran (a frame not presented is tried again)
    std::optional<Clock::time_point> restoreAt; // while minimised by the script: when to restore the window
    int minimised = 0;                          // times minimised
    double syncMs = 0.0, renderMs = 0.0;        // this frame's Session::sync and Session::frame
    double emaMs = 0.0, sumMs = 0.0;
    std::string lastError;
    Settings good;      // the last settings that worked
    int autoShotFrame;  // the frame --screenshot (or --frames) takes its screenshot at; -1: none
    std::FILE* report = nullptr; // --soak-report
    std::optional<Session::Clock> clock; // the motion's clock when the last session ended
    int recoveries = 0;                  // lost devices recreated since the last frame presented
    int devices = 1;                     // the devices the frames render on (--devices, "devices N")
};

// What the frame loop works with on one context.
struct FrameLoop {
    const Options& o;
    ViewerState& state;
    const std::vector<ScriptAction>& script;
    GLFWwindow* window;
    gpu::Context& ctx;
    const std::vector<gpu::Context*>& contexts; // the session's: ctx itself, or the --devices N others
    Session& session;
    Swapchain& sc;
    FrameRecorder& recorder;
    ImageUpload& upload;
    VkSurfaceFormatKHR format;
    VkRenderPass renderPass;
    Progress& p;
    bool recreate = false;    // the swapchain is out of date
    bool newDevices = false;  // "devices N" asked for another count: p.devices holds it
};

// The swapchain to the window's size, the script's input for this frame, the session in line with
// the settings (back to the last ones that worked when they fail), and the frame rendered.
Status prepareFrame(FrameLoop& w, int fw, int fh) {
    if (w.recreate || w.sc.extent.width != uint32_t(fw) || w.sc.extent.height != uint32_t(fh) ||
        w.sc.vsync != w.state.settings.vsync) {
        if (Status s = createSwapchain(w.ctx, w.sc, {uint32_t(fw), uint32_t(fh)}, w.state.settings.vsync,
                                       w.format, w.renderPass);
            !s)
            return s;
        ImGui_ImplVulkan_SetMinImageCount(w.sc.minImageCount);
        w.recreate = false;
        w.p.lastResize = Clock::now();
    }
    if (w.p.frame > w.p.scripted) {
        if (Status applied = applyScript(w.script, w.p.frame, w.state); !applied) return applied;
        w.p.scripted = w.p.frame;
    }
    if (w.state.devices > 0) {
        // "devices N" (the script or the panel): runWindowed makes N new devices and a new session
        // on them for the same settings, and this frame renders there.
        const int n = std::exchange(w.state.devices, 0);
        if (n != w.p.devices) {
            w.p.devices = n;
            w.newDevices = true;
            return {};
        }
    }
    if (w.state.resize.x > 0) {
        glfwSetWindowSize(w.window, w.state.resize.x, w.state.resize.y);
        w.state.resize = glm::ivec2(0);
    }
    if (w.state.minimiseMs > 0) {
        // Iconified and unmapped, as a window manager unmaps an iconified window (under Xvfb there
        // is no window manager to do it): nothing is drawn or presented until runFrameLoop restores it.
        glfwIconifyWindow(w.window);
        glfwHideWindow(w.window);
        w.p.restoreAt = Clock::now() + std::chrono::milliseconds(w.state.minimiseMs);
        w.state.minimiseMs = 0;
        ++w.p.minimised;
        return {};
    }
    // A new renderer image size only once the window has stopped changing size for a moment; until
    // then the old image is scaled into the window.
    glm::ivec2 imageSize = w.session.renderer() ? w.session.renderer()->imageSize() : glm::ivec2(fw, fh);
    if (glm::ivec2(w.sc.extent.width, w.sc.extent.height) != imageSize &&
        std::chrono::duration<double>(Clock::now() - w.p.lastResize).count() > 0.3)
        imageSize = {int(w.sc.extent.width), int(w.sc.extent.height)};
    auto syncStart = Clock::now();
    if (Status s = w.session.sync(w.state, imageSize); !s) {
        w.p.lastError = s.error().message;
        warn(w.p.lastError);
        w.state.settings = w.p.good; // back to what worked
        if (!(s = w.session.sync(w.state, imageSize))) return s;
    } else {
        w.p.good = w.state.settings;
    }
    auto now = Clock::now();
    double dt = std::chrono::duration<double>(now - w.p.last).count();
    w.p.last = now;
    if (w.p.frame > 0) {
        w.p.emaMs = w.p.emaMs == 0.0 ? dt * 1e3 : 0.9 * w.p.emaMs + 0.1 * dt * 1e3;
        if (w.p.frame > 5) {
            w.p.sumMs += dt * 1e3;
            ++w.p.timed;
        }
    }
    w.p.syncMs = std::chrono::duration<double, std::milli>(now - syncStart).count();
    Status rendered = w.session.frame(w.state, w.p.frame == 0 ? 0.0 : dt);
    w.p.renderMs = std::chrono::duration<double, std::milli>(Clock::now() - now).count();
    return rendered;
}

// The panel and the overlay drawn over the frame, the whole presented, and the screenshot written
// when one was asked for.
Status presentFrame(FrameLoop& w) {
    ImGui_ImplVulkan_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    ViewRect view =
        fitImage(w.session.renderer()->imageSize(), {int(w.sc.extent.width), int(w.sc.extent.height)});
    drawDebugOverlay(ImGui::GetBackgroundDrawList(), w.session, w.state, view);
    PanelInfo info;
    info.fps = w.p.emaMs > 0.0 ? 1000.0 / w.p.emaMs : 0.0;
    info.frameMs = w.p.emaMs;
    info.presentMode = presentModeName(w.sc.presentMode);
    info.device = w.ctx.properties.deviceName;
    info.error = w.p.lastError;
    const PanelSpan panel = drawPanel(w.state, w.session, info);
    ImGui::Render();
    // The next frames centre the object beside the panel where it is now.
    w.state.imageShift.x = framingShift(panel.left, panel.right, float(view.origin.x), float(view.size.x));

    bool shoot = w.state.screenshot || w.p.frame == w.p.autoShotFrame;
    if (shoot && !w.sc.canReadBack) {
        warn("this swapchain's images cannot be read back; no screenshot");
        shoot = false;
    }
    // A frame from another device: its pixels to the window's device first.
    const ImageUpload* fromElsewhere = nullptr;
    if (&w.session.rendererContext() != &w.ctx) {
        if (Status s = stageImage(w.ctx, w.upload, *w.session.renderer()); !s) return s;
        fromElsewhere = &w.upload;
    }
    FrameResult fr =
        recordAndPresent(w.ctx, w.recorder, w.sc, w.renderPass, *w.session.renderer(), fromElsewhere, view,
                         w.session.scene().background, ImGui::GetDrawData(), shoot);
    if (!fr.status) return fr.status;
    w.recreate = fr.swapchainStale;
    if (shoot && fr.presented) {
        std::string name = screenshotName(w.o, w.p.shotCounter);
        if (Status s = writeScreenshot(w.recorder, w.sc, name); !s) return s;
        std::fprintf(stderr, "stepmap-viewer: wrote %s (%ux%u)\n", name.c_str(), w.sc.extent.width,
                     w.sc.extent.height);
        w.state.screenshot = false;
        if (w.p.frame == w.p.autoShotFrame) w.state.quit = true;
    } else if (shoot && w.p.frame == w.p.autoShotFrame) {
        ++w.p.autoShotFrame; // the image was not presented (swapchain out of date): try the next frame
    }
    if (fr.presented && w.p.report) {
        const WindowSample window{w.sc.extent.width, w.sc.extent.height, presentModeName(w.sc.presentMode),
                                  w.p.minimised, gpu::countedHostAllocations()};
        writeSoakSample(w.p.report, w.p.frame, w.p.syncMs, w.p.renderMs, w.state, w.session, &window);
    }
    if (fr.presented) ++w.p.frame;
    if (w.o.frames > 0 && w.p.frame >= w.o.frames && w.p.autoShotFrame < w.p.frame) w.state.quit = true;
    return {};
}

// runFrameLoop's and showWindow's result when a device was lost, or when the frames are to render
// on another number of devices: runWindowed makes new contexts and starts again.
constexpr int kDeviceLost = -1;
constexpr int kNewDevices = -2;

// Frames until the window closes, Q / esc, or --frames; then the mean FPS on stderr. A lost device
// is one line and kDeviceLost.
int runFrameLoop(FrameLoop& w, const std::string& deviceLabel) {
    while (!glfwWindowShouldClose(w.window) && !w.state.quit) {
        glfwPollEvents();
        if (w.p.restoreAt) {
            if (Clock::now() < *w.p.restoreAt) {
                glfwWaitEventsTimeout(0.02);
                continue;
            }
            glfwShowWindow(w.window);
            glfwRestoreWindow(w.window);
            w.p.restoreAt.reset();
            continue; // the events of the window shown again first
        }
        int fw = 0, fh = 0;
        glfwGetFramebufferSize(w.window, &fw, &fh);
        if (fw == 0 || fh == 0) { // minimised: nothing to present to
            glfwWaitEventsTimeout(0.1);
            continue;
        }
        Status s = prepareFrame(w, fw, fh);
        if (s && w.newDevices) return kNewDevices;
        if (s && !w.p.restoreAt) s = presentFrame(w);
        if (!s && (gpu::deviceLost(w.ctx) || anyDeviceLost(w.contexts))) {
            std::fprintf(stderr, "stepmap-viewer: frame %d: %s; recreating the Vulkan context and the renderer\n",
                         w.p.frame, s.error().message.c_str());
            return kDeviceLost;
        }
        if (!s) return fail(s.error().message);
        w.p.recoveries = 0;
    }
    if (w.p.timed > 0)
        std::fprintf(stderr, "stepmap-viewer: %d frames, %.1f FPS (mean over frames 6-%d), N=%d, %s, %s\n",
                     w.p.frame, 1000.0 * w.p.timed / w.p.sumMs, w.p.frame, w.state.settings.resolution,
                     w.session.models()[size_t(w.state.settings.model)].name.c_str(), deviceLabel.c_str());
    return 0;
}

// The window's swapchain, the session on `contexts` and Dear ImGui's Vulkan backend, then the
// frame loop; everything made here is destroyed before it returns. kDeviceLost when a device was
// lost.
int showWindow(const Options& o, ViewerState& state, std::vector<ModelEntry> models,
               const std::vector<ScriptAction>& script, GLFWwindow* window, gpu::Context& ctx,
               const std::vector<gpu::Context*>& contexts, Progress& progress) {
    const std::string deviceLabel =
        std::string(ctx.properties.deviceName) +
        (progress.devices > 1 ? ", " + std::to_string(progress.devices) + " devices taking frames in turn" : "");
    auto format = chooseSurfaceFormat(ctx);
    if (!format) return fail(format.error().message);
    FrameRecorder recorder;
    ImageUpload upload;
    Swapchain sc;
    Session session(contexts, std::move(models));
    if (progress.clock) session.setClock(*progress.clock); // on new devices: where the motion was
    VkRenderPass renderPass = createPanelRenderPass(ctx, format->format);
    VkDescriptorPool imguiPool = VK_NULL_HANDLE;
    int fw = 0, fh = 0;
    glfwGetFramebufferSize(window, &fw, &fh);
    Status s = createSwapchain(ctx, sc, {uint32_t(std::max(fw, 1)), uint32_t(std::max(fh, 1))},
                               state.settings.vsync, *format, renderPass);
    if (s) s = createFrameRecorder(ctx, recorder);
    if (s) s = session.sync(state, {int(sc.extent.width), int(sc.extent.height)});
    bool imguiUp = false;
    if (s) {
        imguiUp = true;
        s = setUpImGuiVulkan(ctx, sc, renderPass, imguiPool);
    }
    int code = 0;
    if (!s && (gpu::deviceLost(ctx) || anyDeviceLost(contexts))) {
        std::fprintf(stderr, "stepmap-viewer: %s; recreating the Vulkan context and the renderer\n",
                     s.error().message.c_str());
        code = kDeviceLost;
    } else if (!s) {
        code = fail(s.error().message);
    }
    if (code == 0) {
        FrameLoop loop{o, state, script, window, ctx, contexts, session, sc, recorder, upload, *format, renderPass,
                       progress};
        code = runFrameLoop(loop, deviceLabel);
    }
    progress.clock = session.clock();
    vkDeviceWaitIdle(ctx.device);
    if (imguiUp) ImGui_ImplVulkan_Shutdown();
    if (imguiPool) {
        vkDestroyDescriptorPool(ctx.device, imguiPool, nullptr);
        gpu::countDestroyed(gpu::ObjectKind::DescriptorPool);
    }
    destroyFrameRecorder(ctx, recorder);
    destroyImageUpload(ctx, upload);
    destroySwapchain(ctx, sc);
    vkDestroyRenderPass(ctx.device, renderPass, nullptr);
    gpu::countDestroyed(gpu::ObjectKind::RenderPass);
    return code;
}

// The window's context (with its surface) and, with `devices` > 1 (--devices N, "devices N"), N
// more contexts, each a device of its own (on lavapipe, its own threads), rendering every N-th
// frame; their frames reach the window's device through host memory, and the window's device only
// shows them. (Were it one of the N, showing another device's frame would wait on its queue behind
// the frame it is rendering.)
int createWindowContexts(const Options& o, int devices, GLFWwindow* window, gpu::Context*& ctx,
                         std::vector<gpu::Context*>& contexts) {
    uint32_t extCount = 0;
    const char** exts = glfwGetRequiredInstanceExtensions(&extCount);
    gpu::ContextOptions copt;
    copt.deviceSubstring = o.device;
    copt.validation = o.validation;
    copt.createSurface = [window](VkInstance instance, VkSurfaceKHR* surface) {
        return glfwCreateWindowSurface(instance, window, nullptr, surface);
    };
    auto made = gpu::createContext(copt, std::vector<const char*>(exts, exts + extCount), true);
    if (!made) return fail(made.error().message);
    ctx = *made;
    if (devices == 1) {
        contexts.push_back(ctx);
        return 0;
    }
    auto more = createRenderContexts(o, devices);
    if (!more) return fail(more.error().message);
    contexts = std::move(*more);
    return 0;
}

void destroyWindowContexts(gpu::Context*& ctx, std::vector<gpu::Context*>& contexts) {
    for (gpu::Context* c : contexts)
        if (c != ctx) gpu::destroyContext(c);
    contexts.clear();
    if (ctx) gpu::destroyContext(ctx);
    ctx = nullptr;
}

} // namespace

int runWindowed(const Options& o, ViewerState& state, std::vector<ModelEntry> models,
                const std::vector<ScriptAction>& script) {
    if (!o.screenshot.empty()) {
        Status s = checkImagePath(o.screenshot);
        if (!s) return fail("--screenshot: " + s.error().message);
    }
    Progress progress;
    progress.good = state.settings;
    progress.devices = o.devices;
    progress.autoShotFrame = o.screenshot.empty() ? -1 : (o.frames > 0 ? o.frames - 1 : 5);
    if (!o.soakReport.empty() && !(progress.report = std::fopen(o.soakReport.c_str(), "w")))
        return fail("--soak-report " + o.soakReport + ": cannot write the file");
    GLFWwindow* window = nullptr;
    int code = openWindow(o, window);
    if (code == 0) {
        // The input callbacks, then Dear ImGui's context and GLFW backend (which chains to them),
        // once for the window; its Vulkan backend is made on each context (showWindow).
        WindowInput input;
        input.state = &state;
        glfwSetWindowUserPointer(window, &input);
        glfwSetMouseButtonCallback(window, onMouseButton);
        glfwSetCursorPosCallback(window, onCursor);
        glfwSetScrollCallback(window, onScroll);
        glfwSetKeyCallback(window, onKey);
        IMGUI_CHECKVERSION();
        ImGui::CreateContext();
        ImGui::GetIO().IniFilename = nullptr; // no imgui.ini in the user's folder
        ImGui::StyleColorsDark();
        ImGui_ImplGlfw_InitForVulkan(window, true);
        for (;;) {
            gpu::Context* ctx = nullptr;
            std::vector<gpu::Context*> contexts;
            code = createWindowContexts(o, progress.devices, window, ctx, contexts);
            if (code == 0) code = showWindow(o, state, models, script, window, *ctx, contexts, progress);
            destroyWindowContexts(ctx, contexts);
            if (code == kNewDevices) continue;
            if (code != kDeviceLost) break;
            if (++progress.recoveries > kMaxDeviceRecoveries) {
                code = fail("the device was lost " + std::to_string(kMaxDeviceRecoveries + 1) + " times in a row");
                break;
            }
        }
        ImGui_ImplGlfw_Shutdown();
        ImGui::DestroyContext();
        glfwDestroyWindow(window);
        glfwTerminate();
    }
    if (progress.report) std::fclose(progress.report);
    if (code == 0 && gpu::validationMessageCount() > 0)
        code =
            fail(std::to_string(gpu::validationMessageCount()) + " Vulkan validation message(s), see above");
    return code;
}

} // namespace stepmap::viewer
