// The windowed viewer: GLFW window, Vulkan swapchain, the renderer's image blitted in, Dear ImGui on top.
#include <chrono>
#include <cstdio>
#include <filesystem>

#define GLFW_INCLUDE_NONE
#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_vulkan.h>

#include "app.h"
#include "frame_record.h"
#include "gpu/resources.h"
#include "gpu/vk_check.h"
#include "overlay.h"
#include "panel.h"
#include "render/image_io.h"
#include "session.h"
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

} // namespace

int runWindowed(const Options& o, ViewerState& state, std::vector<ModelEntry> models,
                const std::vector<ScriptAction>& script) {
    if (!o.screenshot.empty()) {
        Status s = checkImagePath(o.screenshot);
        if (!s) return fail("--screenshot: " + s.error().message);
    }
    glfwSetErrorCallback(glfwError);
    if (!glfwInit())
        return fail("cannot open a window: " + gGlfwError +
                    " (is $DISPLAY set? use --headless to render without one)");
    if (!glfwVulkanSupported()) {
        glfwTerminate();
        return fail("cannot open a window: GLFW found no Vulkan loader with window-system support");
    }
    glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
    GLFWwindow* window = glfwCreateWindow(o.size.x, o.size.y, "stepmap viewer", nullptr, nullptr);
    if (!window) {
        std::string why = gGlfwError;
        glfwTerminate();
        return fail("cannot open a window: " + why);
    }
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
    const std::string deviceLabel =
        std::string(ctx.properties.deviceName) +
        (o.devices > 1 ? ", " + std::to_string(o.devices) + " devices taking frames in turn" : "");
    if (code == 0) {
        auto format = chooseSurfaceFormat(ctx);
        FrameRecorder recorder;
        ImageUpload upload;
        Swapchain sc;
        Session session(contexts, std::move(models));
        WindowInput input;
        input.state = &state;
        if (!format) code = fail(format.error().message);
        VkRenderPass renderPass = VK_NULL_HANDLE;
        VkDescriptorPool imguiPool = VK_NULL_HANDLE;
        bool imguiUp = false;
        if (code == 0) {
            renderPass = createPanelRenderPass(ctx, format->format);
            int fw = 0, fh = 0;
            glfwGetFramebufferSize(window, &fw, &fh);
            Status s = createSwapchain(ctx, sc, {uint32_t(std::max(fw, 1)), uint32_t(std::max(fh, 1))},
                                       state.settings.vsync, *format, renderPass);
            if (s) s = createFrameRecorder(ctx, recorder);
            if (s) s = session.sync(state, {int(sc.extent.width), int(sc.extent.height)});
            if (!s) code = fail(s.error().message);
        }
        if (code == 0) {
            glfwSetWindowUserPointer(window, &input);
            glfwSetMouseButtonCallback(window, onMouseButton);
            glfwSetCursorPosCallback(window, onCursor);
            glfwSetScrollCallback(window, onScroll);
            glfwSetKeyCallback(window, onKey);
            IMGUI_CHECKVERSION();
            ImGui::CreateContext();
            ImGui::GetIO().IniFilename = nullptr; // no imgui.ini in the user's folder
            ImGui::StyleColorsDark();
            ImGui_ImplGlfw_InitForVulkan(window, true); // chains to the callbacks above
            VkDescriptorPoolSize poolSize{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 16};
            VkDescriptorPoolCreateInfo pi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
            pi.flags = VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT;
            pi.maxSets = 16;
            pi.poolSizeCount = 1;
            pi.pPoolSizes = &poolSize;
            VK_CHECK(vkCreateDescriptorPool(ctx.device, &pi, nullptr, &imguiPool));
            ImGui_ImplVulkan_InitInfo ii{};
            ii.Instance = ctx.instance;
            ii.PhysicalDevice = ctx.physicalDevice;
            ii.Device = ctx.device;
            ii.QueueFamily = ctx.queueFamily;
            ii.Queue = ctx.queue;
            ii.DescriptorPool = imguiPool;
            ii.MinImageCount = sc.minImageCount;
            ii.ImageCount = uint32_t(sc.images.size());
            ii.MSAASamples = VK_SAMPLE_COUNT_1_BIT;
            ii.CheckVkResultFn = checkVk;
            ImGui_ImplVulkan_Init(&ii, renderPass);
            imguiUp = true;
            Status s = gpu::submitAndWait(
                ctx, [](VkCommandBuffer cmd) { ImGui_ImplVulkan_CreateFontsTexture(cmd); });
            ImGui_ImplVulkan_DestroyFontUploadObjects();
            if (!s) code = fail(s.error().message);
        }

        // The frame loop.
        using Clock = std::chrono::steady_clock;
        auto last = Clock::now(), lastResize = Clock::now();
        int frame = 0, shotCounter = 0;
        double emaMs = 0.0, sumMs = 0.0;
        int timed = 0;
        bool recreate = false;
        std::string lastError;
        Settings good = state.settings;
        int autoShotFrame = o.screenshot.empty() ? -1 : (o.frames > 0 ? o.frames - 1 : 5);
        while (code == 0 && !glfwWindowShouldClose(window) && !state.quit) {
            glfwPollEvents();
            int fw = 0, fh = 0;
            glfwGetFramebufferSize(window, &fw, &fh);
            if (fw == 0 || fh == 0) { // minimised: nothing to present to
                glfwWaitEventsTimeout(0.1);
                continue;
            }
            if (recreate || sc.extent.width != uint32_t(fw) || sc.extent.height != uint32_t(fh) ||
                sc.vsync != state.settings.vsync) {
                Status s = createSwapchain(ctx, sc, {uint32_t(fw), uint32_t(fh)}, state.settings.vsync,
                                           *format, renderPass);
                if (!s) {
                    code = fail(s.error().message);
                    break;
                }
                ImGui_ImplVulkan_SetMinImageCount(sc.minImageCount);
                recreate = false;
                lastResize = Clock::now();
            }
            if (Status applied = applyScript(script, frame, state); !applied) {
                code = fail(applied.error().message);
                break;
            }
            if (state.resize.x > 0) {
                glfwSetWindowSize(window, state.resize.x, state.resize.y);
                state.resize = glm::ivec2(0);
            }
            // A new renderer image size only once the window has stopped changing size for a moment;
            // until then the old image is scaled into the window.
            glm::ivec2 imageSize = session.renderer() ? session.renderer()->imageSize() : glm::ivec2(fw, fh);
            if (glm::ivec2(sc.extent.width, sc.extent.height) != imageSize &&
                std::chrono::duration<double>(Clock::now() - lastResize).count() > 0.3)
                imageSize = {int(sc.extent.width), int(sc.extent.height)};
            if (Status s = session.sync(state, imageSize); !s) {
                lastError = s.error().message;
                warn(lastError);
                state.settings = good; // back to what worked
                if (!(s = session.sync(state, imageSize))) {
                    code = fail(s.error().message);
                    break;
                }
            } else {
                good = state.settings;
            }
            auto now = Clock::now();
            double dt = std::chrono::duration<double>(now - last).count();
            last = now;
            if (frame > 0) {
                emaMs = emaMs == 0.0 ? dt * 1e3 : 0.9 * emaMs + 0.1 * dt * 1e3;
                if (frame > 5) {
                    sumMs += dt * 1e3;
                    ++timed;
                }
            }
            if (Status s = session.frame(state, frame == 0 ? 0.0 : dt); !s) {
                code = fail(s.error().message);
                break;
            }

            ImGui_ImplVulkan_NewFrame();
            ImGui_ImplGlfw_NewFrame();
            ImGui::NewFrame();
            ViewRect view =
                fitImage(session.renderer()->imageSize(), {int(sc.extent.width), int(sc.extent.height)});
            drawDebugOverlay(ImGui::GetBackgroundDrawList(), session, state, view);
            PanelInfo info;
            info.fps = emaMs > 0.0 ? 1000.0 / emaMs : 0.0;
            info.frameMs = emaMs;
            info.presentMode = presentModeName(sc.presentMode);
            info.device = ctx.properties.deviceName;
            info.error = lastError;
            const PanelSpan panel = drawPanel(state, session, info);
            ImGui::Render();
            // The next frames centre the object beside the panel where it is now.
            state.imageShift.x = framingShift(panel.left, panel.right, float(view.origin.x), float(view.size.x));

            bool shoot = state.screenshot || frame == autoShotFrame;
            if (shoot && !sc.canReadBack) {
                warn("this swapchain's images cannot be read back; no screenshot");
                shoot = false;
            }
            // A frame from another device: its pixels to the window's device first.
            const ImageUpload* fromElsewhere = nullptr;
            if (&session.rendererContext() != &ctx) {
                if (Status s = stageImage(ctx, upload, *session.renderer()); !s) {
                    code = fail(s.error().message);
                    break;
                }
                fromElsewhere = &upload;
            }
            FrameResult fr = recordAndPresent(ctx, recorder, sc, renderPass, *session.renderer(), fromElsewhere,
                                              view, session.scene().background, ImGui::GetDrawData(), shoot);
            if (!fr.status) {
                code = fail(fr.status.error().message);
                break;
            }
            recreate = fr.swapchainStale;
            if (shoot && fr.presented) {
                std::string name = screenshotName(o, shotCounter);
                Status s = writeScreenshot(recorder, sc, name);
                if (!s) {
                    code = fail(s.error().message);
                    break;
                }
                std::fprintf(stderr, "stepmap-viewer: wrote %s (%ux%u)\n", name.c_str(), sc.extent.width,
                             sc.extent.height);
                state.screenshot = false;
                if (frame == autoShotFrame) state.quit = true;
            } else if (shoot && frame == autoShotFrame) {
                ++autoShotFrame; // the image was not presented (swapchain out of date): try the next frame
            }
            if (fr.presented) ++frame;
            if (o.frames > 0 && frame >= o.frames && autoShotFrame < frame) state.quit = true;
        }
        if (code == 0 && timed > 0)
            std::fprintf(
                stderr, "stepmap-viewer: %d frames, %.1f FPS (mean over frames 6-%d), N=%d, %s, %s\n", frame,
                1000.0 * timed / sumMs, frame, state.settings.resolution,
                session.models()[size_t(state.settings.model)].name.c_str(), deviceLabel.c_str());
        vkDeviceWaitIdle(ctx.device);
        if (imguiUp) {
            ImGui_ImplVulkan_Shutdown();
            ImGui_ImplGlfw_Shutdown();
            ImGui::DestroyContext();
        }
        if (imguiPool) vkDestroyDescriptorPool(ctx.device, imguiPool, nullptr);
        destroyFrameRecorder(ctx, recorder);
        destroyImageUpload(ctx, upload);
        destroySwapchain(ctx, sc);
        if (renderPass) vkDestroyRenderPass(ctx.device, renderPass, nullptr);
    }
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
