// Writing rendered images: PNG (8-bit sRGB) and EXR (linear half float), via OpenImageIO.
#pragma once

#include <filesystem>
#include <vector>

#include "core/error.h"

namespace stepmap {

// Whether `path`'s extension is one we can write (.png, .exr, in any case).
Status checkImageFormat(const std::filesystem::path& path);
// checkImageFormat, and whether `path`'s folder exists and is writable.
Status checkImagePath(const std::filesystem::path& path);

// Write linear RGBA floats (top row first). PNG is encoded to sRGB with alpha dropped; EXR keeps
// linear RGBA. Encoded in memory and written atomically (scene/atomic_write.h): never half-written.
Status writeImage(const std::filesystem::path& path, const std::vector<float>& rgba, int width, int height);

// Read an image as linear RGBA floats (PNG decoded from sRGB). For tests and the accuracy tools.
Status readImage(const std::filesystem::path& path, std::vector<float>& rgba, int& width, int& height);

// Linear <-> sRGB transfer functions.
float linearToSrgb(float v);
float srgbToLinear(float v);

} // namespace stepmap
