// Reading 3D density volumes from NumPy .npy files (npy.h: readNpyVolume). The header is a
// Python dict literal; this parses exactly the subset numpy writes (string, True/False and
// integer-tuple values) and rejects everything else with a message saying where.
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <system_error>
#include <vector>

#include "scene/file_access.h"
#include "scene/npy.h"

namespace stepmap {

namespace {

struct HeaderError {
    std::string problem;
};

// A cursor over the header dict text. Every read is bounds-checked; failures throw HeaderError,
// which parseNpyVolume turns into an Error naming the file.
class HeaderParser {
  public:
    explicit HeaderParser(std::string_view text) : text_(text) {}

    void skipSpace() {
        while (pos_ < text_.size() &&
               (text_[pos_] == ' ' || text_[pos_] == '\t' || text_[pos_] == '\n' || text_[pos_] == '\r'))
            ++pos_;
    }
    bool atEnd() const { return pos_ >= text_.size(); }
    char peek() const { return atEnd() ? '\0' : text_[pos_]; }
    void expect(char c, const char* what) {
        skipSpace();
        if (peek() != c) fail(std::string("expected '") + c + "' " + what);
        ++pos_;
    }
    bool accept(char c) {
        skipSpace();
        if (peek() != c) return false;
        ++pos_;
        return true;
    }
    std::string string(const char* what) {
        skipSpace();
        const char quote = peek();
        if (quote != '\'' && quote != '"') fail(std::string("expected a quoted string for ") + what);
        const size_t start = ++pos_;
        while (!atEnd() && text_[pos_] != quote) {
            if (text_[pos_] == '\\') fail(std::string("escapes in strings are not supported (") + what + ")");
            ++pos_;
        }
        if (atEnd()) fail(std::string("unterminated string for ") + what);
        return std::string(text_.substr(start, pos_++ - start));
    }
    bool boolean(const char* what) {
        skipSpace();
        for (const char* word : {"True", "False"}) {
            const size_t n = std::strlen(word);
            if (text_.substr(pos_, n) == word) {
                pos_ += n;
                return word[0] == 'T';
            }
        }
        fail(std::string("expected True or False for ") + what);
    }
    // A tuple of non-negative integers: "()", "(4,)", "(4, 5, 6)" (trailing comma allowed).
    std::vector<uint64_t> tuple(const char* what) {
        expect('(', (std::string("to open the tuple of ") + what).c_str());
        std::vector<uint64_t> items;
        while (!accept(')')) {
            if (!items.empty()) {
                expect(',', (std::string("between the entries of ") + what).c_str());
                if (accept(')')) break;
            }
            skipSpace();
            if (!(peek() >= '0' && peek() <= '9'))
                fail(std::string("expected a non-negative integer in ") + what);
            uint64_t v = 0;
            while (peek() >= '0' && peek() <= '9') {
                if (v > (uint64_t(1) << 40)) fail(std::string("an entry of ") + what + " is too large");
                v = v * 10 + uint64_t(peek() - '0');
                ++pos_;
            }
            if (peek() == 'L') ++pos_; // Python 2's long suffix
            items.push_back(v);
            if (items.size() > 32) fail(std::string(what) + " has more than 32 entries");
        }
        return items;
    }
    [[noreturn]] void fail(const std::string& problem) const {
        throw HeaderError{"header: " + problem + " (at byte " + std::to_string(pos_) + " of the header)"};
    }

