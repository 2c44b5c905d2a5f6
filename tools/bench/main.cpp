// stepmap-bench: per-pass GPU times, frame times and the CPU Dijkstra reference for each
// (model, N), like the paper's Table 1.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "assets.h"
#include "command_line.h"
#include "gpu/context.h"
#include "measure.h"
#include "options.h"
#include "render/auto_res.h"
#include "report.h"
#include "scene/atomic_write.h"
#include "scene/json_output.h"
#include "scene/mesh_io.h"
#include "scene/output_files.h"
#include "scene/scene.h"

namespace fs = std::filesystem;
using namespace stepmap;
using namespace stepmap::bench;

namespace {

const char* kAbout =
    "Times the voxel step-map renderer (Ozawa et al.) per model and resolution N: setup, per-pass GPU "
    "milliseconds (from the passes' timestamps), frame wall time and FPS, the part of the frame outside "
    "every pass (\"outside\": host work, submission, waits, gaps between passes; median over the frames of "
    "frame minus the sum of its passes, readback included), and the CPU Dijkstra reference on the same voxel "
    "grid. Timestamps cost time too (lavapipe waits for the work before each one), so the frame times and "
    "FPS come from frames run without them, and the pass times from as many frames again with them "
    "(\"timed\": the median of those frames). The main table shows \"full\" frames, where every pass is "
    "forced to run again each frame; the second shows the static steady state (the frame graph skips passes "
    "whose inputs did not change), frames where only the camera moves and frames where only the light moves "
    "(the passes that ran are listed); the third the ratio propagate (GPU) / Dijkstra (CPU). A progress line "
    "per row goes to stderr. The main table also times the full frames rendered by two devices in turn "
    "(--devices).";

constexpr const char* kStanford[] = {"bunny", "bunny_lo", "dragon", "dragon_lo", "buddha", "buddha_lo"};
constexpr const char* kProcedural[] = {"sphere", "torus", "plate", "box"};

Expected<Model> loadModel(const std::string& name, const fs::path& assets,
                          const std::vector<std::string>& looked) {
    Model m{name, "", {}, nullptr};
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
        std::fprintf(
            stderr,
            "stepmap-bench: warning: %s: the mesh is not closed (%u boundary edges); voxelizing it by a vote "
            "of ray parity along x, y and z\n",
            m.source.c_str(), m.mesh.boundaryEdges);
    return m;
}

// A file we will write at the end: fail now, not after minutes of measuring. Probes the folder by
// making (and removing) a private folder in it, since access() says yes to root even on read-only
// folders.
Status checkWritable(const std::string& option, const fs::path& path) {
    std::error_code ec;
    if (fs::is_directory(path, ec)) return makeError(option + " " + path.string() + ": is a folder");
    auto probe = makeStagingFolder(path, option);
    if (!probe) return probe.error();
    fs::remove(*probe, ec);
    return {};
}

// The models of --models (or the default ones) and the scenes of --scene.
int loadModels(const Command& c, const cli::CommandLine& line, std::vector<Model>& models) {
    const cli::AssetsFolder found = cli::findAssets();
    const fs::path& assets = found.path;
    const std::vector<std::string>& looked = found.looked;
    std::vector<std::string> names = c.modelNames;
    if (names.empty() && c.sceneFiles.empty()) {
        names = {"torus", "sphere"};
        if (!assets.empty() && fs::exists(assets / "bunny_lo.glb")) names.push_back("bunny_lo");
    }
    for (const std::string& name : names) {
        auto m = loadModel(name, assets, looked);
        if (!m) return line.fail(m.error().message);
        models.push_back(std::move(*m));
    }
    for (const std::string& file : c.sceneFiles) {
        auto loaded = loadSceneFile(file);
        if (!loaded) return line.fail(loaded.error().message);
        Model m;
        m.name = fs::path(file).stem().string();
        m.source = file;
        m.scene = std::make_shared<const Scene>(std::move(*loaded));
        models.push_back(std::move(m));
    }
    // The method options against each model's scene (--fluence-terms needs the fluence method).
    for (const Model& m : models)
        if (auto scene = benchScene(m, 32, c.set); !scene) return line.usageError(scene.error().message);
    return -1;
}

// The devices: the first, and one more context (lavapipe: a device with threads of its own) per
// further device of --devices. Without --devices, a second device that cannot be made only drops
// the afr columns.
int makeDevices(Command& c, const cli::CommandLine& line, gpu::Context*& first,
                std::vector<gpu::Context*>& more) {
    const gpu::ContextOptions copt = c.device.contextOptions();
    auto ctx = gpu::createContext(copt);
    if (!ctx) return line.fail(ctx.error().message);
    first = *ctx;
    if (!first->hasTimestamps)
        line.warn(std::string(first->properties.deviceName) +
                  " has no GPU timestamps; per-pass times are not available");
    line.note(std::string("device ") + first->properties.deviceName);
    for (int d = 1; d < c.set.devices; ++d) {
        auto another = gpu::createContext(copt);
        if (another) {
            more.push_back(*another);
            continue;
        }
        for (gpu::Context* m : more)
            gpu::destroyContext(m);
        more.clear();
        if (c.set.devicesGiven)
            return line.fail("--devices " + std::to_string(c.set.devices) + ": " + another.error().message);
        line.warn("no second device for alternate-frame rendering (" + another.error().message +
                  "); timing one device only");
        c.set.devices = 1;
        break;
    }
    return -1;
}

// "auto": N chosen for this model's scene, as stepmap-render --res auto does; its reason in `why`.
Expected<int> chooseN(const Command& c, const cli::CommandLine& line, gpu::Context& ctx, const Model& model,
                      std::string& why) {
    auto scene = benchScene(model, 32, c.set);
    if (!scene) return scene.error();
    auto choice = chooseResolution(ctx, *scene, RenderOptions{}, c.autoRequest,
                                   [&](const std::string& l) { line.note(model.name + ": " + l); });
    if (!choice) return makeError(model.name + ": " + choice.error().message);
    why = choice->reason;
    for (size_t start = 0; start < why.size();) {
        size_t end = std::min(why.find('\n', start), why.size());
        line.note(model.name + ": " + why.substr(start, end - start));
        start = end + 1;
    }
    return choice->resolution;
}

// Every (model, N) row, a progress line each on stderr.
int measureRows(const Command& c, const cli::CommandLine& line, gpu::Context& ctx,
                const std::vector<gpu::Context*>& more, const std::vector<Model>& models,
                std::vector<Row>& rows) {
    size_t total = models.size() * c.resolutions.size(), done = 0;
    auto started = std::chrono::steady_clock::now();
    for (const Model& model : models) {
        for (int res : c.resolutions) {
            std::string why;
            if (res == 0) {
                auto n = chooseN(c, line, ctx, model, why);
                if (!n) return line.fail(n.error().message);
                res = *n;
            }
            const double seconds =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
            std::fprintf(stderr, "stepmap-bench: [%zu/%zu] %s N=%d (%.0f s so far)\n", ++done, total,
                         model.name.c_str(), res, seconds);
            auto row = measure(ctx, more, model, res, c.set);
            if (!row) return line.fail(row.error().message);
            row->resChoice = why;
            rows.push_back(std::move(*row));
        }
    }
    return -1;
}

int writeOutputs(const Command& c, const cli::CommandLine& line, const std::vector<Row>& rows) {
    if (!c.jsonPath.empty()) {
        nlohmann::json list = nlohmann::json::array();
        for (const Row& r : rows)
            list.push_back(toJson(r));
        if (Status s = writeJsonFile(c.jsonPath, list); !s) return line.fail(s.error().message);
    }
    if (!c.csvPath.empty()) {
        std::string text = toCsv(rows);
        if (Status s = writeFileAtomically(c.csvPath, text.data(), text.size()); !s)
            return line.fail(s.error().message);
    }
    return cli::kExitSuccess;
}

} // namespace

