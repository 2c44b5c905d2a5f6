// The golden images' metric (tests/golden/README.md): two RGBA float images of the same size
// compared as 8-bit sRGB values scaled to [0, 1], RGB only.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "render/image_io.h"

namespace stepmap::test {

struct ImageDifference {
    double rmse = 0.0;      // root-mean-square difference over every pixel and channel
    double badShare = 0.0;  // share of the pixels that differ by more than kBadPixel in a channel
    size_t badPixels = 0;
};

// The golden test's bounds: rmse at most kMaxRmse, badShare at most kMaxBadShare.
inline constexpr double kMaxRmse = 0.01;
inline constexpr float kBadPixel = 0.05f;
inline constexpr double kMaxBadShare = 0.005;

inline ImageDifference srgbDifference(const std::vector<float>& a, const std::vector<float>& b) {
    ImageDifference d;
    const size_t pixels = std::min(a.size(), b.size()) / 4;
    if (pixels == 0) return d;
    double sumSquares = 0.0;
    for (size_t i = 0; i < pixels; ++i) {
        bool pixelBad = false;
        for (int c = 0; c < 3; ++c) {
            float x = std::round(linearToSrgb(a[i * 4 + c]) * 255.0f) / 255.0f;
            float y = std::round(linearToSrgb(b[i * 4 + c]) * 255.0f) / 255.0f;
            float e = x - y;
            sumSquares += double(e) * e;
            pixelBad |= std::fabs(e) > kBadPixel;
        }
        d.badPixels += pixelBad ? 1 : 0;
    }
    d.rmse = std::sqrt(sumSquares / double(pixels * 3));
    d.badShare = double(d.badPixels) / double(pixels);
    return d;
}

} // namespace stepmap::test
