#include "panel.h"

#include <algorithm>
#include <cstdio>

#include <imgui.h>
#include <imgui_stdlib.h>

#include "command_line.h"
#include "options.h"
#include "scene/material_presets.h"

namespace stepmap::viewer {

namespace {

// Three radio buttons on one line for a RenderOptions choice of the 0 / 1 / -1 kind (the default,
// the other way, chosen by the renderer), each with its tooltip where one is given.
void threeWayChoice(int& value, const char* zero, const char* one, const char* oneTip, const char* automatic,
                    const char* automaticTip) {
    int choice = value == 1 ? 1 : value == -1 ? 2 : 0;
    ImGui::RadioButton(zero, &choice, 0);
    ImGui::SameLine();
    ImGui::RadioButton(one, &choice, 1);
    if (oneTip && ImGui::IsItemHovered()) ImGui::SetTooltip("%s", oneTip);
    ImGui::SameLine();
    ImGui::RadioButton(automatic, &choice, 2);
    if (automaticTip && ImGui::IsItemHovered()) ImGui::SetTooltip("%s", automaticTip);
    value = choice == 1 ? 1 : choice == 2 ? -1 : 0;
}

// The grid, the voxel and triangle counts and the GPU time of each pass.
void timingsSection(Session& session) {
    if (const Renderer* r = session.renderer()) {
        const FrameStats& st = r->stats();
        ImGui::Text("grid %dx%dx%d", st.grid.dims.x, st.grid.dims.y, st.grid.dims.z);
        ImGui::Text("%u solid, %u surface voxels", st.solidVoxels, st.surfaceVoxels);
        ImGui::Text("%u triangles, %u propagation rounds", st.triangles, st.propagationRounds);
        if (st.litTriangles != st.triangles) ImGui::Text("grid from a simplified copy of %u triangles", st.litTriangles);
        if (st.drawTriangles != st.triangles)
            ImGui::Text("drew %u triangles (within %.2f px)", st.drawTriangles, st.drawErrorPixels);
        ImGui::Text("draw lit per %s", st.vertexLighting ? "vertex" : "pixel");
        // GPU times come from one frame in Session::kTimedFrameEvery (timestamps cost time),
        // the first frame of each renderer among them.
        if (!session.deviceHasTimestamps()) {
            ImGui::TextDisabled("  no pass times: the device has no GPU timestamps");
        } else if (session.timedPasses().empty()) {
            ImGui::TextDisabled("  pass times after the first frame");
        } else {
            ImGui::TextDisabled("GPU ms, timed in one frame of %d:", Session::kTimedFrameEvery);
            double total = 0.0;
            for (const PassTiming& p : session.timedPasses()) {
                ImGui::Text("  %-10s %7.2f ms%s", p.name.c_str(), p.gpuMs, p.ran ? "" : "  (skipped)");
                total += p.gpuMs;
            }
            ImGui::Text("  %-10s %7.2f ms", "GPU total", total);
        }
        if (st.cpuReferenceMs > 0.0) ImGui::Text("  CPU stages %7.2f ms", st.cpuReferenceMs);
    }
}

// The model, the grid resolution, the deformer and the clock.
void sceneSection(ViewerState& state, Session& session) {
    Settings& s = state.settings;
    const auto& models = session.models();
    if (ImGui::BeginCombo("model", models[size_t(s.model)].name.c_str())) {
        for (int i = 0; i < int(models.size()); ++i)
            if (ImGui::Selectable(models[size_t(i)].name.c_str(), i == s.model)) s.model = i;
        ImGui::EndCombo();
    }
    // Each N is a new grid (a new Renderer): typed values apply on enter, the buttons at once.
    int n = s.resolution;
    if (ImGui::InputInt("resolution N", &n, 8, 32, ImGuiInputTextFlags_EnterReturnsTrue))
        s.resolution = std::max(2, n);
    if (ImGui::Button("choose N (A)")) state.chooseResolution = true;
    ImGui::SameLine();
    ImGui::TextDisabled(state.autoRequest.budgetMs >= 0.0 ? "budget %.0f ms" : "accuracy table", state.autoRequest.budgetMs);
    if (!state.resolutionReason.empty()) {
        ImGui::TextDisabled("the last choice, for the scene as it was then:");
        ImGui::PushTextWrapPos(0.0f);
        ImGui::TextUnformatted(state.resolutionReason.c_str());
        ImGui::PopTextWrapPos();
    }
    DeformSettings& d = s.motion.deform;
    if (ImGui::BeginCombo("deformer", deformKindName(d.kind))) {
        for (DeformKind k : session.deformKinds())
            if (ImGui::Selectable(deformKindName(k), k == d.kind)) d.kind = k;
        ImGui::EndCombo();
    }
    if (d.kind == DeformKind::Twist || d.kind == DeformKind::Bend || d.kind == DeformKind::Breathe) {
        float maxAmplitude = d.kind == DeformKind::Breathe ? 0.3f : 3.14159f;
        ImGui::SliderFloat(d.kind == DeformKind::Breathe ? "amplitude (share)" : "amplitude (rad)",
                           &d.amplitude, 0.0f, maxAmplitude);
        const char* axes[] = {"x", "y", "z"};
        ImGui::Combo("axis", &d.axis, axes, 3);
    }
    if (d.kind != DeformKind::None)
        ImGui::SliderFloat(d.kind == DeformKind::Animation ? "playback rate" : "speed (cycles/s)",
                           &d.speed, 0.0f, 2.0f);
    if (const Renderer* r = session.renderer(); r && d.kind != DeformKind::None && !r->animated())
        ImGui::TextColored(ImVec4(1.0f, 0.8f, 0.3f, 1.0f), "no deform pass yet: rest pose");
    ImGui::Checkbox("spin", &s.motion.spin);
    ImGui::SameLine();
    ImGui::SliderFloat("##spin", &s.motion.spinDegreesPerSecond, -90.0f, 90.0f, "%.0f deg/s");
    ImGui::Checkbox("paused (space)", &s.paused);
    ImGui::SameLine();
    if (ImGui::Button("step (.)")) state.step = true;
    ImGui::Text("time %.2f s", session.time());
}

// The density field: its kind and the chosen kind's parameters.
void densityControls(ViewerState& state, Session& session) {
    Settings& s = state.settings;
    DensityEdit& d = s.density;
    if (ImGui::BeginCombo("density (H)", densityKindName(d.kind))) {
        for (DensityKind k : {DensityKind::Uniform, DensityKind::Core, DensityKind::Veins, DensityKind::Shell,
                              DensityKind::Npy, DensityKind::SceneFile}) {
            if (k == DensityKind::SceneFile && !session.sceneHasDensity(s.model)) continue;
            if (ImGui::Selectable(densityKindName(k), k == d.kind)) d.kind = k;
        }
        ImGui::EndCombo();
    }
    // A density field is baked on the CPU (a new renderer for another sample count): the
    // sliders apply when released.
    DensityEdit edit = d;
    bool released = false;
    if (d.kind == DensityKind::Core) {
        ImGui::SliderFloat("inner radius", &edit.core.innerRadius, 0.02f, 1.0f);
        released |= ImGui::IsItemDeactivatedAfterEdit();
        ImGui::SliderFloat("inner density", &edit.core.innerDensity, 0.0f, 20.0f);
        released |= ImGui::IsItemDeactivatedAfterEdit();
        ImGui::SliderFloat("outer density", &edit.core.outerDensity, 0.0f, 20.0f);
        released |= ImGui::IsItemDeactivatedAfterEdit();
    } else if (d.kind == DensityKind::Veins) {
        ImGui::SliderFloat("frequency", &edit.veins.frequency, 0.5f, 16.0f);
        released |= ImGui::IsItemDeactivatedAfterEdit();
        ImGui::SliderFloat("contrast", &edit.veins.contrast, 0.0f, 20.0f);
        released |= ImGui::IsItemDeactivatedAfterEdit();
        int seed = int(edit.veins.seed);
        if (ImGui::InputInt("seed", &seed)) edit.veins.seed = uint32_t(std::max(0, seed));
        released |= ImGui::IsItemDeactivatedAfterEdit();
    } else if (d.kind == DensityKind::Shell) {
        ImGui::SliderFloat("skin thickness", &edit.shell.thickness, 0.005f, 0.5f, "%.3f",
                           ImGuiSliderFlags_Logarithmic);
        released |= ImGui::IsItemDeactivatedAfterEdit();
        ImGui::SliderFloat("skin density", &edit.shell.outerDensity, 0.0f, 20.0f);
        released |= ImGui::IsItemDeactivatedAfterEdit();
        ImGui::SliderFloat("flesh density", &edit.shell.innerDensity, 0.0f, 20.0f);
        released |= ImGui::IsItemDeactivatedAfterEdit();
        ImGui::SliderFloat("transition", &edit.shell.transition, 0.0f, 0.5f, "%.3f");
        released |= ImGui::IsItemDeactivatedAfterEdit();
        ImGui::SliderInt("samples", &edit.shellSamples, 2, 128);
        released |= ImGui::IsItemDeactivatedAfterEdit();
        edit.shell.thickness = std::max(edit.shell.thickness, 0.001f); // > 0, as the scene format asks
    } else if (d.kind == DensityKind::Npy) {
        // The file is read when "load" is pressed (or enter): a bad one is reported here and
        // the volume loaded before, if any, stays.
        if (state.npyInput.empty()) state.npyInput = d.npyPath;
        bool load = ImGui::InputText(".npy file", &state.npyInput, ImGuiInputTextFlags_EnterReturnsTrue);
        ImGui::SameLine();
        load |= ImGui::Button("load");
        if (load) {
            Status st = loadNpyDensity(edit, state.npyInput);
            state.npyError = st ? std::string() : st.error().message;
            released |= bool(st);
        }
        if (!state.npyError.empty()) {
            ImGui::PushTextWrapPos(0.0f);
            ImGui::TextColored(ImVec4(1.0f, 0.4f, 0.3f, 1.0f), "%s", state.npyError.c_str());
            ImGui::PopTextWrapPos();
        }
        if (edit.npy) {
            ImGui::TextDisabled("%d x %d x %d samples (%s)", edit.npy->dims.x, edit.npy->dims.y, edit.npy->dims.z,
                                edit.npy->dtype.c_str());
            ImGui::SliderFloat("scale", &edit.npyScale, 0.0f, 20.0f);
            released |= ImGui::IsItemDeactivatedAfterEdit();
        } else {
            ImGui::TextDisabled("no volume loaded: the medium is uniform");
        }
    }
    if (d.kind == DensityKind::Core || d.kind == DensityKind::Veins) {
        ImGui::SliderInt("samples", &edit.samples, 2, 128);
        released |= ImGui::IsItemDeactivatedAfterEdit();
    }
    if (released) d = edit;
}

// The coefficients (or a measured material), transmittance, colour, calibration and density.
void materialSection(ViewerState& state, Session& session) {
    Settings& s = state.settings;
    // Measured materials (Jensen et al. 2001): the coefficients for the model at its real size.
    static float sizeMm = float(kDefaultPresetSizeMm);
    ImGui::SetNextItemWidth(ImGui::GetContentRegionAvail().x * 0.45f);
    if (ImGui::BeginCombo("##preset", "measured material")) {
        for (const MaterialPreset& p : materialPresets())
            if (ImGui::Selectable(p.description)) {
                Material m;
                const Scene& shown = session.scene();
                if (applyMaterialPreset(p, double(sizeMm), shown.mesh, shown.transform.scale, m)) {
                    s.rgb = true;
                    s.sigmaS = m.sigmaS;
                    s.sigmaA = m.sigmaA;
                    s.colour = m.colour;
                }
            }
        ImGui::EndCombo();
    }
    ImGui::SameLine();
    ImGui::SetNextItemWidth(ImGui::GetContentRegionAvail().x * 0.6f);
    ImGui::SliderFloat("size (mm)", &sizeMm, 1.0f, 2000.0f, "%.0f", ImGuiSliderFlags_Logarithmic);
    ImGui::Checkbox("RGB coefficients", &s.rgb);
    if (s.rgb) {
        ImGui::DragFloat3("sigma_s", &s.sigmaS.x, 1.0f, 0.0f, 2000.0f, "%.1f");
        ImGui::DragFloat3("sigma_a", &s.sigmaA.x, 0.1f, 0.0f, 500.0f, "%.2f");
    } else {
        ImGui::DragFloat("sigma_s", &s.sigmaS.x, 1.0f, 0.0f, 2000.0f, "%.1f");
        ImGui::DragFloat("sigma_a", &s.sigmaA.x, 0.1f, 0.0f, 500.0f, "%.2f");
    }
    s.sigmaS = glm::max(s.sigmaS, glm::vec3(0.0f));
    s.sigmaA = glm::max(s.sigmaA, glm::vec3(0.0f));
    ImGui::SliderFloat("transmittance T", &s.transmittance, 0.0f, 1.0f);
    ImGui::ColorEdit3("colour", &s.colour.x);
    int calibration = int(s.calibration);
    const char* calibrations[] = {calibrationName(Calibration::Paper), calibrationName(Calibration::PaperScaled),
                                  calibrationName(Calibration::Diffusion)};
    if (ImGui::Combo("calibration (K)", &calibration, calibrations, 3)) s.calibration = Calibration(calibration);
    densityControls(state, session);
}

// The lights: add, remove, and the selected one's type, place, colour and intensity.
void lightsSection(ViewerState& state) {
    Settings& s = state.settings;
    for (int i = 0; i < int(s.lights.size()); ++i) {
        char label[64];
        std::snprintf(label, sizeof label, "light %d: %s%s", i + 1, lightTypeName(s.lights[size_t(i)].type),
                      s.lights[size_t(i)].orbit ? " (orbits)" : "");
        if (ImGui::Selectable(label, i == s.selectedLight)) s.selectedLight = i;
    }
    bool full = s.lights.size() >= kMaxSceneLights;
    for (LightType t : {LightType::Directional, LightType::Point, LightType::Spot}) {
        char label[32];
        std::snprintf(label, sizeof label, "+ %s", lightTypeName(t));
        if (ImGui::Button(label) && !full) {
            Command c{"light", "add", {float(int(t))}};
            (void)applyCommand(state, c);
        }
        ImGui::SameLine();
    }
    if (ImGui::Button("remove") && s.lights.size() > 1) (void)applyCommand(state, Command{"light", "remove", {}});
    LightEdit& l = selectedLight(s);
    int type = int(l.type);
    const char* types[] = {"directional", "point", "spot"};
    if (ImGui::Combo("type", &type, types, 3)) l.setType(LightType(type));
    ImGui::SliderFloat("azimuth", &l.angles.azimuthDegrees, -180.0f, 180.0f, "%.0f deg");
    ImGui::SliderFloat("elevation", &l.angles.elevationDegrees, -89.0f, 89.0f, "%.0f deg");
    if (l.type != LightType::Directional) ImGui::SliderFloat("light distance", &l.distance, 0.3f, 10.0f);
    ImGui::ColorEdit3("light colour", &l.colour.x);
    ImGui::DragFloat("intensity", &l.intensity, 0.02f, 0.0f, 1000.0f, "%.2f");
    l.intensity = std::max(l.intensity, 0.0f);
    if (l.type == LightType::Spot) {
        ImGui::SliderFloat("cone half-angle", &l.spotAngleDegrees, 1.0f, 90.0f, "%.0f deg");
        ImGui::SliderFloat("soft edge", &l.spotSoftDegrees, 0.0f, l.spotAngleDegrees, "%.0f deg");
    }
    ImGui::Checkbox("orbits (O)", &l.orbit);
    ImGui::SameLine();
    ImGui::SliderFloat("##orbit", &s.orbitDegreesPerSecond, -180.0f, 180.0f, "%.0f deg/s");
}

// The camera's distance and reset, and the display look: exposure and tone map.
void cameraSection(ViewerState& state) {
    ImGui::SliderFloat("distance", &state.camera.distance, 0.3f, 20.0f);
    if (ImGui::Button("reset view and lights (R)")) handleKey(state, 'R');
    // The display look the draw applies: exposure, then the tone map (--exposure, --tonemap).
    Settings& s = state.settings;
    ImGui::SliderFloat("exposure (EV)", &s.exposureEv, -kMaxExposureEv, kMaxExposureEv, "%+.2f");
    if (ImGui::IsItemEdited()) s.autoExposure = false;
    if (ImGui::Checkbox("auto exposure", &s.autoExposure) && s.autoExposure) state.measureExposure = true;
    if (ImGui::IsItemHovered())
        ImGui::SetTooltip("the exposure that brings the object's pixels as high as they go with at most %.1f %% "
                          "of them at full scale; measured again when the model changes",
                          100.0 * kAutoExposureClipped);
    ImGui::SameLine();
    if (ImGui::Button("measure")) state.measureExposure = true;
    int tonemap = int(s.tonemap);
    const char* tonemaps[] = {tonemapName(Tonemap::None), tonemapName(Tonemap::Neutral), tonemapName(Tonemap::Aces)};
    if (ImGui::Combo("tone map", &tonemap, tonemaps, 3)) {
        s.tonemap = Tonemap(tonemap);
        if (s.autoExposure) state.measureExposure = true;
    }
}

// The GPU or CPU path, the lighting and mesh choices, the propagation method and the overlays.
void methodSection(ViewerState& state) {
    Settings& s = state.settings;
    int path = s.cpuReference ? 1 : 0;
    ImGui::RadioButton("GPU", &path, 0);
    ImGui::SameLine();
    ImGui::RadioButton("CPU reference (C)", &path, 1);
    s.cpuReference = path == 1;
    // RenderOptions::vertexLighting: 0 per pixel, 1 per vertex, -1 chosen by the renderer.
    threeWayChoice(s.vertexLighting, "lit per pixel", "per vertex", nullptr, "auto",
                   "per vertex on a CPU device while the triangles are at most 8 pixels on screen");
    // RenderOptions::litMesh: 0 the mesh's own triangles, 1 a simplified copy, -1 chosen.
    threeWayChoice(s.litMesh, "grid from the mesh", "simplified",
                   "voxelize and light a copy within a fifth of a voxel of the surface: faster for a fine mesh, a few per cent darker",
                   "auto##lit", "the simplified copy when it has at most half the triangles");
    // RenderOptions::drawMesh: 0 the mesh's own triangles, 1 simplified levels, -1 chosen.
    threeWayChoice(s.drawMesh, "draw the mesh", "simplified##draw",
                   "draw the coarsest simplified copy within a pixel of the surface on screen: faster on lavapipe",
                   "auto##draw", "the simplified copies on a CPU device, the mesh elsewhere");
    const auto& choices = propagationChoices();
    int current = 0;
    for (int i = 0; i < int(choices.size()); ++i)
        if (choices[size_t(i)].method == s.propagation) current = i;
    if (ImGui::BeginCombo("propagation (T)", choices[size_t(current)].label)) {
        for (int i = 0; i < int(choices.size()); ++i)
            if (ImGui::Selectable(choices[size_t(i)].label, i == current)) s.propagation = choices[size_t(i)].method;
        ImGui::EndCombo();
    }
    if (s.propagation == PropagationMethod::Multi) {
        // Each cluster count is a new set of step maps: applied when the slider is released.
        int k = s.clusters;
        ImGui::SliderInt("clusters", &k, 1, kMaxSourceClusters);
        if (ImGui::IsItemDeactivatedAfterEdit()) s.clusters = k;
    }
    if (s.propagation == PropagationMethod::Softmin) {
        // Each temperature is a new soft-min pass setup: applied when the slider is released.
        float t = s.temperature;
        ImGui::SliderFloat("temperature", &t, 0.005f, 1.0f, "%.3f", ImGuiSliderFlags_Logarithmic);
        if (ImGui::IsItemDeactivatedAfterEdit()) s.temperature = t;
    }
    int view = int(s.debugView);
    const char* views[] = {debugViewName(DebugView::None), debugViewName(DebugView::VoxelPoints),
                           debugViewName(DebugView::VoxelBoxes), debugViewName(DebugView::StepMapSlice),
                           debugViewName(DebugView::SurfaceVoxels)};
    ImGui::Combo("overlay (0-4)", &view, views, IM_ARRAYSIZE(views));
    s.debugView = DebugView(view);
    if (s.debugView == DebugView::StepMapSlice) {
        const char* axes[] = {"x", "y", "z"};
        ImGui::Combo("slice axis", &s.sliceAxis, axes, 3);
        ImGui::SliderFloat("slice position", &s.slicePosition, 0.0f, 1.0f);
    }
    ImGui::Checkbox("per-vertex radiance only (5)", &s.radianceOnly);
    ImGui::Checkbox("vsync (V)", &s.vsync);
}

} // namespace

PanelSpan drawPanel(ViewerState& state, Session& session, const PanelInfo& info) {
    Settings& s = state.settings;
    if (!s.showPanel) {
        ImGui::SetNextWindowPos(ImVec2(8, 8));
        ImGui::SetNextWindowBgAlpha(0.4f);
        ImGui::Begin("hint", nullptr,
                     ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize |
                         ImGuiWindowFlags_NoInputs);
        ImGui::Text("%.1f FPS  -  tab: panel", info.fps);
        ImGui::End();
        return {};
    }
    ImVec2 display = ImGui::GetIO().DisplaySize;
    ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize(ImVec2(300, display.y - 16), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSizeConstraints(ImVec2(200, 100), ImVec2(display.x - 16, display.y - 16));
    ImGui::SetNextWindowBgAlpha(0.8f);
    ImGui::Begin("stepmap");
    PanelSpan span;
    if (!ImGui::IsWindowCollapsed()) {
        span.left = ImGui::GetWindowPos().x;
        span.right = span.left + ImGui::GetWindowSize().x;
    }
    ImGui::PushItemWidth(-110); // room for the labels
    ImGui::Text("%.1f FPS (%.1f ms)  %s", info.fps, info.frameMs, info.presentMode);
    ImGui::TextDisabled("%s", info.device);
    int devices = int(session.devices());
    if (ImGui::InputInt("devices", &devices, 1, 1, ImGuiInputTextFlags_EnterReturnsTrue) &&
        devices != int(session.devices()))
        state.devices = std::clamp(devices, 1, cli::kMaxDevices);
    if (ImGui::IsItemHovered())
        ImGui::SetTooltip("the devices taking the frames in turn (--devices, 1 to %d): each frame renders on its "
                          "own device while the others render theirs, and the image shown is a frame behind for "
                          "each device past the first; a change makes new devices and renderers",
                          cli::kMaxDevices);
    if (!info.error.empty()) ImGui::TextColored(ImVec4(1.0f, 0.4f, 0.3f, 1.0f), "%s", info.error.c_str());

    if (ImGui::CollapsingHeader("Timings", ImGuiTreeNodeFlags_DefaultOpen)) timingsSection(session);
    if (ImGui::CollapsingHeader("Scene", ImGuiTreeNodeFlags_DefaultOpen)) sceneSection(state, session);
    if (ImGui::CollapsingHeader("Material", ImGuiTreeNodeFlags_DefaultOpen)) materialSection(state, session);
    if (ImGui::CollapsingHeader("Lights", ImGuiTreeNodeFlags_DefaultOpen)) lightsSection(state);
    if (ImGui::CollapsingHeader("Camera and exposure", ImGuiTreeNodeFlags_DefaultOpen)) cameraSection(state);
    if (ImGui::CollapsingHeader("Method and debug views", ImGuiTreeNodeFlags_DefaultOpen)) methodSection(state);
    if (ImGui::CollapsingHeader("Controls")) ImGui::TextUnformatted(controlsText());
    ImGui::PopItemWidth();
    ImGui::End();
    return span;
}

} // namespace stepmap::viewer
