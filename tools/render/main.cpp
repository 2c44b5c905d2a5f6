// stepmap-render: render a scene headless to PNG or EXR.
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "assets.h"
#include "gpu/context.h"
#include "options.h"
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

using stepmap::cli::CommandLine;
using stepmap::render::Command;

const char* kAbout =
    "Renders a translucent object with the voxel step map (Ozawa et al.) headless, to PNG or EXR. With no "
    "scene file it renders the default scene: the Stanford bunny (from the assets folder: $STEPMAP_ASSETS, else "
    "the source tree's assets/, else an assets folder beside or above the executable, else ./assets) in skin (skin1), 60 mm tall, framed and back-lit, by the fluence method with "
    "--exposure auto; the built-in torus where there is no assets folder. The default scene and --mesh use "
    "the fluence method and --exposure auto unless the command line picks a method (--propagation, "
    "--softmin, --multi, --calibration) or an exposure or tone map.";

// The default scene of a first run: the Stanford bunny from the assets folder (cli::findAssets),
// framed, in skin (the skin1 preset); false (the built-in torus stays) without it.
constexpr double kShowcaseSizeMm = 60.0;
bool loadShowcase(stepmap::Scene& scene) {
    const std::filesystem::path folder = stepmap::cli::findAssets().path;
    if (folder.empty()) return false;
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
stepmap::Status applyLook(std::vector<float>& rgba, glm::vec3 background, const stepmap::ImageLook& look,
                          const std::string& outPath) {
    std::string ext = std::filesystem::path(outPath).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    if (ext != ".png") {
        std::fprintf(stderr,
                     "stepmap-render: note: --exposure and --tonemap apply to PNG output; %s stays linear\n",
                     outPath.c_str());
        return {};
    }
    stepmap::AutoExposure chosen;
    stepmap::applyImageLook(rgba, background, look, &chosen);
    if (look.autoExposure)
        std::fprintf(stderr, "stepmap-render: %s\n", stepmap::autoExposureSummary(chosen, look.tonemap).c_str());
    return {};
}

void printStats(const stepmap::Renderer& r, bool fluence) {
    const stepmap::FrameStats& s = r.stats();
    std::printf("grid %dx%dx%d, voxel size %.6g, %u solid, %u surface, %u sources\n", s.grid.dims.x,
                s.grid.dims.y, s.grid.dims.z, s.grid.voxelSize, s.solidVoxels, s.surfaceVoxels,
                s.sourceVoxels);
    std::printf("mesh %u triangles, %u welded vertices, %u degenerate triangles skipped, %u boundary edges\n",
                s.triangles, s.weldedVertices, s.degenerateTriangles, s.boundaryEdges);
    if (r.animated()) std::printf("deformation at t = %.4g s (one loop takes %.4g s)\n", s.time, r.period());
    if (fluence)
        std::printf("fluence %u V-cycles%s, relative residual %.3g (from %.3g), %u submit(s), %u unshaded "
                    "vertices, %u light samples lost\n",
                    s.fluenceCycles, s.fluenceCapped ? " (stopped by the cap)" : "", s.fluenceResidual,
                    s.fluenceStartResidual, s.submits, s.unshadedVertices, s.fluenceLostSamples);
    else
        std::printf("propagation %u rounds, %u submit(s), %u unshaded vertices\n", s.propagationRounds,
                    s.submits, s.unshadedVertices);
    std::printf("draw lit per %s\n",
                s.vertexLighting ? "vertex (the triangles are a few pixels on screen)" : "pixel");
    if (s.litTriangles != s.triangles)
        std::printf("voxel grid built and lit from a simplified copy of the mesh: %u triangles, within %.3g "
                    "voxels of its surface\n",
                    s.litTriangles, s.grid.voxelSize > 0.0f ? s.litMeshError / s.grid.voxelSize : 0.0f);
    else
        std::printf("voxel grid built and lit from the mesh's own %u triangles\n", s.litTriangles);
    if (s.drawTriangles != s.triangles)
        std::printf("drawn from a simplified copy of the mesh: %u triangles, within %.3g pixels of its "
                    "surface here\n",
                    s.drawTriangles, s.drawErrorPixels);
    else
        std::printf("drawn from the mesh's own %u triangles\n", s.drawTriangles);
    if (s.drawPixels > 0)
        std::printf(
            "draw cleared and rasterized %llu of the image's %llu pixels (all of them in a first frame; "
            "later frames from the top-left corner to the far corner of the object's screen rectangle and "
            "the last frame's)\n",
            static_cast<unsigned long long>(s.drawPixels),
            static_cast<unsigned long long>(r.imageSize().x) *
                static_cast<unsigned long long>(r.imageSize().y));
    auto kib = [](uint64_t bytes) { return double(bytes) / 1024.0; };
    if (s.densityBytes == 0)
        std::printf(
            "memory %.1f KiB in buffers; homogeneous medium: no density field, no per-voxel step cost\n",
            kib(s.bufferBytes));
    else
        std::printf(
            "memory %.1f KiB in buffers, of which density field %.1f KiB, per-voxel step cost %.1f KiB\n",
            kib(s.bufferBytes), kib(s.densityBytes), kib(s.stepCostBytes));
    double total = 0.0;
    for (const auto& p : s.passes) {
        std::printf("  %-10s %8.3f ms%s\n", p.name.c_str(), p.gpuMs, p.ran ? "" : "  (skipped)");
        total += p.gpuMs;
    }
    std::printf("  %-10s %8.3f ms\n", "total", total);
    if (s.cpuReferenceMs > 0.0) std::printf("  cpu stages %8.3f ms (reference path)\n", s.cpuReferenceMs);
}

void printMaterials() {
    std::printf("measured materials (Jensen et al. 2001, Table 1): reduced scattering and absorption per mm, "
                "R G B\n");
    for (const stepmap::MaterialPreset& p : stepmap::materialPresets())
        std::printf("  %-10s %-20s sigma_s' %.2f %.2f %.2f  sigma_a %.4f %.4f %.4f\n", p.name, p.description,
                    p.reducedScattering.r, p.reducedScattering.g, p.reducedScattering.b, p.absorption.r,
                    p.absorption.g, p.absorption.b);
}

// The files a run writes (--out, --dump-scene, --dump-grid), checked and staged before anything is
// loaded or rendered, and moved into place only when all of them were written (scene/output_files.h).
struct Outputs {
    stepmap::OutputFiles files;
    size_t sceneDump = 0, gridDump = 0; // their indices in `files`; 0: not written
};

int prepareOutputs(const Command& c, const CommandLine& line, Outputs& out) {
    if (stepmap::Status ok = stepmap::checkImagePath(c.outPath); !ok) return line.fail(ok.error().message);
    std::vector<stepmap::OutputTarget> targets{{"--out", c.outPath, {}}};
    if (!c.sceneDumpDir.empty()) {
        out.sceneDump = targets.size();
        targets.push_back({"--dump-scene", c.sceneDumpDir, stepmap::kSceneDumpFiles});
    }
    if (!c.gridDumpDir.empty()) {
        out.gridDump = targets.size();
        targets.push_back({"--dump-grid", c.gridDumpDir, stepmap::kGridDumpFiles});
    }
    if (stepmap::Status ok = stepmap::checkDistinctOutputs(targets); !ok)
        return line.usageError(ok.error().message);
    if (c.printKind) return -1;
    if (stepmap::Status ok = out.files.prepare(targets); !ok) return line.fail(ok.error().message);
    return -1;
}

// The scene file (or the default scene, the showcase bunny where the assets are) with --mesh
// framed into it. `showcase`: the default scene is the bunny.
int loadScene(const Command& c, const CommandLine& line, stepmap::Scene& scene, bool& showcase) {
    showcase = false;
    if (!c.scenePath.empty()) {
        auto loaded = stepmap::loadSceneFile(c.scenePath);
        if (!loaded) return line.fail(loaded.error().message);
        scene = std::move(*loaded);
    } else {
        scene = stepmap::defaultScene();
        if (c.meshPath.empty()) showcase = loadShowcase(scene);
    }
    if (!c.meshPath.empty()) {
        auto mesh = stepmap::loadGltf(c.meshPath);
        if (!mesh) return line.fail(mesh.error().message);
        stepmap::normaliseMesh(*mesh);
        scene.mesh = std::move(*mesh);
        scene.meshSource = c.meshPath;
    }
    if (scene.mesh.degenerateTriangles > 0)
        line.warn(scene.meshSource + ": skipped " + std::to_string(scene.mesh.degenerateTriangles) +
                  " zero-area triangles");
    if (scene.mesh.boundaryEdges > 0)
        line.warn(scene.meshSource + ": the mesh is not closed (" + std::to_string(scene.mesh.boundaryEdges) +
                  " boundary edges); voxelizing it by a vote of ray parity along x, y and z");
    return -1;
}

// --deform, --time, --amplitude, --speed on the scene.
int applyDeform(const Command& c, const CommandLine& line, stepmap::Scene& scene) {
    if (!c.deformKind.empty()) {
        stepmap::DeformSettings d;
        stepmap::parseDeformKind(c.deformKind, d.kind);
        if (d.kind == stepmap::DeformKind::Animation) d.speed = 1.0f;
        if (d.kind == stepmap::DeformKind::Breathe) d.amplitude = 0.05f;
        scene.deform = d;
    }
    if (c.amplitudeGiven) scene.deform.amplitude = c.amplitude;
    if (c.speedGiven) scene.deform.speed = c.speed;
    if (c.timeGiven) scene.time = c.time;
    // The scene file's ranges and messages (deform.amplitude there, --amplitude here).
    if (stepmap::Status ok = stepmap::checkDeformRanges(scene.deform); !ok)
        return line.usageError("--" + ok.error().message);
    if (stepmap::Status ok = stepmap::checkDeform(scene.deform, scene.mesh); !ok)
        return line.fail("--deform " + std::string(stepmap::deformKindName(scene.deform.kind)) + ": " +
                         ok.error().message);
    return -1;
}

// The scene the command line asks for, and the look of its PNG.
int makeScene(const Command& c, const CommandLine& line, stepmap::Scene& scene, stepmap::ImageLook& look) {
    bool showcase = false;
    if (int code = loadScene(c, line, scene, showcase); code >= 0) return code;
    if (c.resolution.fixed > 0) scene.resolution = c.resolution.fixed;
    if (c.size.given) scene.imageSize = c.size.size;
    if (!c.meshPath.empty() || showcase) stepmap::frameMesh(scene);
    std::string materialName = c.materialName;
    double sizeMm = c.sizeMm;
    if (materialName.empty() && showcase) {
        materialName = "skin1";
        if (sizeMm <= 0.0) sizeMm = kShowcaseSizeMm;
    }
    stepmap::cli::MethodChoice method = c.method;
    look = stepmap::cli::imageLook(c.exposure, c.tonemap);
    if (c.scenePath.empty()) {
        // The default scene and --mesh: the most accurate method, in absolute units, auto-exposed,
        // unless the command line asks for a step map or an exposure.
        if (!method.choosesMethod()) method.propagation = "fluence";
        if (!c.exposure.given && !c.tonemap.given) {
            look.autoExposure = true;
            look.tonemap = stepmap::Tonemap::Neutral;
        }
    }
    if (!materialName.empty()) {
        const double mm = sizeMm > 0.0 ? sizeMm : stepmap::kDefaultPresetSizeMm;
        if (stepmap::Status ok =
                stepmap::applyMaterialPreset(*stepmap::findMaterialPreset(materialName), mm, scene.mesh,
                                             scene.transform.scale, scene.material);
            !ok)
            return line.fail("--material " + materialName + ": " + ok.error().message);
    }
    if (int code = applyDeform(c, line, scene); code >= 0) return code;
    if (stepmap::Status ok = method.applyTo(scene); !ok) return line.usageError(ok.error().message);
    return -1;
}

// --res auto / --budget-ms: N chosen for the scene, the reasons on stderr.
int chooseN(const Command& c, const CommandLine& line, stepmap::gpu::Context& ctx, stepmap::Scene& scene,
            const stepmap::RenderOptions& options) {
    auto choice = stepmap::chooseResolution(ctx, scene, options, c.resolution,
                                            [&](const std::string& l) { line.note(l); });
    if (!choice) return line.fail(choice.error().message);
    const std::string& reason = choice->reason;
    for (size_t start = 0; start < reason.size();) {
        size_t end = reason.find('\n', start);
        if (end == std::string::npos) end = reason.size();
        line.note(reason.substr(start, end - start));
        start = end + 1;
    }
    scene.resolution = choice->resolution;
    return -1;
}

// One frame of the scene, its image (and grid) written to the staged outputs.
int renderAndWrite(const Command& c, const CommandLine& line, stepmap::gpu::Context& ctx,
                   const stepmap::Scene& scene, const stepmap::ImageLook& look,
                   const stepmap::RenderOptions& options, Outputs& out) {
    auto renderer = stepmap::Renderer::create(ctx, scene, options);
    if (!renderer) return line.fail(renderer.error().message);
    stepmap::Status s = (*renderer)->renderFrame();
    std::vector<float> rgba;
    if (s) s = (*renderer)->readImage(rgba);
    if (s && look.changesImage()) s = applyLook(rgba, scene.background, look, c.outPath);
    if (s) s = stepmap::writeImage(out.files.staged(0), rgba, scene.imageSize.x, scene.imageSize.y);
    if (s && out.gridDump) {
        auto grid = (*renderer)->readGrid();
        s = grid ? stepmap::dumpGrid(out.files.staged(out.gridDump), *grid, scene.propagation)
                 : stepmap::Status(grid.error());
    }
    if (!s) return line.fail(s.error().message);
    if (c.stats) printStats(**renderer, scene.propagation.fluence());
    return -1;
}

// The device's part: N chosen where asked, the frame rendered and written, validation checked,
// the outputs moved into place.
int run(const Command& c, const CommandLine& line, stepmap::Scene& scene, const stepmap::ImageLook& look,
        Outputs& out) {
    auto ctx = stepmap::gpu::createContext(c.device.contextOptions());
    if (!ctx) return line.fail(ctx.error().message);
    stepmap::RenderOptions options;
    options.cpuReference = c.cpuReference;
    options.msaaSamples = c.msaa;
    c.draw.applyTo(options);
    options.timePasses = c.stats; // GPU timestamps only when --stats prints them
    int code = c.resolution.chooses() ? chooseN(c, line, **ctx, scene, options) : -1;
    if (code < 0) code = renderAndWrite(c, line, **ctx, scene, look, options, out);
    if (code < 0 && stepmap::gpu::validationMessageCount() > 0)
        code = line.fail(std::to_string(stepmap::gpu::validationMessageCount()) +
                         " Vulkan validation message(s), see above");
    if (code < 0) {
        if (stepmap::Status ok = out.files.commit(); !ok)
            code = line.fail(ok.error().message);
        else
            line.note("wrote " + c.outPath + " (" + std::to_string(scene.imageSize.x) + "x" +
                      std::to_string(scene.imageSize.y) + ", N=" + std::to_string(scene.resolution) + ")");
    }
    stepmap::gpu::destroyContext(*ctx);
    return code < 0 ? stepmap::cli::kExitSuccess : code;
}

} // namespace

int main(int argc, char** argv) {
    CommandLine line("stepmap-render", "[scene.json] [options]", kAbout);
    Command c;
    stepmap::render::addOptions(line, c);
    if (int code = line.parse(argc, argv); code >= 0) return code;
    if (c.materialName == "list") {
        printMaterials();
        return 0;
    }
    if (stepmap::Status ok = stepmap::render::checkCommand(c); !ok)
        return line.usageError(ok.error().message);
    Outputs out;
    if (int code = prepareOutputs(c, line, out); code >= 0) return code;
    stepmap::Scene scene;
    stepmap::ImageLook look;
    if (int code = makeScene(c, line, scene, look); code >= 0) return code;
    if (c.printKind) {
        std::printf("%s (light %.1f degrees from the view)\n",
                    stepmap::sceneKindKey(stepmap::classifyScene(scene)).c_str(),
                    stepmap::lightViewAngleDegrees(scene));
        return 0;
    }
    if (out.sceneDump) {
        if (stepmap::Status ok = stepmap::dumpScene(out.files.staged(out.sceneDump), scene); !ok)
            return line.fail(ok.error().message);
    }
    return run(c, line, scene, look, out);
}
