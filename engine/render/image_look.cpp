#include "render/image_look.h"

#include <cmath>
#include <cstdio>

#include "render/image_io.h"

namespace stepmap {

const char* tonemapName(Tonemap t) {
    switch (t) {
    case Tonemap::Neutral: return "neutral";
    case Tonemap::Aces: return "aces";
    case Tonemap::None: break;
    }
    return "none";
}

bool parseTonemap(const std::string& s, Tonemap& out) {
    if (s == "none") out = Tonemap::None;
    else if (s == "neutral") out = Tonemap::Neutral;
    else if (s == "aces") out = Tonemap::Aces;
    else return false;
    return true;
}

namespace {

// A pixel of the object: not the background colour, within the half-float read-back's rounding.
bool isObject(const float* px, glm::vec3 background) {
    for (int c = 0; c < 3; ++c)
        if (std::fabs(px[c] - background[c]) > 1e-3f * std::max(background[c], 1e-3f)) return true;
    return false;
}

glm::vec3 looked(const float* px, float gain, Tonemap tonemap) {
    return shader::displayColour(glm::vec3(px[0], px[1], px[2]), gain, int(tonemap));
}

} // namespace

std::string autoExposureSummary(const AutoExposure& chosen, Tonemap tonemap) {
    char line[256];
    std::snprintf(line, sizeof line,
                  "exposure auto: %+.3g EV (tonemap %s): %.1f %% of the object's %zu pixels at full scale, mean level %.0f %%",
                  chosen.exposureEv, tonemapName(tonemap), 100.0 * chosen.clippedShare, chosen.objectPixels,
                  100.0 * chosen.meanLevel);
    return line;
}

AutoExposure measureLook(const std::vector<float>& rgba, glm::vec3 background, float exposureEv, Tonemap tonemap) {
    AutoExposure m;
    m.exposureEv = exposureEv;
    const float gain = std::exp2(exposureEv);
    size_t clipped = 0;
    double level = 0.0;
    for (size_t i = 0; i + 3 < rgba.size(); i += 4) {
        if (!isObject(&rgba[i], background)) continue;
        ++m.objectPixels;
        const glm::vec3 c = looked(&rgba[i], gain, tonemap);
        const float peak = std::max(c.r, std::max(c.g, c.b));
        if (linearToSrgb(peak) >= 254.5 / 255.0) ++clipped; // encodes to 255
        level += (linearToSrgb(c.r) + linearToSrgb(c.g) + linearToSrgb(c.b)) / 3.0;
    }
    if (m.objectPixels > 0) {
        m.clippedShare = double(clipped) / double(m.objectPixels);
        m.meanLevel = level / double(m.objectPixels);
    }
    return m;
}

AutoExposure autoExposureEv(const std::vector<float>& rgba, glm::vec3 background, Tonemap tonemap) {
    AutoExposure best = measureLook(rgba, background, -kMaxExposureEv, tonemap);
    if (best.objectPixels == 0) return measureLook(rgba, background, 0.0f, tonemap);
    // Both the clipped share and the mean level grow with the exposure: the largest that keeps both
    // within their bounds, to 1/8 EV (a bisection over [-max, +max]).
    float lo = -kMaxExposureEv, hi = kMaxExposureEv;
    auto fits = [&](const AutoExposure& m) { return m.clippedShare <= kAutoExposureClipped && m.meanLevel <= kAutoExposureMeanLevel; };
    const AutoExposure top = measureLook(rgba, background, hi, tonemap);
    if (fits(top)) return top;
    while (hi - lo > 0.125f) {
        const float mid = 0.5f * (lo + hi);
        const AutoExposure m = measureLook(rgba, background, mid, tonemap);
        if (fits(m)) {
            lo = mid;
            best = m;
        } else {
            hi = mid;
        }
    }
    return measureLook(rgba, background, std::floor(lo * 8.0f) / 8.0f, tonemap);
}

void applyImageLook(std::vector<float>& rgba, glm::vec3 background, const ImageLook& look, AutoExposure* chosen) {
    float ev = look.exposureEv;
    if (look.autoExposure) {
        const AutoExposure a = autoExposureEv(rgba, background, look.tonemap);
        ev = a.exposureEv;
        if (chosen) *chosen = a;
    }
    const float gain = std::exp2(ev);
    for (size_t i = 0; i + 3 < rgba.size(); i += 4) {
        if (!isObject(&rgba[i], background)) continue; // the background is a display colour, not radiance
        const glm::vec3 c = looked(&rgba[i], gain, look.tonemap);
        rgba[i] = c.r;
        rgba[i + 1] = c.g;
        rgba[i + 2] = c.b;
    }
}

} // namespace stepmap