int main(int argc, char** argv) {
    cli::CommandLine line("stepmap-bench", "[options]", kAbout);
    Command c;
    addOptions(line, c);
    if (int code = line.parse(argc, argv); code >= 0) return code;
    if (Status ok = finishCommand(c); !ok) return line.usageError(ok.error().message);
    for (const auto& [option, path] : {std::pair{"--json", c.jsonPath}, std::pair{"--csv", c.csvPath}}) {
        if (path.empty()) continue;
        if (Status s = checkWritable(option, path); !s) return line.fail(s.error().message);
    }
    std::vector<Model> models;
    if (int code = loadModels(c, line, models); code >= 0) return code;
    gpu::Context* ctx = nullptr;
    std::vector<gpu::Context*> more;
    if (int code = makeDevices(c, line, ctx, more); code >= 0) return code;
    std::vector<Row> rows;
    int code = measureRows(c, line, *ctx, more, models, rows);
    if (code < 0 && gpu::validationMessageCount() > 0)
        code = line.fail(std::to_string(gpu::validationMessageCount()) +
                         " Vulkan validation message(s), see above");
    for (gpu::Context* m : more)
        gpu::destroyContext(m);
    gpu::destroyContext(ctx);
    if (code >= 0) return code;
    printTables(rows, c.set);
    return writeOutputs(c, line, rows);
}
