// stepmap-render's command line (options.h).
#include "options.h"

#include "cli.h"
#include "render/image_io.h"
#include "scene/material_presets.h"

namespace stepmap::render {

namespace {

void addOutputOptions(CLI::App& app, Command& c) {
    cli::addValue(
        app, "--out", "FILE",
        [&c](const std::string& v) {
            if (Status ok = checkImageFormat(v); !ok) throw cli::UsageError("--out " + ok.error().message);
            c.outPath = v;
        },
        "output image, .png (8-bit sRGB) or .exr (linear half float); default stepmap.png");
    cli::addText(
        app, "--mesh", "FILE", c.meshPath,
        "render this glTF mesh (.glb/.gltf), normalised to a longest side of 1, in its own orientation, "
        "framed: the camera fitted to it from a three-quarter view, the light behind it and to the side (the "
        "default scene's material and method); replaces the scene's mesh, transform, camera and lights");
    cli::addValue(
        app, "--material", "NAME",
        [&c](const std::string& v) {
            if (v != "list" && !findMaterialPreset(v))
                throw cli::UsageError("--material: unknown material \"" + v + "\" (known: " +
                                      materialPresetNames() + "; --material list prints them)");
            c.materialName = v;
        },
        "a measured material by name (Jensen et al. 2001): apple, chicken1, chicken2, cream, ketchup, "
        "marble, potato, skimmilk, skin1, skin2 or wholemilk, for an object --size-mm long; \"--material "
        "list\" prints them with their values");
    cli::addValue(
        app, "--size-mm", "S",
        [&c](const std::string& v) {
            c.sizeMm = cli::readFloat("--size-mm", v, float(kMinPresetSizeMm), float(kMaxPresetSizeMm),
                                      "a size in [0.01, 1e6] millimetres");
        },
        "the object's real size (its longest side) in millimetres for --material (default 50)");
    cli::addLookOptions(app, c.exposure, c.tonemap, "PNG output (EXR stays linear)");
    cli::appendHelp(app, "--exposure", "(auto prints what it chose on stderr)");
}

void addGridOptions(CLI::App& app, Command& c) {
    cli::addResolutionOption(
        app, c.resolution,
        "voxels across the object's longest side (N >= 2; the grid adds 1 voxel of padding on each side), or "
        "auto: N from the accuracy table (docs/accuracy/auto_res.md), the smallest N whose mean FLIP against "
        "path-traced references of this kind of scene (light from the back / side / front, thin or bulky, "
        "homogeneous or heterogeneous) is within 5 % of the best N's; prints the kind and the figures");
    cli::addBudgetOption(
        app, c.resolution,
        "choose the largest N whose full frame (every pass run) takes at most MS milliseconds, timed here on "
        "this device (a few frames per candidate N); with --res auto the smaller of the two bounds; prints "
        "the measured times");
    cli::addFlag(
        app, "--scene-kind", c.printKind,
        "print the kind of scene --res auto sees (e.g. back/bulky/homogeneous) and the light's angle from "
        "the view, and exit");
    cli::addSizeOption(app, c.size, "image size in pixels (default 256x256, or the scene's)");
    cli::addValue(
        app, "--msaa", "N",
        [&c](const std::string& v) {
            c.msaa = cli::readInt("--msaa", v, 1, 8, "1, 2, 4 or 8 samples");
            if (c.msaa != 1 && c.msaa != 2 && c.msaa != 4 && c.msaa != 8)
                cli::badValue("--msaa", "1, 2, 4 or 8 samples", v);
        },
        "multisampling: 1, 2, 4 or 8 samples (default 1)");
    cli::addDrawOptions(app, c.draw);
}

void addDeformOptions(CLI::App& app, Command& c) {
    cli::addValue(
        app, "--time", "T",
        [&c](const std::string& v) {
            c.time = cli::readFloat("--time", v, -1e30f, 1e30f, "a number of seconds");
            c.timeGiven = true;
        },
        "seconds into the deformation (default 0, or the scene's \"time\")");
    cli::addValue(
        app, "--deform", "KIND",
        [&c](const std::string& v) {
            DeformKind kind;
            if (!parseDeformKind(v, kind))
                throw cli::UsageError("--deform: unknown deformer \"" + v +
                                      "\" (none, twist, bend, breathe, animation)");
            c.deformKind = v;
        },
        "deform the mesh: none, twist, bend, breathe, or animation (the glTF file's own skins and morph "
        "targets, all its animations at once); overrides the scene's");
    cli::addValue(
        app, "--amplitude", "A",
        [&c](const std::string& v) {
            c.amplitude = cli::readFloat("--amplitude", v, -1e30f, 1e30f, "a number");
            c.amplitudeGiven = true;
        },
        "deformer amplitude (twist/bend: radians end to end; breathe: relative size change)");
    cli::addValue(
        app, "--speed", "S",
        [&c](const std::string& v) {
            c.speed = cli::readFloat("--speed", v, -1e30f, 1e30f, "a number");
            c.speedGiven = true;
        },
        "deformer cycles per second (animation: playback rate, 1 = the file's timing)");
}

void addRunOptions(CLI::App& app, Command& c) {
    cli::addReferenceCpuOption(
        app, c.cpuReference,
        "run voxelize, light, propagate, radiance and shade on the CPU reference path instead of the GPU "
        "(the draw still uses Vulkan)");
    cli::addText(
        app, "--dump-grid", "DIR", c.gridDumpDir,
        "write the voxel grid as NumPy .npy files (solid, surface, a, w, cost) and grid.json into DIR");
    cli::addText(
        app, "--dump-scene", "DIR", c.sceneDumpDir,
        "write the resolved scene for an external renderer into DIR: mesh.ply (world space), scene.json "
        "(medium, light, camera) and density.npy when heterogeneous (tools/reference renders it with "
        "Mitsuba)");
    cli::addMethodOptions(app, c.method);
    cli::addFlag(app, "--stats", c.stats,
                 "print per-pass GPU milliseconds, voxel counts and GPU buffer memory");
    cli::addDeviceOptions(app, c.device);
    cli::appendHelp(app, "--validation", "; a validation message makes the run fail");
}

} // namespace

void addOptions(cli::CommandLine& line, Command& c) {
    CLI::App& app = line.app();
    app.add_option("scene", c.scenePath, "the scene file (docs/scene-format.md)");
    line.setExtraArgumentMessage([&c](const std::string& extra) {
        return "more than one scene file given (" + c.scenePath + ", " + extra + ")";
    });
    addOutputOptions(app, c);
    addGridOptions(app, c);
    addDeformOptions(app, c);
    addRunOptions(app, c);
}

Status checkCommand(const Command& c) {
    if (c.sizeMm > 0.0 && c.materialName.empty()) return makeError("--size-mm is only for --material");
    return cli::checkResolutionRequest(c.resolution);
}

} // namespace stepmap::render
