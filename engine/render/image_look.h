// Exposure and tone mapping for displayed images (PNG output; the viewer applies the same in its
// draw): --exposure EV|auto and --tonemap none|neutral|aces. EXR output is never changed.
#pragma once

#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "tonemap_shared.h"

namespace stepmap {

enum class Tonemap { None = STEPMAP_TONEMAP_NONE, Neutral = STEPMAP_TONEMAP_NEUTRAL, Aces = STEPMAP_TONEMAP_ACES };
const char* tonemapName(Tonemap t);               // "none", "neutral", "aces"
bool parseTonemap(const std::string& s, Tonemap& out);

struct ImageLook {
    float exposureEv = 0.0f;  // the image is multiplied by 2^exposureEv
    bool autoExposure = false; // choose exposureEv from the object's pixels (autoExposureEv)
    Tonemap tonemap = Tonemap::None;
    bool changesImage() const { return autoExposure || exposureEv != 0.0f || tonemap != Tonemap::None; }
};

// The range --exposure accepts.
inline constexpr float kMaxExposureEv = 20.0f;

// What auto exposure found, for the line the programs print.
struct AutoExposure {
    float exposureEv = 0.0f;
    size_t objectPixels = 0;
    double clippedShare = 0.0; // of the object's pixels: a channel at full scale after the look
    double meanLevel = 0.0;    // the object's mean sRGB-encoded level (0..1) after the look
};

// The line the programs print after auto exposure chose: "exposure auto: +6.25 EV (tonemap
// neutral): 1.5 % of the object's 12197 pixels at full scale, mean level 30 %".
std::string autoExposureSummary(const AutoExposure& chosen, Tonemap tonemap);

// Auto exposure's bounds: the share of the object's pixels at full scale, and their mean encoded level.
inline constexpr double kAutoExposureClipped = 0.015;
inline constexpr double kAutoExposureMeanLevel = 0.55;

// The exposure (in steps of 1/8 EV, within +-kMaxExposureEv) that brings the object's pixels (those
// that differ from `background`) as high as they go with at most kAutoExposureClipped of them at
// full scale and their mean encoded level at most kAutoExposureMeanLevel. With no object pixel: 0.
AutoExposure autoExposureEv(const std::vector<float>& rgba, glm::vec3 background, Tonemap tonemap);
// The clipped share and mean level of the object's pixels at `exposureEv` (what AutoExposure reports).
AutoExposure measureLook(const std::vector<float>& rgba, glm::vec3 background, float exposureEv, Tonemap tonemap);

// Applies exposure and tone map to linear RGBA in place (alpha untouched) at the object's pixels:
// those equal to `background` keep it (it is a display colour, not light). With autoExposure the
// exposure is chosen first (and returned through `chosen` when given).
void applyImageLook(std::vector<float>& rgba, glm::vec3 background, const ImageLook& look, AutoExposure* chosen = nullptr);

} // namespace stepmap
