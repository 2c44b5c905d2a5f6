// libFuzzer target: the scene-file parser. Any input must give a Scene or an error, never a
// crash, a sanitizer report, a hang or runaway memory. Relative mesh paths resolve against an
// empty temporary folder, so they fail cleanly; procedural meshes are built for real.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

#include <unistd.h>

#include "scene/scene.h"

namespace {

const std::filesystem::path& emptyDir() {
    static const std::filesystem::path dir = [] {
        std::filesystem::path d = std::filesystem::temp_directory_path() /
                                  ("stepmap_fuzz_scene_" + std::to_string(::getpid()));
        std::filesystem::create_directories(d);
        return d;
    }();
    return dir;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    auto scene = stepmap::parseScene(text, "fuzz.json", emptyDir());
    (void)scene;
    return 0;
}
