// NumPy .npy files: writing (format 1.0, little-endian, C order) for --dump-grid and
// --dump-scene, and reading 3D density volumes (material.density kind "npy").
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "core/error.h"

namespace stepmap {

// Writes a float32 / uint8 array of shape (dims.z, dims.y, dims.x), so that numpy's arr[z, y, x]
// is voxel (x, y, z). Written atomically (scene/atomic_write.h): never half-written.
Status writeNpy(const std::filesystem::path& path, const std::vector<float>& data, glm::ivec3 dims);
Status writeNpy(const std::filesystem::path& path, const std::vector<uint8_t>& data, glm::ivec3 dims);

// A 3D array read from a .npy file: shape (z, y, x) on disk, so numpy's arr[z, y, x] is sample
// (x, y, z); values x fastest, then y, then z (the DensityField layout).
struct NpyVolume {
    glm::ivec3 dims{0};         // samples along x, y, z (each in [2, kNpyMaxSamplesPerAxis])
    std::vector<float> values;  // converted to float; all finite and >= 0
    std::string dtype;          // the header's descr, e.g. "<f4"
};

inline constexpr int kNpyMaxSamplesPerAxis = 512;
inline constexpr size_t kNpyMaxValues = size_t(1) << 24; // 64 MiB of float32 on the GPU

// Reads a density volume from a .npy file (format 1.0, 2.0 or 3.0). Accepted: dtype float32,
// float64, float16 or uint8 (either byte order), C order, three dimensions of at least 2 samples
// each (at most kNpyMaxSamplesPerAxis, kNpyMaxValues in all), every value finite and >= 0.
// Anything else (missing or unreadable file, bad magic, truncated or malformed header, other
// dtypes, Fortran order, a data size that does not match the shape, NaN, inf, a negative value)
// is one error that starts with the file's name and says what is wrong.
Expected<NpyVolume> readNpyVolume(const std::filesystem::path& path);

// The same for bytes already in memory; `name` starts the error messages. Never reads outside
// [bytes, bytes + size) (the fuzz target tests/fuzz/fuzz_npy.cpp calls this).
Expected<NpyVolume> parseNpyVolume(const uint8_t* bytes, size_t size, const std::string& name);

} // namespace stepmap
