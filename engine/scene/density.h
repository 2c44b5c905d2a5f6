// Density fields for heterogeneous media, baked on the CPU into a DensityField (core/material.h)
// that the voxelize pass samples per voxel: procedural ones (a core, veins, a shell by depth below
// the surface) and volumes read from .npy files.
#pragma once

#include <cstdint>

#include "core/material.h"
#include "core/mesh.h"
#include "scene/npy.h"

namespace stepmap {

// A sphere of one density at the centre of the box, another density around it (a stone with a
// denser core, a fruit with a pit).
struct CoreDensity {
    float innerRadius = 0.25f; // object-space units, around the box centre
    float innerDensity = 4.0f; // >= 0
    float outerDensity = 1.0f; // >= 0
};

// Marble-like veins: thin sheets of denser medium, bent by fractal value noise.
// density = 1 + contrast * vein, where vein in [0, 1] is 1 on a sheet and falls off quickly.
struct VeinDensity {
    float frequency = 4.0f; // sheets across the box's longest side
    float contrast = 3.0f;  // >= 0; the density on a sheet is 1 + contrast
    uint32_t seed = 1;      // picks the noise; the same seed always gives the same field
};

// Skin over flesh: a layer of `thickness` (object units, measured from the rest-pose surface
// inwards) with outerDensity, the inside deeper than that with innerDensity. With transition > 0
// the density goes from outer to inner along a smoothstep over depths thickness -+ transition / 2.
struct ShellDensity {
    float thickness = 0.05f;   // > 0
    float outerDensity = 1.0f; // >= 0
    float innerDensity = 4.0f; // >= 0
    float transition = 0.0f;   // >= 0
};

// Bake `samples`^3 values over `box` (sample i at box.min + i * extent / (samples - 1), x fastest).
// Deterministic, no randomness beyond the seed. Requires samples >= 2 (callers validate).
DensityField bakeCoreDensity(const Bounds& box, int samples, const CoreDensity& core);
DensityField bakeVeinDensity(const Bounds& box, int samples, const VeinDensity& veins);

// Bake a shell over the mesh's rest pose on a lattice with one spacing h on every axis: h = the
// longest side of the bounds / (samples - 1); each axis gets as many samples as its extent needs,
// centred on the bounds (so the box may be a little larger than the bounds on the shorter axes).
// A sample is inside when the mesh's solid voxelization (reference::voxelize, robust for open
// meshes) says so; its depth is the unsigned distance to the nearest triangle. Samples outside
// the mesh get outerDensity, so trilinear lookups just inside the surface see the skin.
DensityField bakeShellDensity(const Mesh& mesh, int samples, const ShellDensity& shell);

// The density at depth `depth` below the surface (inside the mesh); shared by the bake and tests.
float shellDensityAtDepth(const ShellDensity& shell, float depth);

// A volume read from a .npy file, stretched over `box` (sample 0 on box.min, the last on
// box.max), every value multiplied by `scale` (>= 0).
DensityField densityFromVolume(const Bounds& box, NpyVolume volume, float scale);

} // namespace stepmap
