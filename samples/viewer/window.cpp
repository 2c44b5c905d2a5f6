// The windowed viewer: GLFW window, Vulkan swapchain, the renderer's image blitted in, Dear ImGui on top.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>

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

// Dear ImGui on the window and the swapchain's render pass, its fonts uploaded.
Status setUpImGui(GLFWwindow* window, gpu::Context& ctx, const Swapchain& sc, VkRenderPass renderPass,
                  VkDescriptorPool& pool) {
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr; // no imgui.ini in the user's folder
    ImGui::StyleColorsDark();
    ImGui_ImplGlfw_InitForVulkan(window, true); // chains to the callbacks set before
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

// What the frame loop works with, and what it keeps from frame to frame.
struct FrameLoop {
    const Options& o;
    ViewerState& state;
    const std::vector<ScriptAction>& script;
    GLFWwindow* window;
    gpu::Context& ctx;
    Session& session;
    Swapchain& sc;
    FrameRecorder& recorder;
    ImageUpload& upload;
    VkSurfaceFormatKHR format;
    VkRenderPass renderPass;

    std::FILE* report = nullptr; // --soak-report

    Clock::time_point last = Clock::now(), lastResize = Clock::now();
    int frame = 0, shotCounter = 0, timed = 0;
    int scripted = -1; // the last frame whose script actions ran (a frame not presented is tried again)
    std::optional<Clock::time_point> restoreAt; // while minimised by the script: when to restore the window
    int minimised = 0;                          // times minimised
    double syncMs = 0.0, renderMs = 0.0;        // this frame's Session::sync and Session::frame
    double emaMs = 0.0, sumMs = 0.0;
    bool recreate = false;
    std::string lastError;
    Settings good = state.settings; // the last settings that worked
    int autoShotFrame = o.screenshot.empty() ? -1 : (o.frames > 0 ? o.frames - 1 : 5);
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
        w.lastResize = Clock::now();
    }
    if (w.frame > w.scripted) {
        if (Status applied = applyScript(w.script, w.frame, w.state); !applied) return applied;
        w.scripted = w.frame;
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
        w.restoreAt = Clock::now() + std::chrono::milliseconds(w.state.minimiseMs);
        w.state.minimiseMs = 0;
        ++w.minimised;
        return {};
    }
    // A new renderer image size only once the window has stopped changing size for a moment; until
    // then the old image is scaled into the window.
    glm::ivec2 imageSize = w.session.renderer() ? w.session.renderer()->imageSize() : glm::ivec2(fw, fh);
    if (glm::ivec2(w.sc.extent.width, w.sc.extent.height) != imageSize &&
        std::chrono::duration<double>(Clock::now() - w.lastResize).count() > 0.3)
        imageSize = {int(w.sc.extent.width), int(w.sc.extent.height)};
    auto syncStart = Clock::now();
    if (Status s = w.session.sync(w.state, imageSize); !s) {
        w.lastError = s.error().message;
        warn(w.lastError);
        w.state.settings = w.good; // back to what worked
        if (!(s = w.session.sync(w.state, imageSize))) return s;
    } else {
        w.good = w.state.settings;
    }
    auto now = Clock::now();
    double dt = std::chrono::duration<double>(now - w.last).count();
    w.last = now;
    if (w.frame > 0) {
        w.emaMs = w.emaMs == 0.0 ? dt * 1e3 : 0.9 * w.emaMs + 0.1 * dt * 1e3;
        if (w.frame > 5) {
            w.sumMs += dt * 1e3;
            ++w.timed;
        }
    }
    w.syncMs = std::chrono::duration<double, std::milli>(now - syncStart).count();
    Status rendered = w.session.frame(w.state, w.frame == 0 ? 0.0 : dt);
    w.renderMs = std::chrono::duration<double, std::milli>(Clock::now() - now).count();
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
    info.fps = w.emaMs > 0.0 ? 1000.0 / w.emaMs : 0.0;
    info.frameMs = w.emaMs;
    info.presentMode = presentModeName(w.sc.presentMode);
    info.device = w.ctx.properties.deviceName;
    info.error = w.lastError;
    const PanelSpan panel = drawPanel(w.state, w.session, info);
    ImGui::Render();
    // The next frames centre the object beside the panel where it is now.
    w.state.imageShift.x = framingShift(panel.left, panel.right, float(view.origin.x), float(view.size.x));

    bool shoot = w.state.screenshot || w.frame == w.autoShotFrame;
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
        std::string name = screenshotName(w.o, w.shotCounter);
        if (Status s = writeScreenshot(w.recorder, w.sc, name); !s) return s;
        std::fprintf(stderr, "stepmap-viewer: wrote %s (%ux%u)\n", name.c_str(), w.sc.extent.width,
                     w.sc.extent.height);
        w.state.screenshot = false;
        if (w.frame == w.autoShotFrame) w.state.quit = true;
    } else if (shoot && w.frame == w.autoShotFrame) {
        ++w.autoShotFrame; // the image was not presented (swapchain out of date): try the next frame
    }
    if (fr.presented && w.report) {
        const WindowSample window{w.sc.extent.width, w.sc.extent.height, presentModeName(w.sc.presentMode),
                                  w.minimised, gpu::countedHostAllocations()};
        writeSoakSample(w.report, w.frame, w.syncMs, w.renderMs, w.state, w.session, &window);
    }
    if (fr.presented) ++w.frame;
    if (w.o.frames > 0 && w.frame >= w.o.frames && w.autoShotFrame < w.frame) w.state.quit = true;
    return {};
}

