// libFuzzer target: the glTF loading path (tinygltf, our accessor checks, finalizeMesh). The
// input is written to a temporary file, .gltf when it starts with '{' and .glb otherwise, in a
// folder that also holds the files a hostile uri reaches for (issue 31): a valid 72-byte buffer
// (b.bin), a FIFO (fifo.bin: a read would hang, caught by -timeout), a folder (dir.bin), a symlink
// out of the folder (out.bin -> ../secret.bin) and ../secret.bin itself. The corpus has uris naming
// each (tests/fuzz/corpus/gltf/uri_*.gltf) and a deeply nested file (deep_extras.gltf).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include <sys/stat.h>
#include <unistd.h>

#include "scene/mesh_io.h"

namespace {

const std::filesystem::path& tempDir() {
    static const std::filesystem::path dir = [] {
        const std::filesystem::path top = std::filesystem::temp_directory_path() /
                                          ("stepmap_fuzz_gltf_" + std::to_string(::getpid()));
        const std::filesystem::path d = top / "model";
        std::filesystem::create_directories(d / "dir.bin");
        const std::string buffer(72, '\0');
        std::ofstream(top / "secret.bin", std::ios::binary) << buffer;
        std::ofstream(d / "b.bin", std::ios::binary) << buffer;
        ::mkfifo((d / "fifo.bin").c_str(), 0600);
        std::error_code ec;
        std::filesystem::create_symlink("../secret.bin", d / "out.bin", ec);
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
