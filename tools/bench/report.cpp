// stepmap-bench's tables, JSON and CSV (report.h).
#include "report.h"

#include <cstdio>

#include "scene/json_output.h"

namespace stepmap::bench {

namespace {

std::string cell(const std::optional<double>& v, int width, int precision) {
    char buf[64];
    if (v)
        std::snprintf(buf, sizeof buf, "%*.*f", width, precision, *v);
    else
        std::snprintf(buf, sizeof buf, "%*s", width, "-");
    return buf;
}

} // namespace

void printTables(const std::vector<Row>& rows, const Settings& set) {
    std::printf("full frames (every pass forced each frame%s), %dx%d, median of %d after the first frame and "
                "%d warm-up; GPU ms per pass\n",
                set.deform ? "; the mesh deforms every frame: its glTF animation, else a twist" : "",
                set.size.size.x, set.size.size.y, set.frames, set.warmup);
    if (set.devices > 1)
        std::printf("afr: the same full frames rendered by %d devices in turn (alternate-frame rendering), "
                    "ms per frame and "
                    "FPS\n",
                    set.devices);
    std::printf("%-10s %4s %7s %7s %7s %-11s %8s %8s %8s", "model", "N", "tris", "lit", "drawn", "grid",
                "solid", "surface", "setup");
    for (const char* p : kPasses)
        std::printf(" %9.9s", p);
    std::printf(" %9s %8s %8s %7s %8s %8s %8s %7s\n", "frame", "min", "max", "fps", "timed", "outside",
                "afr ms", "afr fps");
    for (const Row& r : rows) {
        char dims[32];
        std::snprintf(dims, sizeof dims, "%dx%dx%d", r.dims.x, r.dims.y, r.dims.z);
        std::printf("%-10.10s %4d %7u %7u %7u %-11s %8u %8u %8.1f", r.model.c_str(), r.res, r.triangles,
                    r.litTriangles, r.drawTriangles, dims, r.solid, r.surface, r.setupMs);
        for (int c = 0; c < kPassCount; ++c)
            std::printf(" %s", cell(r.passMs[c], 9, 3).c_str());
        std::printf(" %9.2f %8.2f %8.2f %7.1f %s %s %s %s\n", r.frameMs, r.frameMin, r.frameMax, r.fps,
                    cell(r.timedFrameMs, 8, 2).c_str(), cell(r.outsideMs, 8, 2).c_str(),
                    cell(r.afrFrameMs, 8, 2).c_str(), cell(r.afrFps, 7, 1).c_str());
    }
    std::printf("\nstatic frames (nothing changes), camera-only and light-only frames, and the CPU reference "
                "(single-threaded Dijkstra,\n"
                "median of %d, on the GPU's grid); gpu/cpu = propagate GPU ms / Dijkstra ms\n",
                set.dijkstraRuns);
    std::printf("%-10s %4s %9s %8s %-10s %9s %8s %-14s %8s %8s %-s\n", "model", "N", "static ms", "fps",
                "runs", "camera ms", "fps", "runs", "light ms", "fps", "runs");
    for (const Row& r : rows)
        std::printf("%-10.10s %4d %9.2f %8.1f %-10s %9.2f %8.1f %-14s %8.2f %8.1f %s\n", r.model.c_str(),
                    r.res, r.steadyMs, r.steadyFps, r.steadyPasses.c_str(), r.viewMs, r.viewFps,
                    r.viewPasses.c_str(), r.lightMs, r.lightFps, r.lightPasses.c_str());
    std::printf("\n%-10s %4s %7s %10s %12s %9s\n", "model", "N", "rounds", "propagate", "dijkstra ms",
                "gpu/cpu");
    for (const Row& r : rows)
        std::printf("%-10.10s %4d %7u %s %12.3f %s\n", r.model.c_str(), r.res, r.rounds,
                    cell(r.passMs[3], 10, 3).c_str(), r.dijkstraMs, cell(r.ratio, 9, 3).c_str());
}

nlohmann::json toJson(const Row& r) {
    auto opt = [](const std::optional<double>& v) { return nlohmann::json(jsonNumber(v)); };
    nlohmann::json j = {
        {"model", r.model},
        {"source", r.source},
        {"device", r.device},
        {"res", r.res},
        {"deform", r.deform},
        {"dims", {r.dims.x, r.dims.y, r.dims.z}},
        {"triangles", r.triangles},
        {"lit_triangles", r.litTriangles},
        {"draw_triangles", r.drawTriangles},
        {"draw_pixels", r.drawPixels},
        {"solid", r.solid},
        {"surface", r.surface},
        {"sources", r.sources},
        {"setup_ms", r.setupMs},
        {"first_frame_ms", r.firstFrameMs},
        {"fps", r.fps},
        {"frame_ms", r.frameMs},
        {"frame_ms_min", r.frameMin},
        {"frame_ms_max", r.frameMax},
        {"timed_frame_ms", opt(r.timedFrameMs)},
        {"outside_passes_ms", opt(r.outsideMs)},
        {"steady_frame_ms", r.steadyMs},
        {"steady_fps", r.steadyFps},
        {"steady_passes", r.steadyPasses},
        {"view_frame_ms", r.viewMs},
        {"view_fps", r.viewFps},
        {"view_passes", r.viewPasses},
        {"light_frame_ms", r.lightMs},
        {"light_fps", r.lightFps},
        {"light_passes", r.lightPasses},
        {"res_choice", r.resChoice.empty() ? nlohmann::json(nullptr) : nlohmann::json(r.resChoice)},
        {"dijkstra_ms", r.dijkstraMs},
        {"ratio", opt(r.ratio)},
        {"propagation_rounds", r.rounds},
        {"submits", r.submits},
        {"draw_lighting", r.vertexLighting ? "vertex" : "pixel"},
        {"afr_devices", r.afrDevices},
        {"afr_frame_ms", opt(r.afrFrameMs)},
        {"afr_fps", opt(r.afrFps)},
        {"w_max_rel_diff", nlohmann::json(jsonNumber(r.wMaxRelDiff))},
    };
    for (int c = 0; c < kPassCount; ++c) {
        j[std::string(kPasses[c]) + "_ms"] = opt(r.passMs[c]);
        j[std::string(kPasses[c]) + "_ms_min"] = opt(r.passMinMs[c]);
    }
    return j;
}

std::string toCsv(const std::vector<Row>& rows) {
    std::vector<std::string> keys = {"model",     "res",           "deform",         "dims",
                                     "triangles", "lit_triangles", "draw_triangles", "draw_pixels",
                                     "solid",     "surface",       "setup_ms"};
    for (const char* p : kPasses)
        keys.push_back(std::string(p) + "_ms");
    for (const char* k :
         {"frame_ms", "frame_ms_min", "frame_ms_max", "fps", "outside_passes_ms", "steady_frame_ms",
          "steady_fps", "view_frame_ms", "view_fps", "afr_frame_ms", "afr_fps", "dijkstra_ms", "ratio",
          "propagation_rounds", "submits", "w_max_rel_diff"})
        keys.push_back(k);
    std::string out;
    for (size_t k = 0; k < keys.size(); ++k)
        out += (k ? "," : "") + keys[k];
    out += "\n";
    for (const Row& r : rows) {
        nlohmann::json j = toJson(r);
        j["dims"] =
            std::to_string(r.dims.x) + "x" + std::to_string(r.dims.y) + "x" + std::to_string(r.dims.z);
        for (size_t k = 0; k < keys.size(); ++k) {
            const nlohmann::json& v = j[keys[k]];
            out += k ? "," : "";
            if (v.is_string()) {
                std::string text = v.get<std::string>();
                for (size_t q = text.find('"'); q != std::string::npos; q = text.find('"', q + 2))
                    text.insert(q, 1, '"');
                out += "\"" + text + "\"";
            } else if (!v.is_null()) {
                out += v.dump();
            }
        }
        out += "\n";
    }
    return out;
}

} // namespace stepmap::bench
