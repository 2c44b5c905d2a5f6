// NumPy .npy output (format 1.0) and atomic file writes.
#include <bit>
#include <cerrno>
#include <string>
#include <system_error>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "scene/npy.h"

namespace stepmap {

namespace {

static_assert(std::endian::native == std::endian::little,
              ".npy output writes the host's bytes as little-endian");

struct Chunk {
    const void* bytes;
    size_t size;
};

std::string describe(int error) {
    return std::error_code(error, std::generic_category()).message();
}

// Write every chunk to a temporary file beside `path`, flush it to disk, then rename it over
// `path`. Readers see the old file or the whole new one, never a part.
Status writeChunksAtomically(const std::filesystem::path& path, std::initializer_list<Chunk> chunks) {
    namespace fs = std::filesystem;
    const std::string name = path.string();
    if (path.empty() || !path.has_filename()) return makeError("\"" + name + "\": not a file path");
    fs::path folder = path.parent_path();
    if (folder.empty()) folder = ".";
    std::error_code ec;
    if (!fs::exists(folder, ec)) return makeError(name + ": folder " + folder.string() + " does not exist");
    if (!fs::is_directory(folder, ec)) return makeError(name + ": " + folder.string() + " is not a folder");
    if (fs::is_directory(path, ec)) return makeError(name + ": is a folder");

    // mkstemp: a name no one can predict, created with O_EXCL (a symlink planted there is refused).
    std::string tempName = path.string() + ".tmp-XXXXXX";
    const int fd = ::mkostemp(tempName.data(), O_CLOEXEC);
    const fs::path temp = tempName;
    if (fd >= 0) {
        const mode_t mask = ::umask(0);
        ::umask(mask);
        ::fchmod(fd, 0666 & ~mask); // mkstemp creates 0600; give the file the usual permissions
    }
    if (fd < 0) {
        const int e = errno;
        std::string message = name + ": cannot create " + temp.string() + ": " + describe(e);
        if (e == EACCES || e == EROFS || e == EPERM) message += " (is the folder read-only?)";
        return makeError(message);
    }
    auto abandon = [&](const std::string& problem) {
        ::close(fd);
        ::unlink(temp.c_str());
        return makeError(name + ": " + problem);
    };
    for (const Chunk& chunk : chunks) {
        const char* p = static_cast<const char*>(chunk.bytes);
        size_t left = chunk.size;
        while (left > 0) {
            ssize_t written = ::write(fd, p, left);
            if (written < 0 && errno == EINTR) continue;
            if (written <= 0) {
                const int e = written < 0 ? errno : EIO;
                return abandon("write failed: " + describe(e) + (e == ENOSPC ? " (disk full)" : ""));
            }
            p += written;
            left -= size_t(written);
        }
    }
    if (::fsync(fd) != 0) {
        const int e = errno;
        if (e != EINVAL && e != EROFS)
            return abandon("flush to disk failed: " + describe(e)); // EINVAL: no fsync here
    }
    if (::close(fd) != 0) {
        const int e = errno;
        ::unlink(temp.c_str());
        return makeError(name + ": closing failed: " + describe(e));
    }
    fs::rename(temp, path, ec);
    if (ec) {
        std::error_code ignored;
        fs::remove(temp, ignored);
        return makeError(name + ": cannot rename " + temp.string() + " into place: " + ec.message());
    }
    return {};
}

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
    return writeChunksAtomically(path,
                                 {{header.data(), header.size()}, {data.data(), data.size() * sizeof(T)}});
}

} // namespace

Status writeNpy(const std::filesystem::path& path, const std::vector<float>& data, glm::ivec3 dims) {
    return writeArray(path, data, dims, "<f4");
}

Status writeNpy(const std::filesystem::path& path, const std::vector<uint8_t>& data, glm::ivec3 dims) {
    return writeArray(path, data, dims, "|u1");
}

Status writeFileAtomically(const std::filesystem::path& path, const void* bytes, size_t size) {
    return writeChunksAtomically(path, {{bytes, size}});
}

} // namespace stepmap
