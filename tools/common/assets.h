// The assets folder, where the programs find the Stanford meshes and the deforming glTF models.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace stepmap::cli {

struct AssetsFolder {
    std::filesystem::path path;      // empty when no assets folder was found
    std::vector<std::string> looked; // the places looked, in order (for error messages)
};

// $STEPMAP_ASSETS when set (the only place looked, even if it does not exist); else the source
// tree's assets/ (STEPMAP_ASSETS_DIR, set by CMake); else the first folder named assets in the
// executable's folder (/proc/self/exe) or a folder above it (a binary moved away from its source
// tree); else ./assets in the current folder.
AssetsFolder findAssets();

} // namespace stepmap::cli
