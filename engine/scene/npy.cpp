// NumPy .npy output (format 1.0), written atomically (scene/atomic_write.h).
#include <bit>
#include <string>

#include "scene/atomic_write.h"
#include "scene/npy.h"

namespace stepmap {

namespace {

static_assert(std::endian::native == std::endian::little,
              ".npy output writes the host's bytes as little-endian");

// The .npy header: magic, version 1.0, header length, then the dict padded with spaces and ended
// with '\n' so that the data starts at a multiple of 64 bytes.
std::string npyHeader(const char* descr, glm::ivec3 dims) {
    std::string dict = std::string("{'descr': '") + descr + "', 'fortran_order': False, 'shape': (" +
                       std::to_string(dims.z) + ", " + std::to_string(dims.y) + ", " +
                       std::to_string(dims.x) + "), }";
    const size_t unpadded = 10 + dict.size() + 1;
    dict.append((unpadded + 63) / 64 * 64 - unpadded, ' ');
    dict += '\n';
    std::string header = "\x93NUMPY";
    header += char(1);
    header += char(0);
    header += char(dict.size() & 0xff);
    header += char((dict.size() >> 8) & 0xff);
    return header + dict;
}

template <class T>
Status writeArray(const std::filesystem::path& path, const std::vector<T>& data, glm::ivec3 dims,
                  const char* descr) {
    const std::string shape =
        "(" + std::to_string(dims.z) + ", " + std::to_string(dims.y) + ", " + std::to_string(dims.x) + ")";
    if (dims.x <= 0 || dims.y <= 0 || dims.z <= 0)
        return makeError(path.string() + ": array shape " + shape + " must be positive");
    const size_t expected = size_t(dims.x) * size_t(dims.y) * size_t(dims.z);
    if (data.size() != expected)
        return makeError(path.string() + ": " + std::to_string(data.size()) + " values given for shape " +
                         shape + " (" + std::to_string(expected) + " needed)");
    const std::string header = npyHeader(descr, dims);
    return writeFileAtomically(path,
                               {{header.data(), header.size()}, {data.data(), data.size() * sizeof(T)}});
}

} // namespace

Status writeNpy(const std::filesystem::path& path, const std::vector<float>& data, glm::ivec3 dims) {
    return writeArray(path, data, dims, "<f4");
}

Status writeNpy(const std::filesystem::path& path, const std::vector<uint8_t>& data, glm::ivec3 dims) {
    return writeArray(path, data, dims, "|u1");
}

} // namespace stepmap
