// Atomic file writes (atomic_write.h).
#include "scene/atomic_write.h"

#include <cerrno>
#include <cstdio>
#include <string>
#include <system_error>

#include <fcntl.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <unistd.h>

namespace stepmap {

namespace {

namespace fs = std::filesystem;

std::string describe(int error) {
    return std::error_code(error, std::generic_category()).message();
}

// ".<name>.tmp-<16 random hex digits>" beside `path`.
fs::path temporaryName(const fs::path& path) {
    unsigned char random[8] = {};
    size_t got = 0;
    while (got < sizeof random) {
        const ssize_t n = ::getrandom(random + got, sizeof random - got, 0);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) break; // cannot happen on Linux >= 3.17; the name is then still unique by O_EXCL
        got += size_t(n);
    }
    char hex[17];
    for (size_t i = 0; i < sizeof random; ++i)
        std::snprintf(hex + 2 * i, 3, "%02x", random[i]);
    return path.parent_path() / ("." + path.filename().string() + ".tmp-" + hex);
}

// Creates the temporary file: O_EXCL and O_NOFOLLOW, so that a file or symlink already there is
// never opened, mode 0666 less the umask, as an ordinary new file. A clash of names (EEXIST) tries
// another name.
int createTemporary(const fs::path& path, fs::path& temp) {
    for (int attempt = 0; attempt < 16; ++attempt) {
        temp = temporaryName(path);
        const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
        if (fd >= 0 || errno != EEXIST) return fd;
    }
    return -1;
}

Status writeAll(int fd, std::initializer_list<ByteSpan> content) {
    for (const ByteSpan& span : content) {
        const char* p = static_cast<const char*>(span.bytes);
        size_t left = span.size;
        while (left > 0) {
            const ssize_t written = ::write(fd, p, left);
            if (written < 0 && errno == EINTR) continue;
            if (written <= 0) {
                const int e = written < 0 ? errno : EIO;
                return makeError("write failed: " + describe(e) + (e == ENOSPC ? " (disk full)" : ""));
            }
            p += written;
            left -= size_t(written);
        }
    }
    if (::fsync(fd) != 0 && errno != EINVAL && errno != EROFS)
        return makeError("flush to disk failed: " + describe(errno));
    return {};
}

} // namespace

Status syncFolder(const fs::path& folder) {
    const int fd = ::open(folder.empty() ? "." : folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0)
        return makeError(folder.string() + ": cannot open the folder to flush it: " + describe(errno));
    const int synced = ::fsync(fd), e = errno;
    ::close(fd);
    if (synced != 0 && e != EINVAL && e != EROFS)
        return makeError(folder.string() + ": flushing the folder failed: " + describe(e));
    return {};
}

Status writeFileAtomically(const fs::path& path, std::initializer_list<ByteSpan> content) {
    const std::string name = path.string();
    if (path.empty() || !path.has_filename()) return makeError("\"" + name + "\": not a file path");
    const fs::path folder = path.parent_path().empty() ? fs::path(".") : path.parent_path();
    struct stat st {};
    if (::stat(folder.c_str(), &st) != 0)
        return makeError(name + ": folder " + folder.string() + " does not exist");
    if (!S_ISDIR(st.st_mode)) return makeError(name + ": " + folder.string() + " is not a folder");
    if (::lstat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) return makeError(name + ": is a folder");

    fs::path temp;
    const int fd = createTemporary(folder / path.filename(), temp);
    if (fd < 0) {
        const int e = errno;
        std::string message = name + ": cannot create a file in " + folder.string() + ": " + describe(e);
        if (e == EACCES || e == EROFS || e == EPERM) message += " (is the folder read-only?)";
        return makeError(message);
    }
    Status written = writeAll(fd, content);
    if (::close(fd) != 0 && written) written = makeError("closing failed: " + describe(errno));
    if (written && ::rename(temp.c_str(), path.c_str()) != 0)
        written = makeError("cannot rename " + temp.string() + " into place: " + describe(errno));
    if (!written) {
        ::unlink(temp.c_str());
        return makeError(name + ": " + written.error().message);
    }
    if (Status synced = syncFolder(folder); !synced) return makeError(name + ": " + synced.error().message);
    return {};
}

Status writeFileAtomically(const fs::path& path, const void* bytes, size_t size) {
    return writeFileAtomically(path, {ByteSpan{bytes, size}});
}

} // namespace stepmap
