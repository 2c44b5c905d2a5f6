// The files a glTF model names: its buffers' uris are checked against the model's folder and the
// byteLengths before tinygltf runs, and tinygltf reads through callbacks that open nothing else.
#include <climits>
#include <cstdlib>

#include <nlohmann/json.hpp>

#include "scene/file_access.h"
#include "scene/gltf_internal.h"
#include "scene/limits.h"

namespace stepmap::gltf {

namespace {

std::string canonical(const std::string& path) {
    char real[PATH_MAX];
    if (!::realpath(path.c_str(), real)) return {};
    return real;
}

bool fileExists(const std::string& path, void* user) {
    const auto* files = static_cast<const ExternalFiles*>(user);
    return files->allowed.count(canonical(path)) != 0;
}

std::string expandFilePath(const std::string& path, void*) { return path; } // no ~ or $VAR expansion

bool readWholeFile(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
    const auto* files = static_cast<const ExternalFiles*>(user);
    const std::string real = canonical(path);
    auto it = files->allowed.find(real);
    if (it == files->allowed.end()) {
        if (err) *err += "not read (only the buffers the model's folder holds are read)";
        return false;
    }
    Expected<std::vector<unsigned char>> bytes = readRegularFile(real, it->second, "buffer file", /*noFollow=*/true);
    if (!bytes || bytes->size() != it->second) {
        if (err) *err += bytes ? "the file changed while it was read" : bytes.error().message;
        return false;
    }
    *out = std::move(bytes).value();
    return true;
}

// How many bytes the base64 payload of a data uri decodes to (padding counted off).
uint64_t base64Bytes(const std::string& uri) {
    const size_t comma = uri.find(',');
    if (comma == std::string::npos) return 0;
    size_t n = uri.size() - comma - 1;
    size_t pad = 0;
    while (pad < 2 && n > pad && uri[uri.size() - 1 - pad] == '=') ++pad;
    return uint64_t(n) / 4 * 3 + (n % 4 == 0 ? 0 : n % 4 - 1) - (n % 4 == 0 ? pad : 0);
}

} // namespace

Expected<ExternalFiles> checkExternalFiles(std::string_view json, const std::filesystem::path& folder) {
    ExternalFiles files;
    nlohmann::json root = nlohmann::json::parse(json.begin(), json.end(), nullptr, /*allow_exceptions=*/false);
    if (root.is_discarded() || !root.is_object()) return files; // tinygltf says what is wrong with it
    if (auto nodes = root.find("nodes"); nodes != root.end() && nodes->is_array() && nodes->size() > limits::kNodes)
        return makeError("nodes: " + std::to_string(nodes->size()) + " nodes, more than the " + std::to_string(limits::kNodes) +
                         " a model may have");
    auto buffers = root.find("buffers");
    if (buffers == root.end() || !buffers->is_array()) return files;
    uint64_t total = 0;
    for (size_t i = 0; i < buffers->size(); ++i) {
        const nlohmann::json& b = (*buffers)[i];
        const std::string element = "buffer " + std::to_string(i);
        if (!b.is_object()) continue;
        auto lengthIt = b.find("byteLength");
        if (lengthIt == b.end() || !lengthIt->is_number_unsigned()) continue; // tinygltf's message
        const uint64_t byteLength = lengthIt->get<uint64_t>();
        if (byteLength > limits::kModelFileBytes)
            return makeError(element + ": byteLength " + std::to_string(byteLength) + " is more than the " +
                             std::to_string(limits::kModelFileBytes) + " bytes a buffer may have");
        total += byteLength;
        if (total > limits::kModelBufferBytes)
            return makeError(element + ": the buffers add up to more than the " + std::to_string(limits::kModelBufferBytes) +
                             " bytes a model may have");
        auto uriIt = b.find("uri");
        if (uriIt == b.end() || !uriIt->is_string()) continue; // the .glb's BIN chunk
        const std::string& uri = uriIt->get_ref<const std::string&>();
        if (tinygltf::IsDataURI(uri)) {
            const uint64_t holds = base64Bytes(uri);
            if (holds != byteLength)
                return makeError(element + ": uri: the data uri " + excerpt(uri, 40) + " holds " + std::to_string(holds) +
                                 " bytes, byteLength says " + std::to_string(byteLength));
            continue;
        }
        Expected<std::filesystem::path> real = resolveInside(folder, percentDecoded(uri));
        if (!real) return makeError(element + ": uri " + excerpt(uri) + ": " + real.error().message);
        Expected<uint64_t> size = regularFileSize(*real);
        if (!size) return makeError(element + ": uri " + excerpt(uri) + ": " + size.error().message);
        if (*size != byteLength)
            return makeError(element + ": uri " + excerpt(uri) + ": the file has " + std::to_string(*size) +
                             " bytes, byteLength says " + std::to_string(byteLength));
        files.allowed[real->string()] = byteLength;
    }
    return files;
}

tinygltf::FsCallbacks fsCallbacks(const ExternalFiles& files) {
    tinygltf::FsCallbacks fs{};
    fs.FileExists = &fileExists;
    fs.ExpandFilePath = &expandFilePath;
    fs.ReadWholeFile = &readWholeFile;
    fs.WriteWholeFile = nullptr;
    fs.user_data = const_cast<ExternalFiles*>(&files);
    return fs;
}

} // namespace stepmap::gltf
