// stepmap-viewer: the sample app. It wires options, models and the controls to a Session, in a
// window (window.cpp) or headless (headless.cpp).
#include <algorithm>
#include <string>

#include "app.h"
#include "viewer_log.h"

using namespace stepmap;
using namespace stepmap::viewer;

int main(int argc, char** argv) {
    Options options;
    if (int code = parseOptions(argc, argv, options); code >= 0) return code;
    auto script = parseScript(options.script);
    if (!script) return fail(script.error().message);

    std::vector<ModelEntry> models = listModels(findAssets(argv[0]), options.mesh);
    std::string startName = options.model.empty() ? (options.mesh.empty() ? "torus" : "mesh") : options.model;
    auto found =
        std::find_if(models.begin(), models.end(), [&](const ModelEntry& m) { return m.name == startName; });
    if (found == models.end()) {
        std::string names;
        for (const ModelEntry& m : models)
            names += (names.empty() ? "" : ", ") + m.name;
        std::string hint = startName == "mesh" ? " (give the file with --mesh)" : "";
        return fail("--model " + startName + ": no such model" + hint + "; available: " + names);
    }
    // A glTF given on the command line is checked before any window opens.
    if (!options.mesh.empty()) {
        auto mesh = loadModel(models.back());
        if (!mesh) return fail(mesh.error().message);
    }

    ViewerState state;
    state.settings.model = int(found - models.begin());
    state.modelCount = int(models.size());
    state.settings.resolution = options.resolution;
    state.settings.cpuReference = options.cpuReference;
    state.settings.vsync = options.vsync;
    Scene defaults = defaultScene();
    state.camera = state.homeCamera = OrbitCamera::fromCamera(defaults.camera);
    state.light = state.homeLight = LightControl::fromDirection(defaults.light.direction);

    if (options.headless) return runHeadless(options, state, std::move(models), *script);
    return runWindowed(options, state, std::move(models), *script);
}
