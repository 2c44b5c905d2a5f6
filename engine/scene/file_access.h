// Reading files a user downloaded: only regular files (never a folder, FIFO, device or socket),
// sizes checked on the open file before reading, and glTF uris kept inside the model's folder.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.h"

namespace stepmap {

// The whole of `path` if it is a regular file of at most `maxBytes` bytes. The file is opened
// without blocking (a FIFO cannot hang it) and checked with fstat before anything is read or
// allocated. Errors start with the path: "x.bin: is a FIFO, not a regular file", "x.bin: 5368709120
// bytes is more than the 1073741824 bytes a model file may have".
// With noFollow the last component must not be a symlink (for a path already resolved).
Expected<std::vector<unsigned char>> readRegularFile(const std::filesystem::path& path, uint64_t maxBytes,
                                                     const char* what = "file", bool noFollow = false);

// The size of `path` if it is a regular file (following symlinks), else an error saying what it is.
Expected<uint64_t> regularFileSize(const std::filesystem::path& path);

// A glTF uri as tinygltf reads it: %XX decoded, '+' as a space.
std::string percentDecoded(const std::string& uri);

// The canonical path of `relative` (a decoded uri) below `folder` once `..` and symlinks are
// resolved, if it stays inside realpath(folder) and names an existing regular file. Otherwise an
// error saying why ("resolves outside the model's folder", "is a folder", "no such file").
Expected<std::filesystem::path> resolveInside(const std::filesystem::path& folder, const std::string& relative);

} // namespace stepmap

namespace stepmap {

// Whether the arrays and objects of JSON `text` nest at most `maxDepth` deep, found by one pass
// over the bytes (strings skipped) before any parser sees the text. The error says where
// ("arrays and objects nest more than 64 deep (at byte 812)").
Status checkJsonNesting(std::string_view text, int maxDepth);

} // namespace stepmap