// Frames until the window closes, Q / esc, or --frames; then the mean FPS on stderr.
int runFrameLoop(FrameLoop& w, const std::string& deviceLabel) {
    while (!glfwWindowShouldClose(w.window) && !w.state.quit) {
        glfwPollEvents();
        if (w.restoreAt) {
            if (Clock::now() < *w.restoreAt) {
                glfwWaitEventsTimeout(0.02);
                continue;
            }
            glfwShowWindow(w.window);
            glfwRestoreWindow(w.window);
            w.restoreAt.reset();
            continue; // the events of the window shown again first
        }
        int fw = 0, fh = 0;
        glfwGetFramebufferSize(w.window, &fw, &fh);
        if (fw == 0 || fh == 0) { // minimised: nothing to present to
            glfwWaitEventsTimeout(0.1);
            continue;
        }
        Status s = prepareFrame(w, fw, fh);
        if (s && !w.restoreAt) s = presentFrame(w);
        if (!s) return fail(s.error().message);
    }
    if (w.timed > 0)
        std::fprintf(stderr, "stepmap-viewer: %d frames, %.1f FPS (mean over frames 6-%d), N=%d, %s, %s\n",
                     w.frame, 1000.0 * w.timed / w.sumMs, w.frame, w.state.settings.resolution,
                     w.session.models()[size_t(w.state.settings.model)].name.c_str(), deviceLabel.c_str());
    return 0;
}

