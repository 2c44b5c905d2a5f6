#include "models.h"

#include "scene/mesh_io.h"
#include "scene/scene.h"

namespace stepmap::viewer {

namespace fs = std::filesystem;

std::vector<ModelEntry> listModels(const fs::path& assets, const std::string& meshPath) {
    std::vector<ModelEntry> models;
    for (const char* p : {"torus", "sphere", "box", "plate"})
        models.push_back({p, std::string("procedural:") + p});
    if (!assets.empty()) {
        const std::pair<const char*, fs::path> files[] = {
            {"bunny", "bunny.glb"},
            {"dragon", "dragon.glb"},
            {"buddha", "buddha.glb"},
            {"cesium_man", fs::path("deforming") / "CesiumMan.glb"},
            {"morph_sphere", fs::path("deforming") / "AnimatedMorphSphere.glb"},
        };
        std::error_code ec;
        for (const auto& [name, file] : files)
            if (fs::is_regular_file(assets / file, ec)) models.push_back({name, (assets / file).string()});
    }
    if (!meshPath.empty()) models.push_back({"mesh", meshPath});
    return models;
}

Expected<Mesh> loadModel(const ModelEntry& entry) {
    if (entry.scene) return entry.scene->mesh;
    if (entry.source.rfind("procedural:", 0) == 0) return loadMeshSource(entry.source, {});
    auto mesh = loadGltf(entry.source);
    if (!mesh) return mesh.error();
    normaliseMesh(*mesh);
    return mesh;
}

} // namespace stepmap::viewer