  private:
    std::string_view text_;
    size_t pos_ = 0;
};

struct Dtype {
    char kind = 0; // 'f' or 'u'
    int size = 0;  // bytes per value
    bool bigEndian = false;
};

bool parseDescr(const std::string& descr, Dtype& d) {
    std::string rest = descr;
    if (!rest.empty() && (rest[0] == '<' || rest[0] == '>' || rest[0] == '|' || rest[0] == '=')) {
        d.bigEndian = rest[0] == '>';
        rest = rest.substr(1);
    }
    if (rest == "f4")
        d = {'f', 4, d.bigEndian};
    else if (rest == "f8")
        d = {'f', 8, d.bigEndian};
    else if (rest == "f2")
        d = {'f', 2, d.bigEndian};
    else if (rest == "u1")
        d = {'u', 1, false};
    else
        return false;
    return true;
}

float halfToFloat(uint16_t h) {
    const uint32_t sign = uint32_t(h >> 15) << 31;
    const int exponent = (h >> 10) & 0x1f;
    const uint32_t mantissa = h & 0x3ffu;
    float magnitude;
    if (exponent == 0)
        magnitude = std::ldexp(float(mantissa), -24); // zero and subnormals
    else if (exponent == 31)
        magnitude =
            mantissa ? std::numeric_limits<float>::quiet_NaN() : std::numeric_limits<float>::infinity();
    else
        magnitude = std::ldexp(float(mantissa | 0x400u), exponent - 25);
    return sign ? -magnitude : magnitude;
}

// Value i of the data, as float.
float valueAt(const uint8_t* data, size_t i, const Dtype& d) {
    uint8_t b[8];
    std::memcpy(b, data + i * size_t(d.size), size_t(d.size));
    if (d.bigEndian != (std::endian::native == std::endian::big))
        for (int k = 0; k < d.size / 2; ++k)
            std::swap(b[k], b[d.size - 1 - k]);
    switch (d.size) {
    case 1:
        return float(b[0]);
    case 2: {
        uint16_t h;
        std::memcpy(&h, b, 2);
        return halfToFloat(h);
    }
    case 4: {
        float f;
        std::memcpy(&f, b, 4);
        return f;
    }
    default: {
        double v;
        std::memcpy(&v, b, 8);
        return float(v); // a finite double beyond float's range becomes inf and is rejected
    }
    }
}

std::string shapeText(const std::vector<uint64_t>& shape) {
    std::string s = "(";
    for (size_t i = 0; i < shape.size(); ++i)
        s += (i ? ", " : "") + std::to_string(shape[i]);
    return s + (shape.size() == 1 ? ",)" : ")");
}

} // namespace

Expected<NpyVolume> parseNpyVolume(const uint8_t* bytes, size_t size, const std::string& name) {
    auto error = [&](const std::string& problem) { return makeError(name + ": " + problem); };
    static const char kMagic[] = "\x93NUMPY";
    if (size < 10 || std::memcmp(bytes, kMagic, 6) != 0)
        return error(size == 0 ? "file is empty" : "not a .npy file (it does not start with \\x93NUMPY)");
    const int major = bytes[6], minor = bytes[7];
    size_t headerStart = 0, headerLength = 0;
    if (major == 1) {
        headerStart = 10;
        headerLength = size_t(bytes[8]) | size_t(bytes[9]) << 8;
    } else if (major == 2 || major == 3) {
        if (size < 12) return error("truncated: the file ends inside the header length");
        headerStart = 12;
        headerLength =
            size_t(bytes[8]) | size_t(bytes[9]) << 8 | size_t(bytes[10]) << 16 | size_t(bytes[11]) << 24;
    } else {
        return error("unsupported .npy format version " + std::to_string(major) + "." +
                     std::to_string(minor) + " (expected 1.0, 2.0 or 3.0)");
    }
    if (headerLength > size - headerStart)
        return error("truncated: the header says it is " + std::to_string(headerLength) +
                     " bytes, the file has " + std::to_string(size - headerStart) +
                     " after the header length");

    std::string descr;
    bool fortranOrder = false;
    std::vector<uint64_t> shape;
    try {
        HeaderParser p(std::string_view(reinterpret_cast<const char*>(bytes) + headerStart, headerLength));
        bool seenDescr = false, seenOrder = false, seenShape = false;
        p.expect('{', "at the start of the header dict");
        while (!p.accept('}')) {
            std::string key = p.string("a key");
            p.expect(':', ("after the key '" + key + "'").c_str());
            bool* seen = nullptr;
            if (key == "descr") {
                p.skipSpace();
                if (p.peek() == '[') p.fail("descr is a list: structured dtypes are not supported");
                descr = p.string("descr");
                seen = &seenDescr;
            } else if (key == "fortran_order") {
                fortranOrder = p.boolean("fortran_order");
                seen = &seenOrder;
            } else if (key == "shape") {
                shape = p.tuple("shape");
                seen = &seenShape;
            } else {
                p.fail("unknown key '" + key + "' (expected descr, fortran_order and shape)");
            }
            if (*seen) p.fail("duplicate key '" + key + "'");
            *seen = true;
            if (!p.accept(',')) {
                p.expect('}', "or ',' after a value");
                break;
            }
        }
        p.skipSpace();
        if (!p.atEnd()) p.fail("unexpected text after the dict");
        if (!seenDescr) p.fail("the key 'descr' is missing");
        if (!seenOrder) p.fail("the key 'fortran_order' is missing");
        if (!seenShape) p.fail("the key 'shape' is missing");
    } catch (const HeaderError& e) {
        return error(e.problem);
    }

    Dtype dtype;
    if (!parseDescr(descr, dtype))
        return error(
            "dtype '" + descr +
            "' is not supported (expected float32 '<f4', float64 '<f8', float16 '<f2' or uint8 '|u1')");
    if (fortranOrder)
        return error("Fortran order is not supported: save a C-ordered array (np.save(path, "
                     "np.ascontiguousarray(a)))");
    if (shape.size() != 3)
        return error("shape " + shapeText(shape) + " has " + std::to_string(shape.size()) +
                     " dimensions, expected 3 (z, y, x)");
    for (uint64_t n : shape)
        if (n < 2 || n > uint64_t(kNpyMaxSamplesPerAxis))
            return error("shape " + shapeText(shape) + ": every axis needs 2 to " +
                         std::to_string(kNpyMaxSamplesPerAxis) + " samples");
    const size_t count = size_t(shape[0] * shape[1] * shape[2]);
    if (count > kNpyMaxValues)
        return error("shape " + shapeText(shape) + " has " + std::to_string(count) +
                     " values, more than the " + std::to_string(kNpyMaxValues) + " accepted");
    const size_t dataStart = headerStart + headerLength;
    const size_t have = size - dataStart, need = count * size_t(dtype.size);
    if (have != need)
        return error(std::string(have < need ? "truncated: " : "wrong size: ") + "the data is " +
                     std::to_string(have) + " bytes, shape " + shapeText(shape) + " of '" + descr +
                     "' needs " + std::to_string(need));

    NpyVolume volume;
    volume.dims = glm::ivec3(int(shape[2]), int(shape[1]), int(shape[0]));
    volume.dtype = descr;
    volume.values.resize(count);
    const uint8_t* data = bytes + dataStart;
    for (size_t i = 0; i < count; ++i) {
        const float v = valueAt(data, i, dtype);
        if (!std::isfinite(v) || v < 0.0f) {
            const size_t x = i % shape[2], y = i / shape[2] % shape[1], z = i / (shape[2] * shape[1]);
            std::string where =
                "value at [" + std::to_string(z) + ", " + std::to_string(y) + ", " + std::to_string(x) + "]";
            if (std::isnan(v)) return error(where + " is NaN: densities must be finite");
            if (!std::isfinite(v))
                return error(where + " is " + (v > 0 ? "inf" : "-inf") +
                             (dtype.size == 8 ? " (or beyond float32's range)" : "") +
                             ": densities must be finite");
            return error(where + " is " + std::to_string(v) + ": densities must be >= 0");
        }
        volume.values[i] = v;
    }
    return volume;
}

Expected<NpyVolume> readNpyVolume(const std::filesystem::path& path) {
    namespace fs = std::filesystem;
    const std::string name = path.string();
    std::error_code ec;
    if (fs::is_directory(path, ec)) return makeError(name + ": is a folder, not a .npy file");
    const uint64_t largest = (uint64_t(1) << 20) + uint64_t(kNpyMaxValues) * 8; // 1 MiB for the header
    Expected<std::vector<unsigned char>> read = readRegularFile(path, largest, ".npy volume");
    if (!read) return read.error();
    const std::vector<unsigned char>& bytes = *read;
    return parseNpyVolume(bytes.data(), bytes.size(), name);
}

} // namespace stepmap
