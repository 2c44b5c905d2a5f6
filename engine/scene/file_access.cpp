// Reading files a user downloaded (file_access.h).
#include "scene/file_access.h"

#include <cerrno>
#include <climits>
#include <cstdlib>
#include <system_error>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "scene/limits.h"

namespace stepmap {

namespace {

std::string describe(int error) { return std::error_code(error, std::generic_category()).message(); }

// What a non-regular file is, for "is a FIFO, not a regular file".
const char* kindOf(mode_t mode) {
    if (S_ISDIR(mode)) return "a folder";
    if (S_ISFIFO(mode)) return "a FIFO";
    if (S_ISCHR(mode)) return "a character device";
    if (S_ISBLK(mode)) return "a block device";
    if (S_ISSOCK(mode)) return "a socket";
    return "not a regular file";
}

std::string notRegular(const std::string& name, mode_t mode, const char* what) {
    std::string kind = kindOf(mode);
    if (kind == "not a regular file") return name + ": is not a regular file";
    return name + ": is " + kind + ", not a " + (S_ISDIR(mode) ? std::string(what) : std::string("regular file"));
}

std::string shown(const std::filesystem::path& path) {
    const std::string s = path.string();
    return s.size() <= 256 ? s : excerpt(s, 256);
}

} // namespace

Expected<uint64_t> regularFileSize(const std::filesystem::path& path) {
    const std::string name = shown(path);
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) {
        const int e = errno;
        return makeError(name + (e == ENOENT ? std::string(": no such file") : ": cannot be read: " + describe(e)));
    }
    if (!S_ISREG(st.st_mode)) return makeError(notRegular(name, st.st_mode, "file"));
    return uint64_t(st.st_size);
}

Expected<std::vector<unsigned char>> readRegularFile(const std::filesystem::path& path, uint64_t maxBytes,
                                                     const char* what, bool noFollow) {
    const std::string name = shown(path);
    if (path.native().size() > limits::kPathBytes)
        return makeError(name + ": the path is longer than " + std::to_string(limits::kPathBytes) + " bytes");
    // O_NONBLOCK: opening a FIFO with no writer returns at once instead of waiting for one.
    const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY | (noFollow ? O_NOFOLLOW : 0));
    if (fd < 0) {
        const int e = errno;
        return makeError(name + (e == ENOENT ? std::string(": no such file") : ": cannot be read: " + describe(e)));
    }
    struct Closer {
        int fd;
        ~Closer() { ::close(fd); }
    } closer{fd};
    struct stat st {};
    if (::fstat(fd, &st) != 0) return makeError(name + ": cannot be read: " + describe(errno));
    if (!S_ISREG(st.st_mode)) return makeError(notRegular(name, st.st_mode, what));
    const uint64_t size = uint64_t(st.st_size);
    if (size > maxBytes)
        return makeError(name + ": " + std::to_string(size) + " bytes is more than the " + std::to_string(maxBytes) + " bytes a " +
                         what + " may have");
    std::vector<unsigned char> bytes(static_cast<size_t>(size));
    size_t done = 0;
    while (done < bytes.size()) {
        const ssize_t got = ::read(fd, bytes.data() + done, bytes.size() - done);
        if (got < 0 && errno == EINTR) continue;
        if (got < 0) return makeError(name + ": read failed: " + describe(errno));
        if (got == 0) return makeError(name + ": the file shrank while it was read");
        done += size_t(got);
    }
    return bytes;
}

std::string percentDecoded(const std::string& uri) {
    auto hex = [](char c) -> int {
        if (c >= '0' && c <= '9') return c - '0';
        if (c >= 'a' && c <= 'f') return c - 'a' + 10;
        if (c >= 'A' && c <= 'F') return c - 'A' + 10;
        return 0; // as tinygltf's decoder: a bad digit counts as 0
    };
    std::string out;
    out.reserve(uri.size());
    for (size_t i = 0; i < uri.size(); ++i) {
        if (uri[i] == '+') {
            out += ' ';
        } else if (uri[i] == '%' && uri.size() > i + 2) {
            out += char((hex(uri[i + 1]) << 4) | hex(uri[i + 2]));
            i += 2;
        } else {
            out += uri[i];
        }
    }
    return out;
}

Expected<std::filesystem::path> resolveInside(const std::filesystem::path& folder, const std::string& relative) {
    if (relative.find('\0') != std::string::npos) return makeError("contains a NUL byte");
    if (relative.empty()) return makeError("is empty");
    if (relative.size() > limits::kPathBytes)
        return makeError("is longer than " + std::to_string(limits::kPathBytes) + " bytes");
    char base[PATH_MAX];
    if (!::realpath(folder.empty() ? "." : folder.c_str(), base))
        return makeError("the model's folder cannot be resolved: " + describe(errno));
    // tinygltf joins the folder and the uri with '/', so an absolute uri is inside the folder too.
    const std::string joined = std::string(base) + "/" + relative;
    char real[PATH_MAX];
    if (!::realpath(joined.c_str(), real)) {
        const int e = errno;
        return makeError(e == ENOENT ? std::string("no such file") : "cannot be resolved: " + describe(e));
    }
    const std::string inside = base;
    const std::string resolved = real;
    const bool contained = resolved.size() > inside.size() && resolved.compare(0, inside.size(), inside) == 0 &&
                           (inside == "/" || resolved[inside.size()] == '/');
    if (!contained) return makeError("resolves outside the model's folder (" + excerpt(resolved, 96) + ")");
    struct stat st {};
    if (::stat(real, &st) != 0) return makeError("cannot be read: " + describe(errno));
    if (!S_ISREG(st.st_mode)) return makeError(std::string("is ") + kindOf(st.st_mode) + ", not a regular file");
    return std::filesystem::path(resolved);
}

} // namespace stepmap

namespace stepmap {

Status checkJsonNesting(std::string_view text, int maxDepth) {
    int depth = 0;
    bool inString = false;
    for (size_t i = 0; i < text.size(); ++i) {
        const char c = text[i];
        if (inString) {
            if (c == '\\') ++i; // the escaped character cannot end the string
            else if (c == '"') inString = false;
            continue;
        }
        if (c == '"') {
            inString = true;
        } else if (c == '[' || c == '{') {
            if (++depth > maxDepth)
                return makeError("arrays and objects nest more than " + std::to_string(maxDepth) + " deep (at byte " +
                                 std::to_string(i) + ")");
        } else if (c == ']' || c == '}') {
            --depth;
        }
    }
    return {};
}

} // namespace stepmap
