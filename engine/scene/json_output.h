// The JSON files stepmap writes (--dump-grid's grid.json, --dump-scene's scene.json, stepmap-bench
// --json): one rule for numbers and one way to write the file.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

#include "core/error.h"

namespace stepmap {

// A number for a JSON output, which reads back as the same value in the precision it was computed
// in: a float as that float32 (held as the double nearest its shortest round-trip digits, so 0.95f
// is 0.95, not 0.949999988), a double as that double. nlohmann_json prints a double as the shortest
// text that reads back as it nearly always (Grisu2; rarely a few digits more). NaN and the
// infinities, which JSON cannot hold, are null; so is an empty optional.
nlohmann::ordered_json jsonNumber(float v);
nlohmann::ordered_json jsonNumber(double v);
nlohmann::ordered_json jsonNumber(const std::optional<double>& v);
// [x, y, z], each by jsonNumber(float).
nlohmann::ordered_json jsonNumbers(glm::vec3 v);

// The text of `doc`: indented by 2, ended by a newline. A string's bytes that are not UTF-8 (a file
// name may hold any) are written as U+FFFD instead of failing.
std::string jsonText(const nlohmann::ordered_json& doc);
std::string jsonText(const nlohmann::json& doc);

// Writes jsonText(doc) to `path` atomically (scene/atomic_write.h: a temporary file
// beside it, flushed to disk, renamed into place). Errors name the path.
Status writeJsonFile(const std::filesystem::path& path, const nlohmann::ordered_json& doc);
Status writeJsonFile(const std::filesystem::path& path, const nlohmann::json& doc);

} // namespace stepmap
