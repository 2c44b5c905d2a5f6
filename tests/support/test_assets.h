// Where tests find their data. The Stanford scans live in ../shared/assets beside the project (or
// $STEPMAP_ASSETS); tests that need them call STEPMAP_REQUIRE_ASSET, which skips when absent.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

namespace stepmap::test {

inline std::filesystem::path sourceDir() { return std::filesystem::path(STEPMAP_SOURCE_DIR); }

inline std::filesystem::path assetsDir() {
    if (const char* env = std::getenv("STEPMAP_ASSETS")) return env;
    return sourceDir().parent_path() / "shared" / "assets";
}

inline std::filesystem::path assetPath(const std::string& name) { return assetsDir() / name; }

} // namespace stepmap::test

#define STEPMAP_REQUIRE_ASSET(name)                                                                          \
    do {                                                                                                     \
        if (!std::filesystem::exists(::stepmap::test::assetPath(name)))                                      \
            GTEST_SKIP() << "needs " << ::stepmap::test::assetPath(name).string() << " (the shared assets folder)"; \
    } while (0)
