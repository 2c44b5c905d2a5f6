// --dump-grid: every field of the voxel grid as NumPy .npy files, plus grid.json.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/material.h"
#include "reference/reference.h"

namespace stepmap {

// Writes solid.npy, surface.npy (uint8 0/1), a.npy, w.npy, cost.npy (float32; first channel
// when RGB; every array of shape (z, y, x)) and grid.json (dims, origin, voxel_size, cutoff,
// channels) into `folder`, creating it if needed.
// The names dumpGrid writes (for checking outputs before a render: scene/output_files.h).
inline const std::vector<std::string> kGridDumpFiles = {"solid.npy", "surface.npy", "a.npy", "w.npy", "cost.npy", "grid.json"};

Status dumpGrid(const std::filesystem::path& folder, const reference::VoxelGrid& grid, const PropagationSettings& settings);

} // namespace stepmap
