// Errors a user can cause (bad file, bad scene, bad parameter, no device) travel as values.
// Tools turn an Error into one line on stderr and a nonzero exit; nothing here aborts.
#pragma once

#include <cassert>
#include <string>
#include <string_view>
#include <utility>
#include <variant>

namespace stepmap {

// What kind of failure an Error is, for a caller that handles one kind differently.
enum class ErrorKind : unsigned char {
    Other,
    // An allocation failed (gpu/allocation.h): device or host memory, or a Vulkan object. What the
    // caller had before the failed call is intact, so it may keep that and go on.
    OutOfMemory,
};

struct Error {
    std::string message; // what went wrong and where: "scene.json: material.sigma_s: must be >= 0"
    ErrorKind kind = ErrorKind::Other;
};

// A value or an Error. Minimal stand-in for C++23 std::expected.
template <class T> class Expected {
  public:
    Expected(T value) : v_(std::move(value)) {}
    Expected(Error error) : v_(std::move(error)) {}

    bool ok() const { return v_.index() == 0; }
    explicit operator bool() const { return ok(); }

    T& value() & { assert(ok()); return std::get<0>(v_); }
    const T& value() const& { assert(ok()); return std::get<0>(v_); }
    T&& value() && { assert(ok()); return std::get<0>(std::move(v_)); }
    T* operator->() { return &value(); }
    const T* operator->() const { return &value(); }
    T& operator*() & { return value(); }
    const T& operator*() const& { return value(); }

    const Error& error() const { assert(!ok()); return std::get<1>(v_); }

  private:
    std::variant<T, Error> v_;
};

// Expected<void>: success or an Error.
struct Status {
    Status() = default;
    Status(Error e) : error_(std::move(e)), failed_(true) {}
    bool ok() const { return !failed_; }
    explicit operator bool() const { return ok(); }
    Error error() const { return error_; }

  private:
    Error error_;
    bool failed_ = false;
};

inline Error makeError(std::string message) { return Error{std::move(message)}; }
// `error` with `prefix` before its message ("frame 3: "), of the same kind.
inline Error prefixError(std::string prefix, Error error) {
    error.message = std::move(prefix) + error.message;
    return error;
}

// A value as an error message quotes it: in double quotes, control bytes as '?', and at most
// `max` bytes of it ("\"aaaa...\" (110000000 bytes)") so that a huge value cannot make a huge line.
inline std::string excerpt(std::string_view value, size_t max = 48) {
    std::string out = "\"";
    for (size_t i = 0; i < value.size() && i < max; ++i)
        out += static_cast<unsigned char>(value[i]) < 0x20 || value[i] == 0x7f ? '?' : value[i];
    out += value.size() > max ? "...\" (" + std::to_string(value.size()) + " bytes)" : std::string("\"");
    return out;
}

} // namespace stepmap
