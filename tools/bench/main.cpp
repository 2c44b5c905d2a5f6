// stepmap-bench: per-pass GPU times, frame times and the CPU Dijkstra reference for each
// (model, N), like the paper's Table 1.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli.h"
#include "render/alternate_frames.h"
#include "render/auto_res.h"
#include "res_option.h"
#include "gpu/context.h"
#include "reference/reference.h"
#include "render/renderer.h"
#include "scene/density.h"
#include "scene/json_output.h"
#include "scene/mesh_io.h"
#include "scene/npy.h"
#include "scene/scene.h"

namespace fs = std::filesystem;
using namespace stepmap;

namespace {

const char* kUsage = R"(usage: stepmap-bench [options]

Times the voxel step-map renderer (Ozawa et al.) per model and resolution N: setup, per-pass GPU
milliseconds (from the passes' timestamps), frame wall time and FPS, the part of the frame outside
every pass ("outside": host work, submission, waits, gaps between passes; median over the frames of
frame minus the sum of its passes, readback included), and the CPU Dijkstra reference on the same
voxel grid. Timestamps cost time too (lavapipe waits for the work before each one), so the frame
times and FPS come from frames run without them, and the pass times from as many frames again
with them ("timed": the median of those frames). The main table shows "full" frames, where every pass is forced to run
again each frame; the second shows the static steady state (the frame graph skips passes whose
inputs did not change), frames where only the camera moves and frames where only the light moves
(the passes that ran are listed); the third the ratio propagate (GPU) / Dijkstra (CPU). A progress
line per row goes to stderr. The main table also times the full frames rendered by two devices in
turn (--devices).

options:
  --models LIST     comma list: sphere, torus, plate, box (procedural); bunny, bunny_lo, dragon,
                    dragon_lo, buddha, buddha_lo (Stanford meshes from the assets folder:
                    $STEPMAP_ASSETS, else the source tree's assets/, else ./assets);
                    or .glb/.gltf paths. Default torus,sphere, plus bunny_lo when assets exist
  --scene FILE      time this scene file (mesh, material, light, camera and image size; --size
                    overrides the size) instead of --models; may be given more than once
  --res LIST        comma list of resolutions N >= 2 (default 16,32,64); "auto" in the list is N
                    chosen per model from the accuracy table, as stepmap-render --res auto does
                    (the choice and its reason go to stderr and into the JSON's res_choice)
  --budget-ms MS    "auto" entries (or, without --res, the one row per model) take the largest N
                    whose full frame fits MS milliseconds, timed first on this device (with "auto"
                    in --res: the smaller of that and the accuracy table's N)
  --frames K        frames measured per row and kind of frame; medians over them (default 20)
  --warmup W        frames run and discarded before measuring each kind (default 3)
  --size WxH        image size in pixels (default 800x600)
  --cutoff X        stop propagating where exp(-w) < X (default 1/1024; 0 = off)
  --density KIND    material density: none (homogeneous, the default), core or veins
                    (heterogeneous, 32^3 samples over the mesh's box; rows are named model/KIND)
  --technique T     voxel (the default: the voxel methods), thickness or screen-space (the
                    baselines engines ship: no voxel pass; docs/method.md); overrides the scene's
                    "technique"
  --propagation M   exact (the paper's step map, the default) or fluence (the diffusion solve on
                    the voxel grid; its pass is the fluence column, the rounds column its V-cycles);
                    rows are named model/fluence
  --fluence-terms L the fluence method's near-surface terms: all (the default), none or a
                    comma-separated list of unscattered, single and exit (stepmap-render --help);
                    with fluence only; rows are named model/fluence-L when not all
  --multi K         several step maps (propagation "multi"): one per light when the scene has
                    several lights, else K source clusters (1 to 8); rows are named model/multiK
  --rgb-together    RGB materials: propagate the three colour channels of a voxel together as a
                    vec3, one work item per brick, instead of one work item per channel (the
                    default); rows are named model/vec3
  --deform          deform the mesh every frame: a glTF file's own animation (skins, morph
                    targets) when it has one, else a twist (amplitude 0.8 rad, 0.5 cycles/s); the
                    full frames then advance the time by 1/60 s each, so the deform pass and
                    everything after it run every frame (deform_ms is that pass's GPU time)
  --vertex-lighting M the draw's lighting: off (every pixel, the default), on (every vertex: about
                    half the draw's rasterizer work on lavapipe for fine meshes, softer highlights
                    on coarse ones) or auto (per vertex on a CPU device while the triangles are at
                    most 8 pixels on screen); rows are named model/vertex-lit or model/auto-lit,
                    and the JSON's draw_lighting says which the draw used
  --lit-mesh M      the triangles voxelize and light read: full (the mesh's own, the default),
                    simplified (a copy within a fifth of a voxel of the surface, faster, the
                    image a few per cent darker) or auto (simplified when that keeps at most
                    half the triangles); rows are named model/simplified or model/auto-mesh
                    unless full, and the "lit" column and the JSON's lit_triangles say how many
                    triangles they read
  --draw-mesh M     the triangles the draw rasterizes: full (the mesh's own, the default),
                    simplified (the coarsest of a chain of simplified copies within a pixel of
                    the surface on screen) or auto (simplified on a CPU device, full elsewhere);
                    rows are named model/draw-simplified or model/draw-auto unless full, and
                    the "drawn" column and the JSON's draw_triangles say how many it drew
  --devices N       also time the full frames rendered by N devices in turn (alternate-frame
                    rendering, render/alternate_frames.h: a renderer per device, each on a thread
                    of its own, frame k on device k mod N; on lavapipe a device is a set of CPU
                    threads, and a second one fills the time the first leaves its cores idle):
                    columns "afr ms" and "afr fps", JSON afr_frame_ms and afr_fps (the median over
                    the frames of a whole turn's time per frame). 1 to 8, default 2; 1 turns it
                    off. Each frame is the one a single device draws; it is ready later.
                    Without --devices, a second device or renderer that cannot be made (too
                    little memory) drops the columns with a warning; with it, that is an error
  --json FILE       also write the rows as a JSON list (written atomically); besides the medians
                    (<pass>_ms) it holds each pass's fastest full frame (<pass>_ms_min), which
                    moves less than the median on a machine shared with other work, and
                    draw_pixels, how many of the image's pixels the last full frame's draw cleared
                    and rasterized (from the image's corner to the far corner of the object's)
  --csv FILE        also write the rows as CSV (written atomically)
  --device NAME     use the Vulkan device whose name contains NAME (also $STEPMAP_DEVICE)
  -h, --help        show this help

exit status: 0 on success, 1 on an error (one line on stderr), 2 on bad usage.
)";

int fail(const std::string& message) {
    std::fprintf(stderr, "stepmap-bench: error: %s\n", message.c_str());
    return 1;
}

int usageError(const std::string& message) {
    std::fprintf(stderr, "stepmap-bench: %s (see --help)\n", message.c_str());
    return 2;
}

std::vector<std::string> splitCommas(const std::string& s) {
    std::vector<std::string> parts;
    size_t start = 0;
    for (;;) {
        size_t comma = s.find(',', start);
        parts.push_back(s.substr(start, comma - start));
        if (comma == std::string::npos) return parts;
        start = comma + 1;
    }
}

// The table's pass columns, in pipeline order. A pass the renderer does not have prints "-".
constexpr const char* kPasses[] = {"deform", "voxelize", "light", "propagate", "fluence", "radiance", "shade", "draw"};
constexpr int kPassCount = int(std::size(kPasses));
constexpr const char* kStanford[] = {"bunny", "bunny_lo", "dragon", "dragon_lo", "buddha", "buddha_lo"};
constexpr const char* kProcedural[] = {"sphere", "torus", "plate", "box"};
constexpr int kMaxDevices = 8; // --devices

struct Model {
    std::string name;   // as given on the command line
    std::string source; // "procedural:<name>" or the glTF path
    Mesh mesh;
    std::shared_ptr<const Scene> scene; // --scene: the whole scene file, not just its mesh
};

struct Row {
    std::string model, source, device;
    std::string deform = "none"; // the deformer of the full frames
    int res = 0;
    glm::ivec3 dims{0};
    uint64_t drawPixels = 0;
    uint32_t triangles = 0, litTriangles = 0, drawTriangles = 0, solid = 0, surface = 0, sources = 0, rounds = 0, submits = 0;
    bool vertexLighting = false; // the draw lit the vertices (RenderOptions::vertexLighting)
    double setupMs = 0, firstFrameMs = 0;
    std::optional<double> passMs[kPassCount]; // medians over the full frames; empty: no such pass
    std::optional<double> passMinMs[kPassCount]; // the fastest full frame's time of each pass
    double frameMs = 0, frameMin = 0, frameMax = 0, fps = 0; // untimed full frames
    std::optional<double> timedFrameMs; // full frames with every pass timed
    // Median over the full frames of the frame's wall time minus the GPU time of all its passes
    // (the readback too): host work, submission, waits and the gaps between passes.
    std::optional<double> outsideMs;
    double steadyMs = 0, steadyFps = 0, viewMs = 0, viewFps = 0, lightMs = 0, lightFps = 0;
    // The full frames on `afrDevices` devices in turn (alternate-frame rendering): the median over
    // the measured frames of the time from the frame `afrDevices` before to this one, per frame.
    int afrDevices = 1;
    std::optional<double> afrFrameMs, afrFps;
    std::string steadyPasses, viewPasses, lightPasses; // what still ran in a static, camera-only, light-only frame
    std::string resChoice; // --res auto / --budget-ms: why this N
    double dijkstraMs = 0;
    std::optional<double> ratio;
    double wMaxRelDiff = 0; // GPU step map vs Dijkstra's, below the cutoff depth
};

double median(std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double msSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// The assets folder: $STEPMAP_ASSETS, else the source tree's assets/, else ./assets from the current
// folder. Empty when none exists.
fs::path findAssets(std::vector<std::string>& looked) {
    std::vector<fs::path> candidates;
    if (const char* env = std::getenv("STEPMAP_ASSETS"); env && *env) {
        candidates.emplace_back(env); // set: the only place to look
    } else {
        candidates.push_back(fs::path(STEPMAP_SOURCE_DIR) / "assets");
        candidates.emplace_back("assets");
    }
    std::error_code ec;
    for (const fs::path& c : candidates) {
        looked.push_back(c.lexically_normal().string());
        if (fs::is_directory(c, ec)) return c.lexically_normal();
    }
    return {};
}

Expected<Model> loadModel(const std::string& name, const fs::path& assets,
                          const std::vector<std::string>& looked) {
    Model m{name, "", {}};
    bool procedural =
        std::find(std::begin(kProcedural), std::end(kProcedural), name) != std::end(kProcedural);
    bool stanford = std::find(std::begin(kStanford), std::end(kStanford), name) != std::end(kStanford);
    fs::path path(name);
    if (procedural) {
        m.source = "procedural:" + name;
    } else if (stanford) {
        if (assets.empty()) {
            std::string where;
            for (const std::string& l : looked)
                where += (where.empty() ? "" : ", ") + l;
            return makeError("model \"" + name + "\": the assets folder was not found (looked in " + where +
                             "; set $STEPMAP_ASSETS)");
        }
        m.source = (assets / (name + ".glb")).string();
        if (!fs::exists(m.source))
            return makeError("model \"" + name + "\": " + m.source + " does not exist");
    } else if (path.extension() == ".glb" || path.extension() == ".gltf") {
        if (!fs::exists(path)) return makeError("model \"" + name + "\": no such file");
        m.source = name;
        m.name = path.stem().string(); // the table's name; the JSON's source keeps the path
    } else {
        return makeError("unknown model \"" + name +
                         "\" (known: sphere, torus, plate, box, bunny, bunny_lo, dragon, dragon_lo, buddha, "
                         "buddha_lo, or a .glb/.gltf path)");
    }
    auto mesh = loadMeshSource(m.source, {});
    if (!mesh) return makeError("model \"" + name + "\": " + mesh.error().message);
    m.mesh = std::move(*mesh);
    if (!procedural) normaliseMesh(m.mesh); // as stepmap-render --mesh: longest side 1, centred
    if (m.mesh.boundaryEdges > 0)
        std::fprintf(stderr,
                     "stepmap-bench: warning: %s: the mesh is not closed (%u boundary edges); voxelizing it by a vote "
                     "of ray parity along x, y and z\n",
                     m.source.c_str(), m.mesh.boundaryEdges);
    return m;
}

// A file we will write at the end: fail now, not after minutes of measuring. Probes by creating
// (and removing) a file beside it, since access() says yes to root even on read-only folders.
Status checkWritable(const std::string& option, const fs::path& path) {
    std::error_code ec;
    fs::path dir = path.parent_path().empty() ? fs::path(".") : path.parent_path();
    if (fs::is_directory(path, ec)) return makeError(option + " " + path.string() + ": is a folder");
    if (!fs::is_directory(dir, ec))
        return makeError(option + " " + path.string() + ": folder " + dir.string() + " does not exist");
    fs::path probe = path;
    probe += ".probe-" + std::to_string(getpid());
    std::FILE* f = std::fopen(probe.c_str(), "wb");
    if (!f) return makeError(option + " " + path.string() + ": folder " + dir.string() + " is not writable");
    std::fclose(f);
    fs::remove(probe, ec);
    return {};
}

struct Settings {
    int frames = 20, warmup = 3, dijkstraRuns = 3;
    glm::ivec2 size{800, 600};
    bool sizeGiven = false; // --size overrides a --scene file's image size
    float cutoff = -1.0f; // < 0: the scene's default
    bool deform = false;
    std::string density = "none";
    int multi = 0; // --multi: 0 when not given
    bool fluence = false; // --propagation fluence
    std::string technique; // --technique: empty keeps the scene's (voxel for the built-in models)
    std::string fluenceTerms; // --fluence-terms, empty = all
    bool termUnscattered = true, termSingle = true, termExit = true;
    bool rgbTogether = false;
    int vertexLighting = 0; // --vertex-lighting: RenderOptions::vertexLighting
    int litMesh = 0;        // --lit-mesh: RenderOptions::litMesh
    int drawMesh = 0;       // --draw-mesh: RenderOptions::drawMesh
    int devices = 2;        // --devices: renderers taking the full frames in turn (1: none)
    bool devicesGiven = false; // --devices was given: a device or renderer that cannot be made is an error, else a warning
};

// What --deform applies to a model: its own glTF animation, else a twist.
DeformSettings benchDeform(const Mesh& mesh) {
    DeformSettings d;
    if (mesh.animation && !mesh.animation->animations.empty()) {
        d.kind = DeformKind::Animation;
        d.speed = 1.0f;
    } else {
        d.kind = DeformKind::Twist;
        d.amplitude = 0.8f;
        d.speed = 0.5f;
    }
    return d;
}

// The scene a row times: the model's scene file, or the default scene with the model's mesh.
Scene benchScene(const Model& model, int res, const Settings& set) {
    Scene scene = model.scene ? *model.scene : defaultScene();
    if (!model.scene) {
        scene.mesh = model.mesh;
        scene.meshSource = model.source;
    }
    scene.resolution = res;
    if (!model.scene || set.sizeGiven) scene.imageSize = set.size;
    if (set.cutoff >= 0.0f) scene.propagation.cutoffRadiance = set.cutoff;
    if (set.multi > 0) {
        scene.propagation.method = PropagationMethod::Multi;
        scene.propagation.clusters = set.multi;
    }
    if (set.fluence) {
        scene.propagation.method = PropagationMethod::Fluence;
        scene.propagation.unscattered = set.termUnscattered;
        scene.propagation.singleScattering = set.termSingle;
        scene.propagation.directionalExit = set.termExit;
    }
    if (!set.technique.empty()) parseTechnique(set.technique, scene.technique.kind);
    if (set.deform) scene.deform = benchDeform(scene.mesh);
    if (set.density == "core") scene.material.density = bakeCoreDensity(scene.mesh.bounds(), 32, CoreDensity{});
    if (set.density == "veins") scene.material.density = bakeVeinDensity(scene.mesh.bounds(), 32, VeinDensity{});
    return scene;
}

// One row: setup, the first frame, W + K full frames, the CPU Dijkstra on the GPU's grid, then
// W + K static frames and W + K camera-only frames.
Expected<Row> measure(gpu::Context& ctx, const std::vector<gpu::Context*>& moreDevices, const Model& model, int res,
                      const Settings& set) {
    Scene scene = benchScene(model, res, set);

    Row row;
    row.deform = deformKindName(scene.deform.kind);
    row.model = model.name + (set.density == "none" ? "" : "/" + set.density) +
                (set.multi > 0 ? "/multi" + std::to_string(set.multi) : "") + (set.fluence ? "/fluence" + (set.fluenceTerms.empty() ? std::string() : "-" + set.fluenceTerms) : "") + (set.rgbTogether ? "/vec3" : "") +
                (set.vertexLighting == 1 ? "/vertex-lit" : set.vertexLighting == -1 ? "/auto-lit" : "") +
                (set.litMesh == 1 ? "/simplified" : set.litMesh == -1 ? "/auto-mesh" : "") +
                (set.drawMesh == 1 ? "/draw-simplified" : set.drawMesh == -1 ? "/draw-auto" : "");
    row.source = model.source;
    row.device = ctx.properties.deviceName;
    row.res = res;
    auto t0 = std::chrono::steady_clock::now();
    RenderOptions options;
    options.propagateRgbTogether = set.rgbTogether;
    options.vertexLighting = set.vertexLighting;
    options.litMesh = set.litMesh;
    options.drawMesh = set.drawMesh;
    auto created = Renderer::create(ctx, scene, options);
    if (!created) return makeError(model.name + " N=" + std::to_string(res) + ": " + created.error().message);
    row.setupMs = msSince(t0);
    Renderer& r = **created;

    // Runs W + K frames, `change` before each, none of them timing its passes; returns the K
    // measured wall times. `requireAll`: every pass must have run (the forced frames). With
    // `timed`, each of those frames is followed by one more (after `change` again) that times its
    // passes: each pass's GPU ms go to perPass, the frame's wall time to timed->wall and its part
    // outside the passes to timed->outside. The timestamps themselves cost lavapipe several ms a
    // frame, so the frame times come from the untimed frames; taking the two kinds in turn keeps
    // a slow spell of the machine from falling on one kind only.
    struct Timed {
        std::vector<double> perPass[kPassCount];
        std::vector<double> wall, outside;
    };
    auto runFrames = [&](auto change, bool requireAll, Timed* timed = nullptr) -> Expected<std::vector<double>> {
        std::vector<double> wall;
        for (int i = 0; i < set.warmup + set.frames; ++i) {
            for (int kind = 0; kind < (timed ? 2 : 1); ++kind) {
                const bool timing = kind == 1;
                r.setPassTiming(timing);
                change();
                auto start = std::chrono::steady_clock::now();
                Status s = r.renderFrame();
                double ms = msSince(start);
                if (!s) return makeError(model.name + " N=" + std::to_string(res) + ": " + s.error().message);
                if (requireAll)
                    for (const PassTiming& p : r.stats().passes)
                        if (!p.ran)
                            return makeError(
                                "pass " + p.name +
                                " did not run in a forced full frame: the measurement would be wrong");
                if (i < set.warmup) continue;
                if (!timing) {
                    wall.push_back(ms);
                    continue;
                }
                double inPasses = 0.0;
                for (const PassTiming& p : r.stats().passes) inPasses += p.gpuMs;
                timed->wall.push_back(ms);
                timed->outside.push_back(ms - inPasses);
                for (int c = 0; c < kPassCount; ++c)
                    for (const PassTiming& p : r.stats().passes)
                        if (p.name == kPasses[c]) timed->perPass[c].push_back(p.gpuMs);
            }
        }
        return wall;
    };
    auto ranPasses = [&] {
        std::string ran;
        for (const PassTiming& p : r.stats().passes)
            if (p.ran) ran += (ran.empty() ? "" : "+") + p.name;
        return ran;
    };

    // The first frame alone: it also pays for first use of every pipeline and buffer.
    t0 = std::chrono::steady_clock::now();
    if (Status s = r.renderFrame(); !s)
        return makeError(model.name + " N=" + std::to_string(res) + ": " + s.error().message);
    row.firstFrameMs = msSince(t0);

    // (a) Full frames. setTransform with the unchanged transform touches the geometry-dependent
    // parameters (view, light, medium), and voxelize reads `medium`, so every pass runs again.
    // Deforming: the time moves on by 1/60 s instead, which re-runs deform and everything after it.
    // The untimed frames give the frame times, the timed ones between them the passes' times.
    Timed timedFull;
    auto full = runFrames(
        [&] {
            if (set.deform)
                r.setTime(r.time() + 1.0 / 60.0);
            else
                r.setTransform(scene.transform);
        },
        true, &timedFull);
    if (!full) return full.error();
    std::vector<double>& frameMs = *full;
    const FrameStats& st = r.stats();
    row.dims = st.grid.dims;
    row.triangles = st.triangles;
    row.litTriangles = st.litTriangles;
    row.drawTriangles = st.drawTriangles;
    row.drawPixels = st.drawPixels;
    row.solid = st.solidVoxels;
    row.surface = st.surfaceVoxels;
    row.sources = st.sourceVoxels;
    row.rounds = scene.propagation.fluence() ? st.fluenceCycles : st.propagationRounds;
    row.submits = st.submits;
    row.vertexLighting = st.vertexLighting;
    row.frameMs = median(frameMs);
    row.frameMin = *std::min_element(frameMs.begin(), frameMs.end());
    row.frameMax = *std::max_element(frameMs.begin(), frameMs.end());
    row.fps = 1000.0 / row.frameMs;
    if (ctx.hasTimestamps) {
        row.outsideMs = median(timedFull.outside);
        row.timedFrameMs = median(timedFull.wall);
    }
    for (int c = 0; c < kPassCount; ++c) {
        const std::vector<double>& ms = timedFull.perPass[c];
        if (!ms.empty() && ctx.hasTimestamps) {
            row.passMs[c] = median(ms);
            row.passMinMs[c] = *std::min_element(ms.begin(), ms.end());
        }
    }

    // The CPU reference on this very grid (same solid, cost and sources), before the static
    // frames so the GPU's step map is the one the full frames computed. The baseline techniques
    // have no grid.
    if (scene.technique.voxel()) {
        auto grid = r.readGrid();
        if (!grid)
            return makeError(model.name + " N=" + std::to_string(res) +
                             ": reading the grid: " + grid.error().message);
        std::vector<float> gpuW = grid->w;
        std::vector<double> dijkstraMs;
        for (int i = 0; i < set.dijkstraRuns; ++i) {
            t0 = std::chrono::steady_clock::now();
            reference::propagate(scene.propagation, *grid);
            dijkstraMs.push_back(msSince(t0));
        }
        row.dijkstraMs = median(dijkstraMs);
        int propagateColumn = 3;
        if (row.passMs[propagateColumn] && row.dijkstraMs > 0)
            row.ratio = *row.passMs[propagateColumn] / row.dijkstraMs;
        const float cutoffDepth = scene.propagation.cutoffDepth();
        for (size_t i = 0; i < gpuW.size(); ++i) {
            float cpu = grid->w[i], gpu = gpuW[i];
            double d = cpu < cutoffDepth ? std::fabs(double(gpu) - cpu) / std::max(std::fabs(double(cpu)), 1e-6)
                                         : (gpu < cutoffDepth ? std::numeric_limits<double>::infinity() : 0.0);
            row.wMaxRelDiff = std::max(row.wMaxRelDiff, d);
        }
        if (row.wMaxRelDiff > 1e-4)
            std::fprintf(
                stderr,
                "stepmap-bench: warning: %s N=%d: GPU step map differs from Dijkstra's (max relative %.3g)\n",
                model.name.c_str(), res, row.wMaxRelDiff);
    }

    // (b) The static steady state: nothing changes, the frame graph skips what it can.
    auto steady = runFrames([] {}, false);
    if (!steady) return steady.error();
    row.steadyPasses = ranPasses();
    row.steadyMs = median(*steady);
    row.steadyFps = 1000.0 / row.steadyMs;

    // (c) Only the view changes (an orbiting camera over a static object): draw + readback.
    auto view = runFrames([&] { r.setCamera(scene.camera); }, false);
    if (!view) return view.error();
    row.viewPasses = ranPasses();
    row.viewMs = median(*view);
    row.viewFps = 1000.0 / row.viewMs;

    // (d) Only the light moves (a static mesh): everything but voxelize reruns.
    DirectionalLight moving = scene.light;
    int step = 0;
    auto lit = runFrames(
        [&] {
            float angle = 0.02f * float(++step);
            moving.direction = glm::normalize(scene.light.direction + glm::vec3(std::sin(angle), 0.0f, 0.0f) * 0.2f);
            r.setLight(moving);
        },
        false);
    if (!lit) return lit.error();
    row.lightPasses = ranPasses();
    row.lightMs = median(*lit);
    row.lightFps = 1000.0 / row.lightMs;

    // (e) The full frames of (a) again, untimed, with alternate-frame rendering
    // (render/alternate_frames.h): this renderer and one more on each further device take the
    // frames in turn, each on a thread of its own, so one frame's passes run while the frame
    // before it is drawn. Each frame is the one a single renderer would draw.
    if (!moreDevices.empty()) {
        std::vector<std::unique_ptr<Renderer>> more;
        std::vector<Renderer*> turn{&r};
        for (gpu::Context* device : moreDevices) {
            auto another = Renderer::create(*device, scene, options);
            if (!another) {
                if (set.devicesGiven)
                    return makeError(model.name + " N=" + std::to_string(res) + ", another device: " + another.error().message);
                // Without --devices, a row that does not fit a second time (device memory) keeps
                // its one-device figures.
                std::fprintf(stderr, "stepmap-bench: warning: %s N=%d: no alternate-frame timing: %s\n", model.name.c_str(), res,
                             another.error().message.c_str());
                return row;
            }
            // Its first frame pays for the first use of its pipelines and buffers, as (a)'s does.
            if (Status s = (*another)->renderFrame(); !s)
                return makeError(model.name + " N=" + std::to_string(res) + ", another device: " + s.error().message);
            turn.push_back(another->get());
            more.push_back(std::move(*another));
        }
        // Untimed, and lit by the scene's light (part (d) moved this renderer's), once for all frames.
        for (Renderer* each : turn) {
            each->setPassTiming(false);
            each->setLight(scene.light);
        }
        auto frames = AlternateFrames::create(turn);
        if (!frames) return frames.error();
        const double start = r.time();
        const int total = set.warmup + set.frames;
        int submitted = 0;
        // Frame k sets, deforming, the time start + (k + 1) / 60 s, else the unchanged transform,
        // so that every pass runs again.
        auto submitNext = [&] {
            const int k = submitted++;
            (*frames)->submit([&scene, &set, start, k](Renderer& each) -> Status {
                if (set.deform)
                    each.setTime(start + double(k + 1) / 60.0);
                else
                    each.setTransform(scene.transform);
                return {};
            });
        };
        // Two frames queued per device, so that no device waits for another's frame to be collected
        // (the frames come back in order, as a viewer would show them).
        for (size_t i = 0; i < 2 * turn.size() && submitted < total; ++i) submitNext();
        std::vector<double> doneMs;
        t0 = std::chrono::steady_clock::now();
        while ((*frames)->inFlight() > 0) {
            auto frame = (*frames)->wait();
            if (!frame) return frame.error();
            if (!frame->status)
                return makeError(model.name + " N=" + std::to_string(res) + ": " + frame->status.error().message);
            for (const PassTiming& p : frame->stats.passes)
                if (!p.ran)
                    return makeError("pass " + p.name +
                                     " did not run in a forced full frame of alternate-frame rendering: the "
                                     "measurement would be wrong");
            doneMs.push_back(msSince(t0));
            if (submitted < total) submitNext();
        }
        frames->reset(); // stops the threads before the renderers go
        // One frame's share of a whole turn (n frames, one per device), so that the uneven spacing of
        // frames finishing close together on different devices averages out within the turn.
        const size_t n = turn.size();
        std::vector<double> perFrame;
        for (size_t k = std::max<size_t>(size_t(set.warmup), n); k < doneMs.size(); ++k)
            perFrame.push_back((doneMs[k] - doneMs[k - n]) / double(n));
        if (perFrame.empty() && doneMs.size() >= 2)
            perFrame.push_back((doneMs.back() - doneMs.front()) / double(doneMs.size() - 1));
        row.afrDevices = int(n);
        if (!perFrame.empty()) {
            row.afrFrameMs = median(perFrame);
            row.afrFps = 1000.0 / *row.afrFrameMs;
        }
    }
    return row;
}

std::string cell(const std::optional<double>& v, int width, int precision) {
    char buf[64];
    if (v)
        std::snprintf(buf, sizeof buf, "%*.*f", width, precision, *v);
    else
        std::snprintf(buf, sizeof buf, "%*s", width, "-");
    return buf;
}

void printTables(const std::vector<Row>& rows, const Settings& set) {
    std::printf("full frames (every pass forced each frame%s), %dx%d, median of %d after the first frame and "
                "%d warm-up; GPU ms per pass\n",
                set.deform ? "; the mesh deforms every frame: its glTF animation, else a twist" : "", set.size.x, set.size.y,
                set.frames, set.warmup);
    if (set.devices > 1)
        std::printf("afr: the same full frames rendered by %d devices in turn (alternate-frame rendering), ms per frame and "
                    "FPS\n",
                    set.devices);
    std::printf("%-10s %4s %7s %7s %7s %-11s %8s %8s %8s", "model", "N", "tris", "lit", "drawn", "grid", "solid", "surface",
                "setup");
    for (const char* p : kPasses)
        std::printf(" %9.9s", p);
    std::printf(" %9s %8s %8s %7s %8s %8s %8s %7s\n", "frame", "min", "max", "fps", "timed", "outside", "afr ms", "afr fps");
    for (const Row& r : rows) {
        char dims[32];
        std::snprintf(dims, sizeof dims, "%dx%dx%d", r.dims.x, r.dims.y, r.dims.z);
        std::printf("%-10.10s %4d %7u %7u %7u %-11s %8u %8u %8.1f", r.model.c_str(), r.res, r.triangles, r.litTriangles,
                    r.drawTriangles, dims, r.solid, r.surface, r.setupMs);
        for (int c = 0; c < kPassCount; ++c)
            std::printf(" %s", cell(r.passMs[c], 9, 3).c_str());
        std::printf(" %9.2f %8.2f %8.2f %7.1f %s %s %s %s\n", r.frameMs, r.frameMin, r.frameMax, r.fps,
                    cell(r.timedFrameMs, 8, 2).c_str(), cell(r.outsideMs, 8, 2).c_str(), cell(r.afrFrameMs, 8, 2).c_str(),
                    cell(r.afrFps, 7, 1).c_str());
    }
    std::printf("\nstatic frames (nothing changes), camera-only and light-only frames, and the CPU reference "
                "(single-threaded Dijkstra,\n"
                "median of %d, on the GPU's grid); gpu/cpu = propagate GPU ms / Dijkstra ms\n",
                set.dijkstraRuns);
    std::printf("%-10s %4s %9s %8s %-10s %9s %8s %-14s %8s %8s %-s\n", "model", "N", "static ms", "fps",
                "runs", "camera ms", "fps", "runs", "light ms", "fps", "runs");
    for (const Row& r : rows)
        std::printf("%-10.10s %4d %9.2f %8.1f %-10s %9.2f %8.1f %-14s %8.2f %8.1f %s\n", r.model.c_str(), r.res,
                    r.steadyMs, r.steadyFps, r.steadyPasses.c_str(), r.viewMs, r.viewFps, r.viewPasses.c_str(),
                    r.lightMs, r.lightFps, r.lightPasses.c_str());
    std::printf("\n%-10s %4s %7s %10s %12s %9s\n", "model", "N", "rounds", "propagate", "dijkstra ms", "gpu/cpu");
    for (const Row& r : rows)
        std::printf("%-10.10s %4d %7u %s %12.3f %s\n", r.model.c_str(), r.res, r.rounds, cell(r.passMs[3], 10, 3).c_str(),
                    r.dijkstraMs, cell(r.ratio, 9, 3).c_str());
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
    std::vector<std::string> keys = {"model", "res", "deform", "dims", "triangles", "lit_triangles", "draw_triangles", "draw_pixels", "solid", "surface", "setup_ms"};
    for (const char* p : kPasses)
        keys.push_back(std::string(p) + "_ms");
    for (const char* k :
         {"frame_ms", "frame_ms_min", "frame_ms_max", "fps", "outside_passes_ms", "steady_frame_ms", "steady_fps", "view_frame_ms",
          "view_fps", "afr_frame_ms", "afr_fps", "dijkstra_ms", "ratio", "propagation_rounds", "submits", "w_max_rel_diff"})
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

} // namespace

int main(int argc, char** argv) {
    Settings set;
    std::vector<std::string> modelNames, sceneFiles;
    std::vector<int> resolutions = {16, 32, 64}; // 0: "auto"
    ResolutionRequest autoRequest;                // what an "auto" entry asks for
    bool resGiven = false;
    std::string jsonPath, csvPath, device;
    bool deform = false;
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
        if (a == "-h" || a == "--help") {
            std::fputs(kUsage, stdout);
            return 0;
        } else if (a == "--deform") {
            deform = true;
        } else if (a == "--rgb-together") {
            set.rgbTogether = true;
        } else if (a == "--models" || a == "--res" || a == "--frames" || a == "--warmup" || a == "--size" ||
                   a == "--cutoff" || a == "--density" || a == "--json" || a == "--csv" || a == "--device" ||
                   a == "--scene" || a == "--budget-ms" || a == "--multi" || a == "--vertex-lighting" ||
                   a == "--lit-mesh" || a == "--draw-mesh" || a == "--devices" || a == "--propagation" || a == "--technique" ||
                   a == "--fluence-terms") {
            if (i + 1 >= argc) return usageError(a + " needs a value");
            std::string v = argv[++i];
            if (a == "--scene") {
                sceneFiles.push_back(v);
            } else if (a == "--models") {
                modelNames = splitCommas(v);
                for (const std::string& m : modelNames)
                    if (m.empty()) return usageError("--models: empty name in \"" + v + "\"");
            } else if (a == "--res") {
                resolutions.clear();
                resGiven = true;
                for (const std::string& n : splitCommas(v)) {
                    int res = 0;
                    if (n == "auto") {
                        autoRequest.automatic = true;
                        resolutions.push_back(0);
                        continue;
                    }
                    if (!cli::parseInt(n, res))
                        return usageError("--res: \"" + n + "\" in \"" + v + "\" is not an integer or \"auto\"");
                    if (res < 2) return fail("--res " + v + ": every N must be at least 2, got " + n);
                    resolutions.push_back(res);
                }
            } else if (a == "--budget-ms") {
                if (Status ok = cli::parseBudgetValue(v, autoRequest); !ok) return fail(ok.error().message);
            } else if (a == "--frames" || a == "--warmup") {
                int n = 0;
                if (!cli::parseInt(v, n)) return usageError(a + ": \"" + v + "\" is not an integer");
                if (a == "--frames" && n < 1) return fail("--frames " + v + ": must be at least 1");
                if (a == "--warmup" && n < 0) return fail("--warmup " + v + ": must be at least 0");
                (a == "--frames" ? set.frames : set.warmup) = n;
            } else if (a == "--size") {
                int w = 0, h = 0;
                if (!cli::parseSize(v, w, h))
                    return usageError("--size: expected WxH, got \"" + v + "\"");
                if (w <= 0 || h <= 0 || w > 16384 || h > 16384)
                    return fail("--size " + v + ": width and height must be in 1..16384");
                set.size = {w, h};
                set.sizeGiven = true;
            } else if (a == "--cutoff") {
                if (!cli::parseFloat(v, set.cutoff) || !(set.cutoff >= 0.0f && set.cutoff < 1.0f))
                    return fail("--cutoff " + v + ": must be a number in [0, 1)");
            } else if (a == "--vertex-lighting") {
                if (!cli::parseVertexLighting(v, set.vertexLighting))
                    return usageError("--vertex-lighting: expected off, on or auto, got \"" + v + "\"");
            } else if (a == "--lit-mesh") {
                if (!cli::parseMeshChoice(v, set.litMesh))
                    return usageError("--lit-mesh: expected full, simplified or auto, got \"" + v + "\"");
            } else if (a == "--draw-mesh") {
                if (!cli::parseMeshChoice(v, set.drawMesh))
                    return usageError("--draw-mesh: expected full, simplified or auto, got \"" + v + "\"");
            } else if (a == "--devices") {
                if (!cli::parseInt(v, set.devices)) return usageError("--devices: \"" + v + "\" is not an integer");
                if (set.devices < 1 || set.devices > kMaxDevices)
                    return fail("--devices " + v + ": must be a device count from 1 to " + std::to_string(kMaxDevices));
                set.devicesGiven = true;
            } else if (a == "--technique") {
                Technique t;
                if (!parseTechnique(v, t)) return usageError("--technique: expected " + std::string(kTechniqueNames) + ", got \"" + v + "\"");
                set.technique = v;
            } else if (a == "--propagation") {
                if (v != "exact" && v != "fluence") return usageError("--propagation: expected exact or fluence, got \"" + v + "\"");
                set.fluence = v == "fluence";
            } else if (a == "--fluence-terms") {
                if (!cli::parseFluenceTerms(v, set.termUnscattered, set.termSingle, set.termExit))
                    return usageError("--fluence-terms: expected all, none or a list of unscattered, single and exit, got \"" + v + "\"");
                set.fluenceTerms = v == "all" ? "" : v;
            } else if (a == "--multi") {
                if (!cli::parseInt(v, set.multi) || set.multi < 1 || set.multi > kMaxSourceClusters)
                    return fail("--multi " + v + ": must be a cluster count from 1 to 8");
            } else if (a == "--density") {
                if (v != "none" && v != "core" && v != "veins")
                    return fail("--density " + v + ": must be none, core or veins");
                set.density = v;
            } else if (a == "--json")
                jsonPath = v;
            else if (a == "--csv")
                csvPath = v;
            else
                device = v;
        } else {
            return usageError(a[0] == '-' ? "unknown option " + a : "unexpected argument " + a);
        }
    }
    set.deform = deform;
    if (autoRequest.budgetMs >= 0.0) {
        if (!resGiven)
            resolutions = {0};
        else if (!autoRequest.automatic)
            return usageError("--budget-ms chooses N itself: give it without --res, or with \"auto\" in --res");
    }
    for (const auto& [option, path] : {std::pair{"--json", jsonPath}, std::pair{"--csv", csvPath}}) {
        if (path.empty()) continue;
        Status s = checkWritable(option, path);
        if (!s) return fail(s.error().message);
    }

    std::vector<std::string> looked;
    fs::path assets = findAssets(looked);
    if (!sceneFiles.empty() && !modelNames.empty()) return usageError("--scene and --models cannot be combined");
    if (!set.fluenceTerms.empty() && !set.fluence) return usageError("--fluence-terms is only for --propagation fluence");
    if (modelNames.empty() && sceneFiles.empty()) {
        modelNames = {"torus", "sphere"};
        if (!assets.empty() && fs::exists(assets / "bunny_lo.glb")) modelNames.push_back("bunny_lo");
    }
    std::vector<Model> models;
    for (const std::string& name : modelNames) {
        auto m = loadModel(name, assets, looked);
        if (!m) return fail(m.error().message);
        models.push_back(std::move(*m));
    }
    for (const std::string& file : sceneFiles) {
        auto loaded = loadSceneFile(file);
        if (!loaded) return fail(loaded.error().message);
        Model m;
        m.name = fs::path(file).stem().string();
        m.source = file;
        m.scene = std::make_shared<const Scene>(std::move(*loaded));
        models.push_back(std::move(m));
    }

    gpu::ContextOptions copt;
    copt.deviceSubstring = device;
    auto ctx = gpu::createContext(copt);
    if (!ctx) return fail(ctx.error().message);
    if (!(*ctx)->hasTimestamps)
        std::fprintf(stderr,
                     "stepmap-bench: warning: %s has no GPU timestamps; per-pass times are not available\n",
                     (*ctx)->properties.deviceName);
    std::fprintf(stderr, "stepmap-bench: device %s\n", (*ctx)->properties.deviceName);
    // --devices: one more context (lavapipe: a device with threads of its own) per further device.
    // Without --devices, a second device that cannot be made only drops the afr columns.
    std::vector<gpu::Context*> moreDevices;
    for (int d = 1; d < set.devices; ++d) {
        auto another = gpu::createContext(copt);
        if (another) {
            moreDevices.push_back(*another);
            continue;
        }
        for (gpu::Context* c : moreDevices) gpu::destroyContext(c);
        moreDevices.clear();
        if (set.devicesGiven) {
            gpu::destroyContext(*ctx);
            return fail("--devices " + std::to_string(set.devices) + ": " + another.error().message);
        }
        std::fprintf(stderr, "stepmap-bench: warning: no second device for alternate-frame rendering (%s); timing one device only\n",
                     another.error().message.c_str());
        set.devices = 1;
        break;
    }

    std::vector<Row> rows;
    int code = 0;
    size_t total = models.size() * resolutions.size(), done = 0;
    auto started = std::chrono::steady_clock::now();
    for (const Model& model : models) {
        for (int res : resolutions) {
            std::string why;
            if (res == 0) { // "auto": choose N for this model's scene, as stepmap-render --res auto does
                auto choice = chooseResolution(**ctx, benchScene(model, 32, set), RenderOptions{}, autoRequest,
                                               [&](const std::string& line) {
                                                   std::fprintf(stderr, "stepmap-bench: %s: %s\n", model.name.c_str(),
                                                                line.c_str());
                                               });
                if (!choice) {
                    code = fail(model.name + ": " + choice.error().message);
                    break;
                }
                res = choice->resolution;
                why = choice->reason;
                for (size_t start = 0; start < why.size();) {
                    size_t end = std::min(why.find('\n', start), why.size());
                    std::fprintf(stderr, "stepmap-bench: %s: %s\n", model.name.c_str(), why.substr(start, end - start).c_str());
                    start = end + 1;
                }
            }
            std::fprintf(stderr, "stepmap-bench: [%zu/%zu] %s N=%d (%.0f s so far)\n", ++done, total,
                         model.name.c_str(), res, msSince(started) / 1000.0);
            auto row = measure(**ctx, moreDevices, model, res, set);
            if (!row) {
                code = fail(row.error().message);
                break;
            }
            row->resChoice = why;
            rows.push_back(std::move(*row));
        }
        if (code) break;
    }
    for (gpu::Context* c : moreDevices) gpu::destroyContext(c);
    gpu::destroyContext(*ctx);
    if (code) return code;

    printTables(rows, set);
    if (!jsonPath.empty()) {
        nlohmann::json list = nlohmann::json::array();
        for (const Row& r : rows)
            list.push_back(toJson(r));
        Status s = writeJsonFile(jsonPath, list);
        if (!s) return fail(s.error().message);
    }
    if (!csvPath.empty()) {
        std::string text = toCsv(rows);
        Status s = writeFileAtomically(csvPath, text.data(), text.size());
        if (!s) return fail(s.error().message);
    }
    return 0;
}
