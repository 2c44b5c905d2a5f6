#include "assets.h"

#include <cstdlib>

namespace stepmap::cli {

namespace fs = std::filesystem;

namespace {

fs::path executableDir() {
    std::error_code ec;
    const fs::path self = fs::read_symlink("/proc/self/exe", ec);
    return ec ? fs::path() : self.parent_path();
}

} // namespace

AssetsFolder findAssets() {
    AssetsFolder found;
    std::error_code ec;
    auto tryFolder = [&](const fs::path& folder) {
        found.looked.push_back(folder.lexically_normal().string());
        if (!fs::is_directory(folder, ec)) return false;
        found.path = folder.lexically_normal();
        return true;
    };
    if (const char* env = std::getenv("STEPMAP_ASSETS"); env && *env) {
        tryFolder(env);
        return found;
    }
    if (tryFolder(STEPMAP_ASSETS_DIR)) return found;
    for (fs::path dir = executableDir(); !dir.empty(); dir = dir.parent_path()) {
        if (tryFolder(dir / "assets")) return found;
        if (dir == dir.root_path()) break;
    }
    tryFolder(fs::current_path(ec) / "assets");
    return found;
}

} // namespace stepmap::cli
