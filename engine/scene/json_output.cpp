// JSON outputs (json_output.h).
#include "scene/json_output.h"

#include <charconv>
#include <cmath>

#include "scene/atomic_write.h"

namespace stepmap {

nlohmann::ordered_json jsonNumber(float v) {
    if (!std::isfinite(v)) return nullptr;
    // The float's shortest round-trip digits, held as the double nearest them: the writer prints a
    // double as its shortest round-trip text, so 0.95f comes out as 0.95, where the float's exact
    // binary value as a double would print as 0.949999988079071. Scientific, because the fixed
    // form of a large whole float gives all of its digits (18328731648, not 1.8328732e+10).
    char text[32];
    const std::to_chars_result written = std::to_chars(text, text + sizeof text, v, std::chars_format::scientific);
    double shortest = double(v);
    std::from_chars(text, written.ptr, shortest);
    return shortest;
}

nlohmann::ordered_json jsonNumber(double v) {
    if (!std::isfinite(v)) return nullptr;
    return v;
}

nlohmann::ordered_json jsonNumber(const std::optional<double>& v) { return v ? jsonNumber(*v) : nullptr; }

nlohmann::ordered_json jsonNumbers(glm::vec3 v) { return {jsonNumber(v.x), jsonNumber(v.y), jsonNumber(v.z)}; }

std::string jsonText(const nlohmann::ordered_json& doc) {
    return doc.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n";
}

std::string jsonText(const nlohmann::json& doc) {
    return doc.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

Status writeJsonFile(const std::filesystem::path& path, const nlohmann::ordered_json& doc) {
    const std::string text = jsonText(doc);
    return writeFileAtomically(path, text.data(), text.size());
}

Status writeJsonFile(const std::filesystem::path& path, const nlohmann::json& doc) {
    const std::string text = jsonText(doc);
    return writeFileAtomically(path, text.data(), text.size());
}

} // namespace stepmap
