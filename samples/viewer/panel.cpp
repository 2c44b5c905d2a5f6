#include "panel.h"

#include <algorithm>

#include <imgui.h>

#include "options.h"

namespace stepmap::viewer {

void drawPanel(ViewerState& state, Session& session, const PanelInfo& info) {
    Settings& s = state.settings;
    if (!s.showPanel) {
        ImGui::SetNextWindowPos(ImVec2(8, 8));
        ImGui::SetNextWindowBgAlpha(0.4f);
        ImGui::Begin("hint", nullptr,
                     ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize |
                         ImGuiWindowFlags_NoInputs);
        ImGui::Text("%.1f FPS  -  tab: panel", info.fps);
        ImGui::End();
        return;
    }
    ImVec2 display = ImGui::GetIO().DisplaySize;
    ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize(ImVec2(300, display.y - 16), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSizeConstraints(ImVec2(200, 100), ImVec2(display.x - 16, display.y - 16));
    ImGui::SetNextWindowBgAlpha(0.8f);
    ImGui::Begin("stepmap");
    ImGui::PushItemWidth(-110); // room for the labels
    ImGui::Text("%.1f FPS (%.1f ms)  %s", info.fps, info.frameMs, info.presentMode);
    ImGui::TextDisabled("%s", info.device);
    if (!info.error.empty()) ImGui::TextColored(ImVec4(1.0f, 0.4f, 0.3f, 1.0f), "%s", info.error.c_str());

    if (ImGui::CollapsingHeader("Timings", ImGuiTreeNodeFlags_DefaultOpen)) {
        if (const Renderer* r = session.renderer()) {
            const FrameStats& st = r->stats();
            ImGui::Text("grid %dx%dx%d", st.grid.dims.x, st.grid.dims.y, st.grid.dims.z);
            ImGui::Text("%u solid, %u surface voxels", st.solidVoxels, st.surfaceVoxels);
            ImGui::Text("%u triangles, %u propagation rounds", st.triangles, st.propagationRounds);
            double total = 0.0;
            for (const PassTiming& p : st.passes) {
                ImGui::Text("  %-10s %7.2f ms%s", p.name.c_str(), p.gpuMs, p.ran ? "" : "  (skipped)");
                total += p.gpuMs;
            }
            ImGui::Text("  %-10s %7.2f ms", "GPU total", total);
            if (st.cpuReferenceMs > 0.0) ImGui::Text("  CPU stages %7.2f ms", st.cpuReferenceMs);
        }
    }
    if (ImGui::CollapsingHeader("Scene", ImGuiTreeNodeFlags_DefaultOpen)) {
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
    if (ImGui::CollapsingHeader("Material", ImGuiTreeNodeFlags_DefaultOpen)) {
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
    }
    if (ImGui::CollapsingHeader("Light and camera")) {
        ImGui::SliderFloat("light azimuth", &state.light.azimuthDegrees, -180.0f, 180.0f, "%.0f deg");
        ImGui::SliderFloat("light elevation", &state.light.elevationDegrees, -89.0f, 89.0f, "%.0f deg");
        ImGui::SliderFloat("distance", &state.camera.distance, 0.3f, 20.0f);
        if (ImGui::Button("reset view (R)")) handleKey(state, 'R');
    }
    if (ImGui::CollapsingHeader("Method and debug views", ImGuiTreeNodeFlags_DefaultOpen)) {
        int path = s.cpuReference ? 1 : 0;
        ImGui::RadioButton("GPU", &path, 0);
        ImGui::SameLine();
        ImGui::RadioButton("CPU reference (C)", &path, 1);
        s.cpuReference = path == 1;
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
    if (ImGui::CollapsingHeader("Controls")) ImGui::TextUnformatted(controlsText());
    ImGui::PopItemWidth();
    ImGui::End();
}

} // namespace stepmap::viewer