// The window's swapchain, the session on `contexts`, the input callbacks and Dear ImGui, then the
// frame loop; everything made here is destroyed before it returns.
int showWindow(const Options& o, ViewerState& state, std::vector<ModelEntry> models,
               const std::vector<ScriptAction>& script, GLFWwindow* window, gpu::Context& ctx,
               const std::vector<gpu::Context*>& contexts) {
    const std::string deviceLabel =
        std::string(ctx.properties.deviceName) +
        (o.devices > 1 ? ", " + std::to_string(o.devices) + " devices taking frames in turn" : "");
    auto format = chooseSurfaceFormat(ctx);
    if (!format) return fail(format.error().message);
    FrameRecorder recorder;
    ImageUpload upload;
    Swapchain sc;
    Session session(contexts, std::move(models));
    WindowInput input;
    input.state = &state;
    VkRenderPass renderPass = createPanelRenderPass(ctx, format->format);
    VkDescriptorPool imguiPool = VK_NULL_HANDLE;
    int fw = 0, fh = 0;
    glfwGetFramebufferSize(window, &fw, &fh);
    Status s = createSwapchain(ctx, sc, {uint32_t(std::max(fw, 1)), uint32_t(std::max(fh, 1))},
                               state.settings.vsync, *format, renderPass);
    if (s) s = createFrameRecorder(ctx, recorder);
    if (s) s = session.sync(state, {int(sc.extent.width), int(sc.extent.height)});
    int code = s ? 0 : fail(s.error().message);
    bool imguiUp = false;
    if (code == 0) {
        glfwSetWindowUserPointer(window, &input);
        glfwSetMouseButtonCallback(window, onMouseButton);
        glfwSetCursorPosCallback(window, onCursor);
        glfwSetScrollCallback(window, onScroll);
        glfwSetKeyCallback(window, onKey);
        imguiUp = true;
        if (Status up = setUpImGui(window, ctx, sc, renderPass, imguiPool); !up)
            code = fail(up.error().message);
    }
    if (code == 0) {
        FrameLoop loop{o, state, script, window, ctx, session, sc, recorder, upload, *format, renderPass};
        if (!o.soakReport.empty() && !(loop.report = std::fopen(o.soakReport.c_str(), "w")))
            code = fail("--soak-report " + o.soakReport + ": cannot write the file");
        if (code == 0) code = runFrameLoop(loop, deviceLabel);
        if (loop.report) std::fclose(loop.report);
    }
    vkDeviceWaitIdle(ctx.device);
    if (imguiUp) {
        ImGui_ImplVulkan_Shutdown();
        ImGui_ImplGlfw_Shutdown();
        ImGui::DestroyContext();
    }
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

} // namespace

int runWindowed(const Options& o, ViewerState& state, std::vector<ModelEntry> models,
                const std::vector<ScriptAction>& script) {
    if (!o.screenshot.empty()) {
        Status s = checkImagePath(o.screenshot);
        if (!s) return fail("--screenshot: " + s.error().message);
    }
    GLFWwindow* window = nullptr;
    if (int code = openWindow(o, window); code != 0) return code;
    uint32_t extCount = 0;
    const char** exts = glfwGetRequiredInstanceExtensions(&extCount);
    gpu::ContextOptions copt;
    copt.deviceSubstring = o.device;
    copt.validation = o.validation;
    copt.createSurface = [window](VkInstance instance, VkSurfaceKHR* surface) {
        return glfwCreateWindowSurface(instance, window, nullptr, surface);
    };
    auto ctxOr = gpu::createContext(copt, std::vector<const char*>(exts, exts + extCount), true);
    if (!ctxOr) {
        glfwDestroyWindow(window);
        glfwTerminate();
        return fail(ctxOr.error().message);
    }
    gpu::Context& ctx = **ctxOr;
    int code = 0;
    // --devices N > 1: N more contexts, each a device of its own (on lavapipe, its own threads),
    // rendering every N-th frame; their frames reach the window's device through host memory, and
    // the window's device only shows them. (Were it one of the N, showing another device's frame
    // would wait on its queue behind the frame it is rendering.)
    std::vector<gpu::Context*> contexts;
    if (o.devices == 1) contexts.push_back(&ctx);
    gpu::ContextOptions moreOptions = copt;
    moreOptions.createSurface = nullptr;
    for (int d = 0; code == 0 && o.devices > 1 && d < o.devices; ++d) {
        auto more = gpu::createContext(moreOptions);
        if (!more)
            code = fail("--devices " + std::to_string(o.devices) + ": device " + std::to_string(d + 1) + ": " +
                        more.error().message);
        else
            contexts.push_back(*more);
    }
    if (code == 0) code = showWindow(o, state, std::move(models), script, window, ctx, contexts);
    if (code == 0 && gpu::validationMessageCount() > 0)
        code =
            fail(std::to_string(gpu::validationMessageCount()) + " Vulkan validation message(s), see above");
    for (gpu::Context* c : contexts)
        if (c != &ctx) gpu::destroyContext(c);
    gpu::destroyContext(&ctx);
    glfwDestroyWindow(window);
    glfwTerminate();
    return code;
}

} // namespace stepmap::viewer
