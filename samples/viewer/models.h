// The models the viewer offers: the procedural meshes, a glTF given with --mesh, and the Stanford
// scans and deforming glTF samples when the assets folder is found.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/mesh.h"
#include "scene/scene.h"

namespace stepmap::viewer {

struct ModelEntry {
    std::string name;   // shown in the panel and accepted by --model
    std::string source; // "procedural:<name>" or a glTF path
    // A scene file's model: its mesh (loaded), transform, material, light and camera. Else the
    // model is shown in the default scene's setup.
    std::shared_ptr<const Scene> scene;
};

// Procedural models first, then the assets' models that exist, then `meshPath` (as "mesh").
std::vector<ModelEntry> listModels(const std::filesystem::path& assets, const std::string& meshPath);

// Load a model's mesh. glTF meshes are centred and scaled to a longest side of 1, like the procedural
// ones. Errors name the file.
Expected<Mesh> loadModel(const ModelEntry& entry);

} // namespace stepmap::viewer
