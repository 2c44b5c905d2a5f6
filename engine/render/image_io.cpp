#include "render/image_io.h"

#include <algorithm>
#include <cmath>
#include <system_error>
#include <unistd.h>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include "scene/atomic_write.h"

namespace stepmap {

namespace {
std::string lowerExtension(const std::filesystem::path& p) {
    std::string e = p.extension().string();
    std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return e;
}
} // namespace

float linearToSrgb(float v) {
    v = std::clamp(v, 0.0f, 1.0f);
    return v <= 0.0031308f ? v * 12.92f : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
}

float srgbToLinear(float v) { return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f); }

Status checkImageFormat(const std::filesystem::path& path) {
    std::string ext = lowerExtension(path);
    if (ext != ".png" && ext != ".exr")
        return makeError(path.string() + ": unsupported image format \"" + ext + "\" (use .png or .exr)");
    return {};
}

Status checkImagePath(const std::filesystem::path& path) {
    if (Status s = checkImageFormat(path); !s) return s;
    std::filesystem::path dir = path.parent_path();
    if (dir.empty()) dir = ".";
    std::error_code ec;
    if (!std::filesystem::is_directory(dir, ec)) return makeError(path.string() + ": the folder " + dir.string() + " does not exist");
    if (access(dir.c_str(), W_OK) != 0) return makeError(path.string() + ": the folder " + dir.string() + " is not writable");
    return {};
}

Status writeImage(const std::filesystem::path& path, const std::vector<float>& rgba, int width, int height) {
    Status s = checkImagePath(path);
    if (!s) return s;
    // Encoded in memory (OpenImageIO picks the format from the name), then written atomically.
    std::vector<unsigned char> encoded;
    OIIO::Filesystem::IOVecOutput memory(encoded);
    auto out = OIIO::ImageOutput::create(path.string(), &memory);
    if (!out) return makeError(path.string() + ": cannot create an image writer: " + OIIO::geterror());
    bool ok;
    if (lowerExtension(path) == ".png") {
        std::vector<unsigned char> pixels(size_t(width) * height * 3);
        for (size_t i = 0; i < size_t(width) * height; ++i)
            for (int c = 0; c < 3; ++c) pixels[i * 3 + c] = (unsigned char)std::lround(linearToSrgb(rgba[i * 4 + c]) * 255.0f);
        OIIO::ImageSpec spec(width, height, 3, OIIO::TypeDesc::UINT8);
        spec.attribute("oiio:ColorSpace", "sRGB");
        ok = out->open(path.string(), spec) && out->write_image(OIIO::TypeDesc::UINT8, pixels.data());
    } else {
        OIIO::ImageSpec spec(width, height, 4, OIIO::TypeDesc::HALF);
        spec.attribute("oiio:ColorSpace", "Linear");
        ok = out->open(path.string(), spec) && out->write_image(OIIO::TypeDesc::FLOAT, rgba.data());
    }
    std::string err = ok ? "" : out->geterror();
    ok = out->close() && ok;
    if (!ok)
        return makeError(path.string() + ": encoding the image failed" +
                         (err.empty() ? std::string() : ": " + err));
    return writeFileAtomically(path, encoded.data(), encoded.size());
}

Status readImage(const std::filesystem::path& path, std::vector<float>& rgba, int& width, int& height) {
    auto in = OIIO::ImageInput::open(path.string());
    if (!in) return makeError(path.string() + ": cannot read image: " + OIIO::geterror());
    const OIIO::ImageSpec& spec = in->spec();
    width = spec.width;
    height = spec.height;
    int channels = spec.nchannels;
    std::vector<float> pixels(size_t(width) * height * channels);
    bool ok = in->read_image(0, 0, 0, channels, OIIO::TypeDesc::FLOAT, pixels.data());
    bool srgb = lowerExtension(path) == ".png";
    in->close();
    if (!ok) return makeError(path.string() + ": cannot decode image");
    rgba.assign(size_t(width) * height * 4, 1.0f);
    for (size_t i = 0; i < size_t(width) * height; ++i)
        for (int c = 0; c < std::min(channels, 4); ++c) {
            float v = pixels[i * channels + c];
            rgba[i * 4 + c] = (srgb && c < 3) ? srgbToLinear(v) : v;
        }
    return {};
}

} // namespace stepmap
