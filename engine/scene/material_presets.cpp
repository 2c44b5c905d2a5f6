#include "scene/material_presets.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace stepmap {
namespace {

// Jensen et al. 2001, Table 1: sigma_s' and sigma_a in mm^-1 (R, G, B).
constexpr std::array<MaterialPreset, 11> kPresets{{
    {"apple", "apple", {2.29f, 2.39f, 1.97f}, {0.0030f, 0.0034f, 0.046f}, {1.0f, 1.0f, 1.0f}},
    {"chicken1", "chicken (sample 1)", {0.15f, 0.21f, 0.38f}, {0.015f, 0.077f, 0.19f}, {1.0f, 1.0f, 1.0f}},
    {"chicken2", "chicken (sample 2)", {0.19f, 0.25f, 0.32f}, {0.018f, 0.088f, 0.20f}, {1.0f, 1.0f, 1.0f}},
    {"cream", "cream", {7.38f, 5.47f, 3.15f}, {0.0002f, 0.0028f, 0.0163f}, {1.0f, 1.0f, 1.0f}},
    {"ketchup", "ketchup", {0.18f, 0.07f, 0.03f}, {0.061f, 0.97f, 1.45f}, {1.0f, 1.0f, 1.0f}},
    {"marble", "marble", {2.19f, 2.62f, 3.00f}, {0.0021f, 0.0041f, 0.0071f}, {1.0f, 1.0f, 1.0f}},
    {"potato", "potato", {0.68f, 0.70f, 0.55f}, {0.0024f, 0.0090f, 0.12f}, {1.0f, 1.0f, 1.0f}},
    {"skimmilk", "skim milk", {0.70f, 1.22f, 1.90f}, {0.0014f, 0.0025f, 0.0142f}, {1.0f, 1.0f, 1.0f}},
    {"skin1", "skin (type 1)", {0.74f, 0.88f, 1.01f}, {0.032f, 0.17f, 0.48f}, {1.0f, 1.0f, 1.0f}},
    {"skin2", "skin (type 2)", {1.09f, 1.59f, 1.79f}, {0.013f, 0.070f, 0.145f}, {1.0f, 1.0f, 1.0f}},
    {"wholemilk", "whole milk", {2.55f, 3.21f, 3.77f}, {0.0011f, 0.0024f, 0.014f}, {1.0f, 1.0f, 1.0f}},
}};

} // namespace

std::span<const MaterialPreset> materialPresets() { return kPresets; }

const MaterialPreset* findMaterialPreset(const std::string& name) {
    for (const MaterialPreset& p : kPresets)
        if (name == p.name) return &p;
    return nullptr;
}

std::string materialPresetNames() {
    std::string names;
    for (const MaterialPreset& p : kPresets) names += (names.empty() ? "" : ", ") + std::string(p.name);
    return names;
}

Status applyMaterialPreset(const MaterialPreset& preset, double sizeMm, const Mesh& mesh, float scale, Material& material) {
    if (!(sizeMm >= kMinPresetSizeMm && sizeMm <= kMaxPresetSizeMm))
        return makeError("size_mm must be in [0.01, 1e6] millimetres, got " + std::to_string(sizeMm));
    const glm::vec3 extent = mesh.bounds().extent();
    const double longest = double(std::max({extent.x, extent.y, extent.z}));
    if (!(longest > 0.0) || !std::isfinite(longest)) return makeError("the mesh has no extent to give a real size to");
    if (!(scale > 0.0f)) return makeError("transform.scale must be > 0 for a material preset");
    // Per mm -> per unit of the object's frame -> per world unit (objectMaterial multiplies by scale).
    const double perUnit = sizeMm / longest / double(scale);
    material.sigmaS = preset.reducedScattering * float(perUnit);
    material.sigmaA = preset.absorption * float(perUnit);
    material.g = 0.0f; // the table gives the reduced scattering coefficient
    material.colour = preset.colour;
    return {};
}

} // namespace stepmap
