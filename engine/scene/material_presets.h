// Measured materials by name: the reduced scattering and absorption coefficients of Jensen,
// Marschner, Levoy and Hanrahan, "A Practical Model for Subsurface Light Transport" (SIGGRAPH 2001),
// Table 1, per millimetre, RGB; the same published values pbrt-v4 ships as its named media.
// A preset becomes a Material for an object of a given real size: the coefficients per unit of the
// object's own frame are the per-millimetre ones times size_mm over the object's longest side.
#pragma once

#include <span>
#include <string>

#include <glm/glm.hpp>

#include "core/error.h"
#include "core/material.h"
#include "core/mesh.h"

namespace stepmap {

struct MaterialPreset {
    const char* name;          // "marble"
    const char* description;   // "marble (Jensen et al. 2001)"
    glm::vec3 reducedScattering; // sigma_s' per mm (R, G, B)
    glm::vec3 absorption;        // sigma_a per mm
    glm::vec3 colour;            // the draw's albedo colour: white, the colour comes from the coefficients
};

// Every preset, in the order --material list prints them.
std::span<const MaterialPreset> materialPresets();
// The preset named `name` (lower case, as listed), or nullptr.
const MaterialPreset* findMaterialPreset(const std::string& name);
// "apple, chicken1, ..." for messages.
std::string materialPresetNames();

// The default real size of an object, in millimetres, when a preset is given without one.
inline constexpr double kDefaultPresetSizeMm = 50.0;
// The accepted real sizes (millimetres).
inline constexpr double kMinPresetSizeMm = 0.01;
inline constexpr double kMaxPresetSizeMm = 1.0e6;

// Sets material.sigmaS (= sigma_s' with g = 0), sigmaA and g from `preset` for an object whose
// longest side (the mesh's bounding box, in its own frame) is `sizeMm` millimetres, with `scale`
// the scene's transform.scale (the material's coefficients are per world unit). The other fields
// (transmittance, colour, specular, ior, density, calibration) are left as they are. An error for
// a size out of range or a mesh with no extent.
Status applyMaterialPreset(const MaterialPreset& preset, double sizeMm, const Mesh& mesh, float scale, Material& material);

} // namespace stepmap
