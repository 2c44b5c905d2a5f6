#include "overlay.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <imgui.h>

namespace stepmap::viewer {

namespace {

constexpr size_t kMaxPoints = 60000;
constexpr size_t kMaxBoxes = 4000;

struct Projector {
    glm::mat4 clipFromObject;
    glm::vec2 origin, size;
    bool project(glm::vec3 p, ImVec2& out) const {
        glm::vec4 c = clipFromObject * glm::vec4(p, 1.0f);
        if (c.w <= 1e-6f) return false;
        glm::vec2 ndc = glm::vec2(c) / c.w;
        out = ImVec2(origin.x + (ndc.x * 0.5f + 0.5f) * size.x, origin.y + (ndc.y * 0.5f + 0.5f) * size.y);
        return true;
    }
};

ImU32 heat(float t) { // 0 dark blue .. 1 bright yellow
    t = std::clamp(t, 0.0f, 1.0f);
    return ImGui::GetColorU32(ImVec4(std::min(1.0f, 2.0f * t), std::clamp(2.0f * t - 0.6f, 0.0f, 1.0f),
                                     0.5f * (1.0f - t) + 0.1f, 0.85f));
}

void drawBox(ImDrawList* list, const Projector& pr, glm::vec3 lo, float h, ImU32 colour) {
    ImVec2 c[8];
    for (int i = 0; i < 8; ++i)
        if (!pr.project(lo + h * glm::vec3(float(i & 1), float((i >> 1) & 1), float((i >> 2) & 1)), c[i]))
            return;
    const int edges[12][2] = {{0, 1}, {2, 3}, {4, 5}, {6, 7}, {0, 2}, {1, 3},
                              {4, 6}, {5, 7}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
    for (const auto& e : edges)
        list->AddLine(c[e[0]], c[e[1]], colour);
}

} // namespace

void drawDebugOverlay(ImDrawList* list, const Session& session, const ViewerState& state,
                      const ViewRect& view) {
    const Settings& s = state.settings;
    const reference::VoxelGrid* grid = session.grid();
    if (s.debugView == DebugView::None || !grid || grid->spec.voxelCount() == 0) return;
    const GridSpec& g = grid->spec;
    Camera cam = shownCamera(state);
    float aspect = float(view.size.x) / float(std::max(1, view.size.y));
    Projector pr{cam.projection(aspect) * cam.view() * session.transform().matrix(), glm::vec2(view.origin),
                 glm::vec2(view.size)};
    size_t v = g.voxelCount();
    float pointRadius =
        std::max(1.0f, 0.25f * float(view.size.y) / float(std::max({g.dims.x, g.dims.y, g.dims.z})));
    pointRadius = std::min(pointRadius, 3.0f);
    char legend[160] = "";

    auto forVoxels = [&](auto&& keep, size_t cap, auto&& draw) {
        size_t count = 0;
        for (size_t i = 0; i < v; ++i)
            count += keep(i) ? 1 : 0;
        size_t stride = std::max<size_t>(1, (count + cap - 1) / cap);
        size_t k = 0;
        for (int z = 0; z < g.dims.z; ++z)
            for (int y = 0; y < g.dims.y; ++y)
                for (int x = 0; x < g.dims.x; ++x) {
                    size_t i = g.index(x, y, z);
                    if (!keep(i) || (k++ % stride) != 0) continue;
                    draw(i, glm::ivec3(x, y, z));
                }
        return std::pair<size_t, size_t>(count, stride);
    };

    switch (s.debugView) {
    case DebugView::VoxelPoints: {
        auto [count, stride] =
            forVoxels([&](size_t i) { return grid->solid[i] != 0; }, kMaxPoints,
                      [&](size_t i, glm::ivec3 c) {
                          ImVec2 p;
                          if (pr.project(g.center(c.x, c.y, c.z), p))
                              list->AddCircleFilled(
                                  p, pointRadius,
                                  heat(grid->radiance.empty() ? 0.0f : std::sqrt(grid->radiance[i])), 4);
                      });
        std::snprintf(legend, sizeof legend, "voxel grid: %zu solid voxels%s, colour = sqrt(voxel radiance)",
                      count, stride > 1 ? " (a share shown)" : "");
        break;
    }
    case DebugView::VoxelBoxes: {
        auto [count, stride] =
            forVoxels([&](size_t i) { return grid->solid[i] != 0; }, kMaxBoxes,
                      [&](size_t i, glm::ivec3 c) {
                          ImU32 col =
                              grid->surface[i] ? IM_COL32(255, 190, 60, 150) : IM_COL32(90, 160, 255, 110);
                          drawBox(list, pr, g.origin + glm::vec3(c) * g.voxelSize, g.voxelSize, col);
                      });
        std::snprintf(legend, sizeof legend, "voxel boxes: %zu solid%s; orange = surface, blue = interior",
                      count, stride > 1 ? " (a share shown)" : "");
        break;
    }
    case DebugView::StepMapSlice: {
        int axis = std::clamp(s.sliceAxis, 0, 2);
        int layer = std::clamp(int(s.slicePosition * float(g.dims[axis])), 0, g.dims[axis] - 1);
        float maxW = 0.0f;
        for (size_t i = 0; i < v; ++i)
            if (grid->solid[i] && std::isfinite(grid->w[i])) maxW = std::max(maxW, grid->w[i]);
        glm::ivec3 c(0);
        int u = (axis + 1) % 3, w2 = (axis + 2) % 3;
        c[axis] = layer;
        for (int a = 0; a < g.dims[u]; ++a)
            for (int b = 0; b < g.dims[w2]; ++b) {
                c[u] = a;
                c[w2] = b;
                size_t i = g.index(c.x, c.y, c.z);
                if (!grid->solid[i]) continue;
                float wv = grid->w[i]; // channel 0
                glm::vec3 lo = g.origin + glm::vec3(c) * g.voxelSize;
                glm::vec3 du(0.0f), dv(0.0f);
                du[u] = g.voxelSize;
                dv[w2] = g.voxelSize;
                lo[axis] += 0.5f * g.voxelSize;
                ImVec2 q[4];
                if (!pr.project(lo, q[0]) || !pr.project(lo + du, q[1]) || !pr.project(lo + du + dv, q[2]) ||
                    !pr.project(lo + dv, q[3]))
                    continue;
                ImU32 col = std::isfinite(wv) ? heat(maxW > 0.0f ? 1.0f - wv / maxW : 1.0f)
                                              : IM_COL32(40, 40, 60, 200);
                list->AddQuadFilled(q[0], q[1], q[2], q[3], col);
            }
        std::snprintf(
            legend, sizeof legend,
            "step map slice %c = %d of %d: bright = small w (optical depth), max w %.2f; grey = unreached",
            "xyz"[axis], layer, g.dims[axis], maxW);
        break;
    }
    case DebugView::SurfaceVoxels: {
        auto [count, stride] = forVoxels([&](size_t i) { return grid->surface[i] != 0; }, kMaxPoints,
                                         [&](size_t i, glm::ivec3 c) {
                                             ImVec2 p;
                                             bool source = i < grid->a.size() && std::isfinite(grid->a[i]);
                                             if (pr.project(g.center(c.x, c.y, c.z), p))
                                                 list->AddCircleFilled(p, pointRadius,
                                                                       source ? IM_COL32(255, 170, 40, 220)
                                                                              : IM_COL32(60, 200, 255, 160),
                                                                       4);
                                         });
        std::snprintf(legend, sizeof legend,
                      "surface voxels: %zu%s; orange = lit (light source), cyan = unlit", count,
                      stride > 1 ? " (a share shown)" : "");
        break;
    }
    case DebugView::None:
        break;
    }
    // Top right, clear of the panel on the left.
    ImVec2 at(float(view.origin.x + view.size.x) - ImGui::CalcTextSize(legend).x - 12.0f,
              float(view.origin.y) + 10.0f);
    list->AddRectFilled(ImVec2(at.x - 4, at.y - 2),
                        ImVec2(at.x + ImGui::CalcTextSize(legend).x + 4, at.y + 18), IM_COL32(0, 0, 0, 160));
    list->AddText(at, IM_COL32(255, 255, 255, 255), legend);
}

} // namespace stepmap::viewer
