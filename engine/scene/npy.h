// Writing NumPy .npy files (format 1.0, little-endian, C order) for --dump-grid.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include <glm/glm.hpp>

#include "core/error.h"

namespace stepmap {

// Writes a float32 / uint8 array of shape (dims.z, dims.y, dims.x), so that numpy's arr[z, y, x]
// is voxel (x, y, z). Written to a temporary name, then renamed: never half-written.
Status writeNpy(const std::filesystem::path& path, const std::vector<float>& data, glm::ivec3 dims);
Status writeNpy(const std::filesystem::path& path, const std::vector<uint8_t>& data, glm::ivec3 dims);

// Write `bytes` to `path` atomically (temporary file in the same folder, then rename). Errors
// name the path: missing folder, read-only folder, disk full.
Status writeFileAtomically(const std::filesystem::path& path, const void* bytes, size_t size);

} // namespace stepmap
