// Which technique renders the translucency: the voxel methods (the step map and its variants, the
// fluence solve: everything PropagationSettings selects), or one of the two baselines that
// real-time engines ship, measured against them (docs/method.md, "Baseline techniques").
#pragma once

#include <string>

namespace stepmap {

enum class Technique {
    Voxel,       // the voxel grid: voxelize, light, propagate (or fluence), radiance, shade
    Thickness,   // the object's thickness along each light from a light depth map (passes/thickness.h)
    ScreenSpace, // per-pixel irradiance blurred in screen space with a diffusion profile (passes/screen_space.h)
};

struct TechniqueSettings {
    Technique kind = Technique::Voxel;
    int mapSize = 256; // thickness, screen-space: texels per side of each light's depth map (kMinThicknessMap .. kMaxThicknessMap)
    int taps = 25;     // screen-space: taps of the separable kernel, odd (kMinScreenSpaceTaps .. kMaxScreenSpaceTaps)
    // screen-space: add the thin parts' transmittance through the light depth map (the engines'
    // usual extra term, the thickness technique's) to the irradiance before the blur.
    bool transmittance = false;
    bool voxel() const { return kind == Technique::Voxel; }
    bool thickness() const { return kind == Technique::Thickness; }
    bool screenSpace() const { return kind == Technique::ScreenSpace; }
};

inline const char* techniqueName(Technique t) {
    switch (t) {
    case Technique::Thickness: return "thickness";
    case Technique::ScreenSpace: return "screen-space";
    default: return "voxel";
    }
}

// "voxel", "thickness" or "screen-space" (the scene file's "technique", the programs' --technique);
// false (t unchanged) for anything else.
inline bool parseTechnique(const std::string& s, Technique& t) {
    if (s == "voxel") t = Technique::Voxel;
    else if (s == "thickness") t = Technique::Thickness;
    else if (s == "screen-space") t = Technique::ScreenSpace;
    else return false;
    return true;
}

// The thickness technique's map sizes (STEPMAP_THICKNESS_MIN_MAP, _MAX_MAP in thickness_shared.h).
inline constexpr int kMinThicknessMap = 16;
inline constexpr int kMaxThicknessMap = 2048;
// The screen-space kernel's taps (STEPMAP_SS_MIN_TAPS, _MAX_TAPS in screen_space_shared.h).
inline constexpr int kMinScreenSpaceTaps = 3;
inline constexpr int kMaxScreenSpaceTaps = 63;

inline constexpr const char* kTechniqueNames = "voxel, thickness or screen-space";

} // namespace stepmap
