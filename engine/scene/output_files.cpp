// Outputs that are all or nothing (output_files.h).
#include "scene/output_files.h"

#include "scene/atomic_write.h"

#include <cerrno>
#include <cstdlib>
#include <system_error>

#include <sys/stat.h>
#include <unistd.h>

namespace stepmap {

namespace {

namespace fs = std::filesystem;

std::string describe(int error) { return std::error_code(error, std::generic_category()).message(); }

fs::path parentOf(const fs::path& p) {
    fs::path parent = p.parent_path();
    return parent.empty() ? fs::path(".") : parent;
}

// The path with its existing part's symlinks resolved, for comparing two outputs.
fs::path comparable(const fs::path& p) {
    std::error_code ec;
    fs::path c = fs::weakly_canonical(fs::absolute(p, ec), ec);
    return ec ? fs::absolute(p).lexically_normal() : c;
}

mode_t currentUmask() {
    const mode_t mask = ::umask(0);
    ::umask(mask);
    return mask;
}

} // namespace

Status checkDistinctOutputs(const std::vector<OutputTarget>& targets) {
    struct Written {
        fs::path path;
        size_t target;
    };
    std::vector<Written> written;
    for (size_t i = 0; i < targets.size(); ++i) {
        const fs::path base = comparable(targets[i].path);
        if (targets[i].files.empty()) written.push_back({base, i});
        for (const std::string& name : targets[i].files) written.push_back({base / name, i});
    }
    auto clash = [&](size_t a, size_t b, const std::string& how) {
        return makeError(targets[b].option + " " + targets[b].path.string() + " " + how + " " + targets[a].option + " " +
                         targets[a].path.string() + ": give them different paths");
    };
    for (size_t i = 0; i < written.size(); ++i)
        for (size_t j = i + 1; j < written.size(); ++j)
            if (written[i].path == written[j].path && written[i].target != written[j].target)
                return clash(written[i].target, written[j].target, "writes the same file as");
    for (size_t i = 0; i < targets.size(); ++i) {
        if (targets[i].files.empty()) continue;
        const fs::path folder = comparable(targets[i].path);
        for (size_t j = 0; j < targets.size(); ++j)
            if (j != i && targets[j].files.empty() && comparable(targets[j].path) == folder)
                return clash(i, j, "is the folder of");
    }
    return {};
}

Expected<fs::path> makeStagingFolder(const fs::path& target, const std::string& option) {
    const fs::path folder = parentOf(target);
    const std::string name = option + " " + target.string();
    struct stat st {};
    if (::stat(folder.c_str(), &st) != 0) return makeError(name + ": the folder " + folder.string() + " does not exist");
    if (!S_ISDIR(st.st_mode)) return makeError(name + ": " + folder.string() + " is not a folder");
    std::string pattern = (folder / ".stepmap-XXXXXX").string();
    if (!::mkdtemp(pattern.data())) {
        const int e = errno;
        if (e == EACCES || e == EROFS || e == EPERM)
            return makeError(name + ": the folder " + folder.string() + " is not writable");
        return makeError(name + ": cannot write in " + folder.string() + ": " + describe(e));
    }
    return fs::path(pattern);
}

OutputFiles::~OutputFiles() {
    for (const Entry& e : entries_) {
        std::error_code ec;
        if (!e.stage.empty()) fs::remove_all(e.stage, ec); // our own folder; remove_all does not follow symlinks
    }
}

Status OutputFiles::prepare(const std::vector<OutputTarget>& targets) {
    for (const OutputTarget& t : targets) {
        const std::string name = t.option + " " + t.path.string();
        if (t.path.empty() || !t.path.has_filename()) return makeError(name + ": not a file or folder name");
        struct stat st {};
        const bool exists = ::lstat(t.path.c_str(), &st) == 0;
        if (t.files.empty() && exists && S_ISDIR(st.st_mode)) return makeError(name + ": is a folder");
        if (!t.files.empty() && exists && S_ISLNK(st.st_mode))
            return makeError(name + ": is a symlink (name the folder it points to)");
        if (!t.files.empty() && exists && !S_ISDIR(st.st_mode)) return makeError(name + ": is a file, not a folder");
        if (!t.files.empty() && exists && ::access(t.path.c_str(), W_OK | X_OK) != 0)
            return makeError(name + ": the folder is not writable");
        for (const std::string& file : t.files) {
            struct stat fileStat {};
            if (exists && ::lstat((t.path / file).c_str(), &fileStat) == 0 && S_ISDIR(fileStat.st_mode))
                return makeError(name + ": " + (t.path / file).string() + " is a folder, where the run writes a file");
        }
        Expected<fs::path> stage = makeStagingFolder(t.path, t.option);
        if (!stage) return stage.error(); // the destructor removes the stages made so far
        entries_.push_back({t, *stage});
    }
    return {};
}

fs::path OutputFiles::staged(size_t i) const {
    const Entry& e = entries_.at(i);
    return e.target.files.empty() ? e.stage / e.target.path.filename() : e.stage;
}

Status OutputFiles::commit() {
    const mode_t folderMode = 0777 & ~currentUmask();
    for (Entry& e : entries_) {
        const std::string name = e.target.option + " " + e.target.path.string();
        auto failed = [&](const std::string& what, int error) {
            return makeError(name + ": cannot move the finished output into place (" + what + "): " + describe(error));
        };
        if (e.target.files.empty()) {
            if (::rename(staged(size_t(&e - entries_.data())).c_str(), e.target.path.c_str()) != 0)
                return failed("rename", errno);
            if (Status synced = syncFolder(parentOf(e.target.path)); !synced) return synced;
        } else {
            struct stat st {};
            if (::lstat(e.target.path.c_str(), &st) != 0) {
                ::chmod(e.stage.c_str(), folderMode); // mkdtemp made it 0700
                if (::rename(e.stage.c_str(), e.target.path.c_str()) != 0) return failed("rename", errno);
                e.stage.clear();
                if (Status synced = syncFolder(parentOf(e.target.path)); !synced) return synced;
                continue;
            }
            for (const std::string& file : e.target.files) {
                const fs::path from = e.stage / file;
                if (::access(from.c_str(), F_OK) != 0) continue; // an optional file (density.npy)
                if (::rename(from.c_str(), (e.target.path / file).c_str()) != 0) return failed(file, errno);
            }
            if (Status synced = syncFolder(e.target.path); !synced) return synced;
        }
        std::error_code ec;
        fs::remove_all(e.stage, ec);
        e.stage.clear();
    }
    return {};
}

} // namespace stepmap
