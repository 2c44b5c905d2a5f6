// Where tests find their data. The Stanford scans and the deforming glTF samples live in the
// repository's assets/ (or $STEPMAP_ASSETS); tests that need them call STEPMAP_REQUIRE_ASSET, which
// fails when one is missing (they are committed, so a missing one is a broken checkout).
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

namespace stepmap::test {

inline std::filesystem::path sourceDir() { return std::filesystem::path(STEPMAP_SOURCE_DIR); }

inline std::filesystem::path assetsDir() {
    if (const char* env = std::getenv("STEPMAP_ASSETS"); env && *env) return env;
    return sourceDir() / "assets";
}

inline std::filesystem::path assetPath(const std::string& name) { return assetsDir() / name; }

} // namespace stepmap::test

#define STEPMAP_REQUIRE_ASSET(name)                                                                          \
    do {                                                                                                     \
        if (!std::filesystem::exists(::stepmap::test::assetPath(name)))                                      \
            FAIL() << "needs " << ::stepmap::test::assetPath(name).string() << " (the repo's assets/)";      \
    } while (0)
