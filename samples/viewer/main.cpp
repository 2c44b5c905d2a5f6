// stepmap-viewer: the sample app. It wires options, models and the controls to a Session, in a
// window (window.cpp) or headless (headless.cpp).
#include <algorithm>
#include <memory>
#include <string>

#include "app.h"
#include "assets.h"
#include "session.h"
#include "viewer_log.h"

using namespace stepmap;
using namespace stepmap::viewer;

int main(int argc, char** argv) {
    configureHostAllocator();
    Options options;
    if (int code = parseOptions(argc, argv, options); code >= 0) return code;
    auto script = parseScript(options.script);
    if (!script) return fail(script.error().message);

    std::vector<ModelEntry> models = listModels(cli::findAssets().path, options.mesh);
    // Files given on the command line are checked before any window opens.
    if (!options.mesh.empty()) {
        auto mesh = loadModel(models.back());
        if (!mesh) return fail(mesh.error().message);
    }
    std::shared_ptr<const Scene> sceneFile;
    if (!options.scenePath.empty()) {
        auto loaded = loadSceneFile(options.scenePath);
        if (!loaded) return fail(loaded.error().message);
        sceneFile = std::make_shared<const Scene>(std::move(*loaded));
        models.push_back({"scene", sceneFile->meshSource, sceneFile});
    }
    std::string startName = options.model;
    if (startName.empty()) startName = sceneFile ? "scene" : (options.mesh.empty() ? "torus" : "mesh");
    auto found =
        std::find_if(models.begin(), models.end(), [&](const ModelEntry& m) { return m.name == startName; });
    if (found == models.end()) {
        std::string names;
        for (const ModelEntry& m : models)
            names += (names.empty() ? "" : ", ") + m.name;
        std::string hint = startName == "mesh" ? " (give the file with --mesh)" : "";
        return fail("--model " + startName + ": no such model" + hint + "; available: " + names);
    }

    ViewerState state;
    Settings& st = state.settings;
    st.model = int(found - models.begin());
    state.modelCount = int(models.size());
    st.resolution = options.resolution;
    st.cpuReference = options.cpuReference;
    if (options.technique) st.technique = *options.technique;
    st.vertexLighting = options.vertexLighting;
    st.litMesh = options.litMesh;
    st.drawMesh = options.drawMesh;
    st.vsync = options.vsync;
    // --exposure / --tonemap: the draw's look (Renderer::setDisplayLook), as the panel sets it.
    const ImageLook look = cli::imageLook(options.exposure, options.tonemap);
    st.exposureEv = look.exposureEv;
    st.autoExposure = look.autoExposure;
    st.tonemap = look.tonemap;
    state.measureExposure = look.autoExposure;
    Scene start = defaultScene();
    if (sceneFile && startName == "scene") {
        // Start where the scene file is: its material, deformation, light, camera and N.
        start = *sceneFile;
        const Material& m = start.material;
        st.rgb = !m.isGrey();
        st.sigmaS = m.sigmaS;
        st.sigmaA = m.sigmaA;
        st.transmittance = m.transmittance;
        st.colour = m.colour;
        st.motion.deform = start.deform;
        st.motion.spin = false; // the scene's transform is what it asks for
        if (!options.resolutionGiven) st.resolution = start.resolution;
        if (options.headless && !options.sizeGiven) options.size = start.imageSize;
    }
    if (sceneFile && startName == "scene") {
        st.calibration = start.material.calibration;
        if (start.material.isHeterogeneous()) st.density.kind = DensityKind::SceneFile;
        st.propagation = start.propagation.softmin()   ? PropagationMethod::Softmin
                         : start.propagation.fluence() ? PropagationMethod::Fluence
                                                       : PropagationMethod::Exact;
        if (start.propagation.softmin()) st.temperature = start.propagation.temperature;
        if (!options.technique) st.technique = start.technique.kind;
    }
    state.camera = state.homeCamera = OrbitCamera::fromCamera(start.camera);
    glm::vec3 centre = glm::vec3(start.transform.matrix() * glm::vec4(start.mesh.bounds().center(), 1.0f));
    st.lights.clear();
    for (const Light& l : start.lights())
        st.lights.push_back(LightEdit::fromLight(l, centre));
    state.homeLights = st.lights;
    state.autoRequest = options.resolutionRequest;
    state.chooseResolution = options.resolutionRequest.chooses();

    if (options.headless) return runHeadless(options, state, std::move(models), *script);
    return runWindowed(options, state, std::move(models), *script);
}
