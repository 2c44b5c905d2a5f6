// Procedural density fields for heterogeneous media, baked on the CPU into a DensityField
// (core/material.h) that the propagation pass samples per voxel.
#pragma once

#include <cstdint>

#include "core/material.h"
#include "core/mesh.h"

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

// Bake `samples`^3 values over `box` (sample i at box.min + i * extent / (samples - 1), x fastest).
// Deterministic, no randomness beyond the seed. Requires samples >= 2 (callers validate).
DensityField bakeCoreDensity(const Bounds& box, int samples, const CoreDensity& core);
DensityField bakeVeinDensity(const Bounds& box, int samples, const VeinDensity& veins);

} // namespace stepmap
