// stepmap-render: render a scene headless to PNG or EXR.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>

#include "cli.h"
#include "res_option.h"
#include "gpu/context.h"
#include "render/auto_res.h"
#include "render/grid_dump.h"
#include "render/image_io.h"
#include "render/image_look.h"
#include "render/renderer.h"
#include "render/scene_dump.h"
#include "scene/framing.h"
#include "scene/material_presets.h"
#include "scene/mesh_io.h"
#include "scene/output_files.h"
#include "scene/scene.h"

namespace {

const char* kUsage = R"(usage: stepmap-render [scene.json] [options]

Renders a translucent object with the voxel step map (Ozawa et al.) headless, to PNG or EXR.
With no scene file it renders the default scene: the Stanford bunny (from the assets folder,
$STEPMAP_ASSETS or the source tree's assets/) in skin (skin1), 60 mm tall, framed and back-lit, by the
fluence method with --exposure auto; the built-in torus where there is no assets folder. The
default scene and --mesh use the fluence method and --exposure auto unless the command line picks
a method (--propagation, --softmin, --multi, --calibration) or an exposure or tone map.

options:
  --out FILE          output image, .png (8-bit sRGB) or .exr (linear half float);
                      default stepmap.png
  --mesh FILE         render this glTF mesh (.glb/.gltf), normalised to a longest side of 1, in its
                      own orientation, framed: the camera fitted to it from a three-quarter view,
                      the light behind it and to the side (the default scene's material and
                      method); replaces the scene's mesh, transform, camera and lights
  --material NAME     a measured material by name (Jensen et al. 2001): apple, chicken1, chicken2,
                      cream, ketchup, marble, potato, skimmilk, skin1, skin2 or wholemilk, for an
                      object --size-mm long; "--material list" prints them with their values
  --size-mm S         the object's real size (its longest side) in millimetres for --material
                      (default 50)
  --exposure EV       PNG output: multiply the image by 2^EV (-20 to 20, default 0), or auto: the
                      largest exposure that leaves at most 1.5 % of the object's pixels at full scale
                      and their mean level at most 55 % (printed on stderr). EXR stays linear
  --tonemap T         PNG output: none (clip; the default), neutral (Khronos PBR Neutral; the
                      default with --exposure auto) or aces (ACES filmic), after the exposure
  --res N             voxels across the object's longest side (N >= 2; the grid adds 1 voxel of
                      padding on each side)
  --res auto          choose N from the accuracy table (docs/accuracy/auto_res.md): the smallest N
                      whose mean FLIP against path-traced references of this kind of scene (light
                      from the back / side / front, thin or bulky, homogeneous or heterogeneous)
                      is within 5 % of the best N's; prints the kind and the figures
  --budget-ms MS      choose the largest N whose full frame (every pass run) takes at most MS
                      milliseconds, timed here on this device (a few frames per candidate N); with
                      --res auto the smaller of the two bounds; prints the measured times
  --scene-kind        print the kind of scene --res auto sees (e.g. back/bulky/homogeneous) and
                      the light's angle from the view, and exit
  --size WxH          image size in pixels (default 256x256, or the scene's)
  --cutoff X          stop propagating where exp(-w) < X (default 1/1024; 0 = off, exact everywhere)
  --msaa N            multisampling: 1, 2, 4 or 8 samples (default 1)
  --vertex-lighting M draw lighting: off (every pixel, the default), on (every vertex: faster on
                      lavapipe, softer highlights on a coarse mesh) or auto (per vertex on a CPU
                      device while the triangles are at most 8 pixels on screen)
  --lit-mesh M        the triangles the voxel grid is built and lit from: full (the mesh's own,
                      the default), simplified (a copy within a fifth of a voxel of the surface:
                      voxelize and light several times faster for a fine mesh, the image a few
                      per cent darker) or auto (simplified when that keeps at most half the
                      triangles); the draw always takes the whole mesh
  --draw-mesh M       the triangles the draw rasterizes: full (the mesh's own, the default),
                      simplified (the coarsest of a chain of simplified copies that stays within
                      a pixel of the surface on screen: a faster draw for a fine mesh on
                      lavapipe, the silhouette and highlights a few levels apart) or auto
                      (simplified on a CPU device such as lavapipe, full elsewhere)
  --time T            seconds into the deformation (default 0, or the scene's "time")
  --deform KIND       deform the mesh: none, twist, bend, breathe, or animation (the glTF file's own
                      skins and morph targets, all its animations at once); overrides the scene's
  --amplitude A       deformer amplitude (twist/bend: radians end to end; breathe: relative size change)
  --speed S           deformer cycles per second (animation: playback rate, 1 = the file's timing)
  --reference-cpu     run voxelize, light, propagate, radiance and shade on the CPU reference
                      path instead of the GPU (the draw still uses Vulkan)
  --dump-grid DIR     write the voxel grid as NumPy .npy files (solid, surface, a, w, cost) and
                      grid.json into DIR
  --dump-scene DIR    write the resolved scene for an external renderer into DIR: mesh.ply (world
                      space), scene.json (medium, light, camera) and density.npy when heterogeneous
                      (tools/reference renders it with Mitsuba)
  --calibration NAME  paper, paper_scaled or diffusion: how sigma_s, sigma_a become step cost and
                      exp(-w) becomes radiance (docs/accuracy.md); overrides material.calibration
  --technique T       voxel (the default: the voxel methods below), thickness or screen-space: the
                      baselines real-time engines ship, with no voxel pass (docs/method.md,
                      "Baseline techniques"); overrides the scene's "technique"
  --propagation M     exact, softmin, multi or fluence: the paper's step map, its soft-min or
                      several-map variants (temperature and count from --softmin / --multi, else
                      0.05 and 4), or the fluence method (a diffusion solve on the voxel grid, in
                      absolute units: no calibration); overrides the scene's "propagation"
  --fluence-terms L   the fluence method's near-surface terms: all (the default), none (the
                      diffusion solve alone) or a comma-separated list of unscattered (light that
                      crosses a thin part unscattered does not feed the diffusion), single (single
                      scattering marched below each vertex) and exit (the diffusion's directional
                      exit, (2 + 3 cos) / 4); needs --propagation fluence or a fluence scene
  --softmin T         soft-min propagation at temperature T (optical depth, 0 to 10; 0 = the exact
                      step map): near-shortest paths add up; overrides the scene's "propagation"
  --multi K           several step maps summed in radiance: one per light when the scene has
                      several lights, else K clusters (1 to 8; 1 = the paper's step map) of the
                      light's entry points, each weighted by its share of the entering light;
                      overrides the scene's "propagation"
  --stats             print per-pass GPU milliseconds, voxel counts and GPU buffer memory
  --device NAME       use the Vulkan device whose name contains NAME (also $STEPMAP_DEVICE)
  --validation        enable the Vulkan validation layers (also $STEPMAP_VALIDATION=1)
  -h, --help          show this help

exit status: 0 on success, 1 on an error (one line on stderr saying what and where), 2 on bad usage.
)";

int fail(const std::string& message) {
    std::fprintf(stderr, "stepmap-render: error: %s\n", message.c_str());
    return 1;
}

// The default scene of a first run: the Stanford bunny from the assets folder ($STEPMAP_ASSETS,
// else the source tree's assets/), framed, in skin (the skin1 preset); false (the built-in torus stays) without it.
constexpr double kShowcaseSizeMm = 60.0;
bool loadShowcase(stepmap::Scene& scene) {
    const char* env = std::getenv("STEPMAP_ASSETS");
    const std::filesystem::path folder = env && *env ? std::filesystem::path(env) : std::filesystem::path(STEPMAP_ASSETS_DIR);
    const std::filesystem::path file = folder / "bunny.glb";
    std::error_code ec;
    if (!std::filesystem::is_regular_file(file, ec)) return false;
    auto mesh = stepmap::loadGltf(file);
    if (!mesh) return false;
    stepmap::normaliseMesh(*mesh);
    scene.mesh = std::move(*mesh);
    scene.meshSource = file.string();
    return true;
}

// --exposure / --tonemap: PNG output only (EXR stays linear); auto exposure says what it chose.
stepmap::Status applyLook(std::vector<float>& rgba, glm::vec3 background, const stepmap::ImageLook& look, const std::string& outPath) {
    std::string ext = std::filesystem::path(outPath).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    if (ext != ".png") {
        std::fprintf(stderr, "stepmap-render: note: --exposure and --tonemap apply to PNG output; %s stays linear\n", outPath.c_str());
        return {};
    }
    stepmap::AutoExposure chosen;
    stepmap::applyImageLook(rgba, background, look, &chosen);
    if (look.autoExposure)
        std::fprintf(stderr, "stepmap-render: exposure auto: %+.3g EV (tonemap %s): %.1f %% of the object's %zu pixels at full scale, mean level %.0f %%\n",
                     chosen.exposureEv, stepmap::tonemapName(look.tonemap), 100.0 * chosen.clippedShare, chosen.objectPixels,
                     100.0 * chosen.meanLevel);
    return {};
}

int usageError(const std::string& message) {
    std::fprintf(stderr, "stepmap-render: %s (see --help)\n", message.c_str());
    return 2;
}

void printStats(const stepmap::Renderer& r, bool fluence) {
    const stepmap::FrameStats& s = r.stats();
    std::printf("grid %dx%dx%d, voxel size %.6g, %u solid, %u surface, %u sources\n", s.grid.dims.x, s.grid.dims.y,
                s.grid.dims.z, s.grid.voxelSize, s.solidVoxels, s.surfaceVoxels, s.sourceVoxels);
    std::printf("mesh %u triangles, %u welded vertices, %u degenerate triangles skipped, %u boundary edges\n", s.triangles,
                s.weldedVertices, s.degenerateTriangles, s.boundaryEdges);
    if (r.animated()) std::printf("deformation at t = %.4g s (one loop takes %.4g s)\n", s.time, r.period());
    if (fluence)
        std::printf("fluence %u V-cycles%s, relative residual %.3g (from %.3g), %u submit(s), %u unshaded vertices, %u light samples lost\n",
                    s.fluenceCycles, s.fluenceCapped ? " (stopped by the cap)" : "", s.fluenceResidual, s.fluenceStartResidual,
                    s.submits, s.unshadedVertices, s.fluenceLostSamples);
    else
        std::printf("propagation %u rounds, %u submit(s), %u unshaded vertices\n", s.propagationRounds, s.submits, s.unshadedVertices);
    std::printf("draw lit per %s\n", s.vertexLighting ? "vertex (the triangles are a few pixels on screen)" : "pixel");
    if (s.litTriangles != s.triangles)
        std::printf("voxel grid built and lit from a simplified copy of the mesh: %u triangles, within %.3g voxels of its surface\n",
                    s.litTriangles, s.grid.voxelSize > 0.0f ? s.litMeshError / s.grid.voxelSize : 0.0f);
    else
        std::printf("voxel grid built and lit from the mesh's own %u triangles\n", s.litTriangles);
    if (s.drawTriangles != s.triangles)
        std::printf("drawn from a simplified copy of the mesh: %u triangles, within %.3g pixels of its surface here\n",
                    s.drawTriangles, s.drawErrorPixels);
    else
        std::printf("drawn from the mesh's own %u triangles\n", s.drawTriangles);
    if (s.drawPixels > 0)
        std::printf("draw cleared and rasterized %llu of the image's %llu pixels (all of them in a first frame; later "
                    "frames from the top-left corner to the far corner of the object's screen rectangle and the last "
                    "frame's)\n",
                    static_cast<unsigned long long>(s.drawPixels),
                    static_cast<unsigned long long>(r.imageSize().x) * static_cast<unsigned long long>(r.imageSize().y));
    auto kib = [](uint64_t bytes) { return double(bytes) / 1024.0; };
    if (s.densityBytes == 0)
        std::printf("memory %.1f KiB in buffers; homogeneous medium: no density field, no per-voxel step cost\n", kib(s.bufferBytes));
    else
        std::printf("memory %.1f KiB in buffers, of which density field %.1f KiB, per-voxel step cost %.1f KiB\n", kib(s.bufferBytes),
                    kib(s.densityBytes), kib(s.stepCostBytes));
    double total = 0.0;
    for (const auto& p : s.passes) {
        std::printf("  %-10s %8.3f ms%s\n", p.name.c_str(), p.gpuMs, p.ran ? "" : "  (skipped)");
        total += p.gpuMs;
    }
    std::printf("  %-10s %8.3f ms\n", "total", total);
    if (s.cpuReferenceMs > 0.0) std::printf("  cpu stages %8.3f ms (reference path)\n", s.cpuReferenceMs);
}

} // namespace

int main(int argc, char** argv) {
    float softmin = -1.0f; // --softmin: < 0 when not given
    int multi = 0;         // --multi: 0 when not given
    std::string scenePath, outPath = "stepmap.png", meshPath, dumpDir, sceneDumpDir, device, calibration, propagation;
    stepmap::Technique technique = stepmap::Technique::Voxel;
    bool techniqueGiven = false; // --technique overrides the scene's
    bool termsGiven = false, termUnscattered = true, termSingle = true, termExit = true;
    std::string materialName;
    double sizeMm = -1.0;
    stepmap::ImageLook look;
    bool tonemapGiven = false, exposureGiven = false, showcase = false;
    int msaa = 1, width = -1, height = -1, vertexLighting = 0, litMesh = 0, drawMesh = 0;
    stepmap::ResolutionRequest resRequest;
    bool printKind = false;
    float cutoff = -1.0f;
    bool stats = false, cpu = false, validation = false;
    double time = -1.0;
    bool timeGiven = false;
    std::string deformKind;
    float amplitude = 0.0f, speed = 0.0f;
    bool amplitudeGiven = false, speedGiven = false;
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
        auto value = [&](const char* name) -> const char* {
            if (i + 1 >= argc) return nullptr;
            (void)name;
            return argv[++i];
        };
        if (a == "-h" || a == "--help") {
            std::fputs(kUsage, stdout);
            return 0;
        } else if (a == "--out" || a == "--mesh" || a == "--dump-grid" || a == "--device" || a == "--res" || a == "--size" ||
                   a == "--msaa" || a == "--cutoff" || a == "--time" || a == "--deform" || a == "--amplitude" ||
                   a == "--speed" || a == "--dump-scene" || a == "--calibration" || a == "--softmin" || a == "--budget-ms" ||
                   a == "--multi" || a == "--vertex-lighting" || a == "--lit-mesh" || a == "--draw-mesh" || a == "--propagation" ||
                   a == "--fluence-terms" || a == "--material" || a == "--size-mm" || a == "--exposure" || a == "--tonemap" || a == "--technique") {
            const char* v = value(a.c_str());
            if (!v) return usageError(a + " needs a value");
            if (a == "--out") outPath = v;
            else if (a == "--mesh") meshPath = v;
            else if (a == "--dump-grid") dumpDir = v;
            else if (a == "--dump-scene") sceneDumpDir = v;
            else if (a == "--calibration") {
                calibration = v;
                if (calibration != "paper" && calibration != "paper_scaled" && calibration != "diffusion")
                    return usageError("--calibration: expected paper, paper_scaled or diffusion, got \"" + calibration + "\"");
            }
            else if (a == "--technique") {
                if (!stepmap::parseTechnique(v, technique))
                    return usageError("--technique: expected " + std::string(stepmap::kTechniqueNames) + ", got \"" + v + "\"");
                techniqueGiven = true;
            }
            else if (a == "--propagation") {
                propagation = v;
                if (propagation != "exact" && propagation != "softmin" && propagation != "multi" && propagation != "fluence")
                    return usageError("--propagation: expected exact, softmin, multi or fluence, got \"" + propagation + "\"");
            }
            else if (a == "--fluence-terms") {
                if (!stepmap::cli::parseFluenceTerms(v, termUnscattered, termSingle, termExit))
                    return usageError("--fluence-terms: expected all, none or a list of unscattered, single and exit, got \"" +
                                      std::string(v) + "\"");
                termsGiven = true;
            }
            else if (a == "--material") {
                materialName = v;
                if (materialName != "list" && !stepmap::findMaterialPreset(materialName))
                    return usageError("--material: unknown material \"" + materialName + "\" (known: " + stepmap::materialPresetNames() +
                                      "; --material list prints them)");
            }
            else if (a == "--size-mm") {
                float mm = 0.0f;
                if (!stepmap::cli::parseFloat(v, mm) || !(mm >= stepmap::kMinPresetSizeMm && mm <= stepmap::kMaxPresetSizeMm))
                    return usageError("--size-mm: expected a size in [0.01, 1e6] millimetres, got \"" + std::string(v) + "\"");
                sizeMm = mm;
            }
            else if (a == "--exposure") {
                float ev = 0.0f;
                exposureGiven = true;
                if (std::string(v) == "auto") look.autoExposure = true;
                else if (!stepmap::cli::parseFloat(v, ev) || !(std::fabs(ev) <= stepmap::kMaxExposureEv))
                    return usageError("--exposure: expected auto or a number of stops in [-20, 20], got \"" + std::string(v) + "\"");
                else look.exposureEv = ev;
            }
            else if (a == "--tonemap") {
                if (!stepmap::parseTonemap(v, look.tonemap))
                    return usageError("--tonemap: expected none, neutral or aces, got \"" + std::string(v) + "\"");
                tonemapGiven = true;
            }
            else if (a == "--softmin") {
                float t = 0.0f;
                if (!stepmap::cli::parseFloat(v, t) || !(t >= 0.0f && t <= float(stepmap::kMaxSoftminTemperature)))
                    return usageError("--softmin: expected a temperature in [0, 10], got \"" + std::string(v) + "\"");
                softmin = t;
            }
            else if (a == "--multi") {
                int k = 0;
                if (!stepmap::cli::parseInt(v, k) || k < 1 || k > stepmap::kMaxSourceClusters)
                    return usageError("--multi: expected a cluster count from 1 to 8, got \"" + std::string(v) + "\"");
                multi = k;
            }
            else if (a == "--device") device = v;
            else if (a == "--deform") {
                stepmap::DeformKind kind;
                if (!stepmap::parseDeformKind(v, kind))
                    return usageError("--deform: unknown deformer \"" + std::string(v) + "\" (none, twist, bend, breathe, animation)");
                deformKind = v;
            } else if (a == "--time") {
                float t = 0.0f;
                if (!stepmap::cli::parseFloat(v, t) || !std::isfinite(t)) return usageError("--time: \"" + std::string(v) + "\" is not a number");
                time = t;
                timeGiven = true;
            } else if (a == "--amplitude") {
                if (!stepmap::cli::parseFloat(v, amplitude) || !std::isfinite(amplitude))
                    return usageError("--amplitude: \"" + std::string(v) + "\" is not a number");
                amplitudeGiven = true;
            } else if (a == "--speed") {
                if (!stepmap::cli::parseFloat(v, speed) || !std::isfinite(speed)) return usageError("--speed: \"" + std::string(v) + "\" is not a number");
                speedGiven = true;
            }
            else if (a == "--res") {
                if (stepmap::Status ok = stepmap::cli::parseResolutionValue(v, resRequest); !ok) return fail(ok.error().message);
            } else if (a == "--budget-ms") {
                if (stepmap::Status ok = stepmap::cli::parseBudgetValue(v, resRequest); !ok) return fail(ok.error().message);
            } else if (a == "--vertex-lighting") {
                if (!stepmap::cli::parseVertexLighting(v, vertexLighting))
                    return usageError("--vertex-lighting: expected off, on or auto, got \"" + std::string(v) + "\"");
            } else if (a == "--lit-mesh") {
                if (!stepmap::cli::parseMeshChoice(v, litMesh))
                    return usageError("--lit-mesh: expected full, simplified or auto, got \"" + std::string(v) + "\"");
            } else if (a == "--draw-mesh") {
                if (!stepmap::cli::parseMeshChoice(v, drawMesh))
                    return usageError("--draw-mesh: expected full, simplified or auto, got \"" + std::string(v) + "\"");
            } else if (a == "--msaa") {
                if (!stepmap::cli::parseInt(v, msaa)) return usageError("--msaa: \"" + std::string(v) + "\" is not an integer");
            } else if (a == "--cutoff") {
                if (!stepmap::cli::parseFloat(v, cutoff) || !(cutoff >= 0.0f && cutoff < 1.0f))
                    return fail("--cutoff " + std::string(v) + ": must be a number in [0, 1)");
            } else if (a == "--size") {
                if (!stepmap::cli::parseSize(v, width, height)) return usageError("--size: expected WxH, got \"" + std::string(v) + "\"");
                if (width <= 0 || height <= 0 || width > 16384 || height > 16384)
                    return fail("--size " + std::string(v) + ": width and height must be in 1..16384");
            }
        } else if (a == "--stats") stats = true;
        else if (a == "--scene-kind") printKind = true;
        else if (a == "--reference-cpu") cpu = true;
        else if (a == "--validation") validation = true;
        else if (!a.empty() && a[0] == '-') return usageError("unknown option " + a);
        else if (scenePath.empty()) scenePath = a;
        else return usageError("more than one scene file given (" + scenePath + ", " + a + ")");
    }

    if (materialName == "list") {
        std::printf("measured materials (Jensen et al. 2001, Table 1): reduced scattering and absorption per mm, R G B\n");
        for (const stepmap::MaterialPreset& p : stepmap::materialPresets())
            std::printf("  %-10s %-20s sigma_s' %.2f %.2f %.2f  sigma_a %.4f %.4f %.4f\n", p.name, p.description, p.reducedScattering.r,
                        p.reducedScattering.g, p.reducedScattering.b, p.absorption.r, p.absorption.g, p.absorption.b);
        return 0;
    }
    if (sizeMm > 0.0 && materialName.empty()) return usageError("--size-mm is only for --material");
    if (look.autoExposure && !tonemapGiven) look.tonemap = stepmap::Tonemap::Neutral; // auto exposure implies a display transform
    if (stepmap::Status ok = stepmap::cli::checkResolutionRequest(resRequest); !ok) return usageError(ok.error().message);
    stepmap::Status outOk = stepmap::checkImagePath(outPath);
    if (!outOk) return fail(outOk.error().message);
    // Every output is checked and staged before anything is loaded or rendered, and moved into
    // place only when all of them were written (scene/output_files.h).
    std::vector<stepmap::OutputTarget> targets{{"--out", outPath, {}}};
    if (!sceneDumpDir.empty()) targets.push_back({"--dump-scene", sceneDumpDir, stepmap::kSceneDumpFiles});
    if (!dumpDir.empty()) targets.push_back({"--dump-grid", dumpDir, stepmap::kGridDumpFiles});
    if (stepmap::Status ok = stepmap::checkDistinctOutputs(targets); !ok) return usageError(ok.error().message);
    stepmap::OutputFiles outputs;
    if (!printKind) {
        if (stepmap::Status ok = outputs.prepare(targets); !ok) return fail(ok.error().message);
    }
    const size_t sceneDumpOutput = 1, gridDumpOutput = sceneDumpDir.empty() ? 1 : 2;

    stepmap::Scene scene;
    if (!scenePath.empty()) {
        auto loaded = stepmap::loadSceneFile(scenePath);
        if (!loaded) return fail(loaded.error().message);
        scene = std::move(*loaded);
    } else {
        scene = stepmap::defaultScene();
        if (meshPath.empty()) showcase = loadShowcase(scene);
    }
    if (!meshPath.empty()) {
        auto mesh = stepmap::loadGltf(meshPath);
        if (!mesh) return fail(mesh.error().message);
        stepmap::normaliseMesh(*mesh);
        scene.mesh = std::move(*mesh);
        scene.meshSource = meshPath;
    }
    if (scene.mesh.degenerateTriangles > 0)
        std::fprintf(stderr, "stepmap-render: warning: %s: skipped %u zero-area triangles\n", scene.meshSource.c_str(),
                     scene.mesh.degenerateTriangles);
    if (scene.mesh.boundaryEdges > 0)
        std::fprintf(stderr, "stepmap-render: warning: %s: the mesh is not closed (%u boundary edges); voxelizing it by a vote of "
                     "ray parity along x, y and z\n",
                     scene.meshSource.c_str(), scene.mesh.boundaryEdges);
    if (resRequest.fixed > 0) scene.resolution = resRequest.fixed;
    if (width > 0) scene.imageSize = {width, height};
    if (!meshPath.empty() || showcase) stepmap::frameMesh(scene);
    if (materialName.empty() && showcase) {
        materialName = "skin1";
        if (sizeMm <= 0.0) sizeMm = kShowcaseSizeMm;
    }
    if (scenePath.empty()) {
        // The default scene and --mesh: the most accurate method, in absolute units, auto-exposed,
        // unless the command line asks for a step map or an exposure.
        if (propagation.empty() && softmin < 0.0f && multi == 0 && calibration.empty()) propagation = "fluence";
        if (!exposureGiven && !tonemapGiven) {
            look.autoExposure = true;
            look.tonemap = stepmap::Tonemap::Neutral;
        }
    }
    if (!materialName.empty()) {
        const double mm = sizeMm > 0.0 ? sizeMm : stepmap::kDefaultPresetSizeMm;
        if (stepmap::Status ok = stepmap::applyMaterialPreset(*stepmap::findMaterialPreset(materialName), mm, scene.mesh,
                                                              scene.transform.scale, scene.material);
            !ok)
            return fail("--material " + materialName + ": " + ok.error().message);
    }
    if (cutoff >= 0.0f) scene.propagation.cutoffRadiance = cutoff;
    if (techniqueGiven) scene.technique.kind = technique;
    if (!deformKind.empty()) {
        stepmap::DeformSettings d;
        stepmap::parseDeformKind(deformKind, d.kind);
        if (d.kind == stepmap::DeformKind::Animation) d.speed = 1.0f;
        if (d.kind == stepmap::DeformKind::Breathe) d.amplitude = 0.05f;
        scene.deform = d;
    }
    if (amplitudeGiven) scene.deform.amplitude = amplitude;
    if (speedGiven) scene.deform.speed = speed;
    if (timeGiven) scene.time = time;
    // The scene file's ranges and messages (deform.amplitude there, --amplitude here).
    if (stepmap::Status ok = stepmap::checkDeformRanges(scene.deform); !ok) return usageError("--" + ok.error().message);
    if (stepmap::Status ok = stepmap::checkDeform(scene.deform, scene.mesh); !ok)
        return fail("--deform " + std::string(stepmap::deformKindName(scene.deform.kind)) + ": " + ok.error().message);
    if (!calibration.empty())
        scene.material.calibration = calibration == "diffusion"      ? stepmap::Calibration::Diffusion
                                     : calibration == "paper_scaled" ? stepmap::Calibration::PaperScaled
                                                                     : stepmap::Calibration::Paper;
    if (propagation == "exact" || propagation == "fluence") {
        if (softmin >= 0.0f || multi > 0) return usageError("--propagation " + propagation + " cannot be combined with --softmin or --multi");
        scene.propagation.method = propagation == "exact" ? stepmap::PropagationMethod::Exact : stepmap::PropagationMethod::Fluence;
    } else if (propagation == "softmin" && softmin < 0.0f) {
        softmin = 0.05f;
    } else if (propagation == "multi" && multi == 0) {
        multi = 4;
    }
    if (softmin >= 0.0f) {
        scene.propagation.method = stepmap::PropagationMethod::Softmin;
        scene.propagation.temperature = softmin;
    }
    if (multi > 0) {
        scene.propagation.method = stepmap::PropagationMethod::Multi;
        scene.propagation.clusters = multi;
    }
    if (termsGiven) {
        if (!scene.propagation.fluence()) return usageError("--fluence-terms is only for the fluence method (--propagation fluence)");
        scene.propagation.unscattered = termUnscattered;
        scene.propagation.singleScattering = termSingle;
        scene.propagation.directionalExit = termExit;
    }
    if (printKind) {
        std::printf("%s (light %.1f degrees from the view)\n", stepmap::sceneKindKey(stepmap::classifyScene(scene)).c_str(),
                    stepmap::lightViewAngleDegrees(scene));
        return 0;
    }
    if (!sceneDumpDir.empty()) {
        stepmap::Status dumped = stepmap::dumpScene(outputs.staged(sceneDumpOutput), scene);
        if (!dumped) return fail(dumped.error().message);
    }

    stepmap::gpu::ContextOptions copt;
    copt.deviceSubstring = device;
    copt.validation = validation;
    auto ctx = stepmap::gpu::createContext(copt);
    if (!ctx) return fail(ctx.error().message);
    int code = 0;
    stepmap::RenderOptions ropt;
    ropt.cpuReference = cpu;
    ropt.msaaSamples = msaa;
    ropt.vertexLighting = vertexLighting;
    ropt.litMesh = litMesh;
    ropt.drawMesh = drawMesh;
    ropt.timePasses = stats; // GPU timestamps only when --stats prints them
    if (resRequest.chooses()) {
        auto choice = stepmap::chooseResolution(**ctx, scene, ropt, resRequest, [](const std::string& line) {
            std::fprintf(stderr, "stepmap-render: %s\n", line.c_str());
        });
        if (!choice) code = fail(choice.error().message);
        else {
            std::string reason = choice->reason;
            for (size_t start = 0; start < reason.size();) {
                size_t end = reason.find('\n', start);
                if (end == std::string::npos) end = reason.size();
                std::fprintf(stderr, "stepmap-render: %s\n", reason.substr(start, end - start).c_str());
                start = end + 1;
            }
            scene.resolution = choice->resolution;
        }
    }
    if (code == 0) {
        auto renderer = stepmap::Renderer::create(**ctx, scene, ropt);
        if (!renderer) {
            code = fail(renderer.error().message);
        } else {
            stepmap::Status s = (*renderer)->renderFrame();
            std::vector<float> rgba;
            if (s) s = (*renderer)->readImage(rgba);
            if (s && look.changesImage()) s = applyLook(rgba, scene.background, look, outPath);
            if (s) s = stepmap::writeImage(outputs.staged(0), rgba, scene.imageSize.x, scene.imageSize.y);
            if (s && !dumpDir.empty()) {
                auto grid = (*renderer)->readGrid();
                s = grid ? stepmap::dumpGrid(outputs.staged(gridDumpOutput), *grid, scene.propagation) : stepmap::Status(grid.error());
            }
            if (!s) code = fail(s.error().message);
            else if (stats) printStats(**renderer, scene.propagation.fluence());
        }
    }
    if (code == 0 && stepmap::gpu::validationMessageCount() > 0)
        code = fail(std::to_string(stepmap::gpu::validationMessageCount()) + " Vulkan validation message(s), see above");
    if (code == 0) {
        if (stepmap::Status ok = outputs.commit(); !ok) code = fail(ok.error().message);
        else
            std::fprintf(stderr, "stepmap-render: wrote %s (%dx%d, N=%d)\n", outPath.c_str(), scene.imageSize.x, scene.imageSize.y,
                         scene.resolution);
    }
    stepmap::gpu::destroyContext(*ctx);
    return code;
}
