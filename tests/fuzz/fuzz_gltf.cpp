// libFuzzer target: the glTF loading path (tinygltf, our accessor checks, finalizeMesh). The
// input is written to a temporary file, .gltf when it starts with '{' and .glb otherwise, in an
// otherwise empty folder, so external buffer/image URIs fail cleanly.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include "scene/mesh_io.h"

namespace {

const std::filesystem::path& tempDir() {
    static const std::filesystem::path dir = [] {
        std::filesystem::path d = std::filesystem::temp_directory_path() /
                                  ("stepmap_fuzz_gltf_" + std::to_string(::getpid()));
        std::filesystem::create_directories(d);
        return d;
    }();
    return dir;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const bool text = size > 0 && data[0] == '{';
    const std::filesystem::path path = tempDir() / (text ? "input.gltf" : "input.glb");
    {
        std::ofstream out(path, std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    }
    auto mesh = stepmap::loadGltf(path);
    (void)mesh;
    std::filesystem::remove(path);
    return 0;
}
