// Writing a file all at once, the one way every output of the programs is written (images, .npy,
// JSON, CSV, PLY): the bytes go to a temporary file beside the target, created with O_EXCL and
// O_NOFOLLOW under a name no one can predict (so nothing planted there is written through), are
// flushed to disk (fsync), and the file is renamed over the target, whose folder is then flushed
// too, so that the new name survives a crash. Readers see the old file or the whole new one; a
// symlink at the target is replaced, its own target left alone.
#pragma once

#include <cstddef>
#include <filesystem>
#include <initializer_list>

#include "core/error.h"

namespace stepmap {

// A run of bytes of a file's content.
struct ByteSpan {
    const void* bytes;
    size_t size;
};

// Writes the spans, in order, to `path` atomically. The errors start with the path and say what is
// wrong: a missing folder, a folder where the file goes, a read-only folder, a full disk. On an
// error nothing is left behind (the temporary file is removed).
Status writeFileAtomically(const std::filesystem::path& path, std::initializer_list<ByteSpan> content);
Status writeFileAtomically(const std::filesystem::path& path, const void* bytes, size_t size);

// Flushes a folder's entries to disk (after a rename into it). A file system that cannot flush a
// folder (EINVAL) or is read-only counts as done.
Status syncFolder(const std::filesystem::path& folder);

} // namespace stepmap
