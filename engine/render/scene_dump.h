// --dump-scene: the resolved scene (world-space mesh, medium, light, camera) for an external
// renderer, so that a path-traced reference (tools/reference) sees exactly what the step map sees.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/error.h"
#include "scene/scene.h"

namespace stepmap {

// Writes into `folder` (created if needed):
// - mesh.ply: the mesh's triangles in world space (object transform applied), binary PLY;
// - scene.json: sigma_s, sigma_a, transmittance, light, camera, image size, background,
//   calibration, and the object-to-world matrix;
// - density.npy (float32, shape (z, y, x)) when the medium is heterogeneous; scene.json then
//   gives the object-space box its samples span (sample i at box_min + i * step, corner aligned).
// The names dumpScene may write (density.npy only for a heterogeneous medium).
inline const std::vector<std::string> kSceneDumpFiles = {"mesh.ply", "scene.json", "density.npy"};

Status dumpScene(const std::filesystem::path& folder, const Scene& scene);

} // namespace stepmap
