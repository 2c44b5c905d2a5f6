// The JSON outputs' number rule and writer (scene/json_output.h). CPU only.
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>

#include "scene/json_output.h"

namespace stepmap {
namespace {

namespace fs = std::filesystem;

std::string nineDigits(float v) {
    char text[32];
    std::snprintf(text, sizeof text, "%.9g", double(v));
    return text;
}

// The significant digits of a JSON number: "-221843680000000.0" and "0.0625" have 8 and 3.
int significantDigits(const std::string& number) {
    std::string digits;
    for (char c : number.substr(0, number.find_first_of("eE")))
        if (c >= '0' && c <= '9') digits += c;
    const size_t first = digits.find_first_not_of('0'), last = digits.find_last_not_of('0');
    return first == std::string::npos ? 1 : int(last - first + 1);
}

TEST(JsonNumber, AFloatIsWrittenAsItsShortestDecimal) {
    EXPECT_EQ(jsonNumber(0.95f).dump(), "0.95");
    EXPECT_EQ(jsonNumber(0.0625f).dump(), "0.0625");
    EXPECT_EQ(jsonNumber(2.2f).dump(), "2.2");
    EXPECT_EQ(jsonNumber(-0.707106769f).dump(), "-0.70710677");
    EXPECT_EQ(jsonNumber(1e-7f).dump(), "1e-07");
}

TEST(JsonNumber, EveryFloatReadsBackAsItself) {
    std::mt19937 random(27);
    int checked = 0, longer = 0;
    for (int i = 0; i < 200000; ++i) {
        const float v = std::bit_cast<float>(uint32_t(random()));
        if (!std::isfinite(v)) continue;
        const std::string text = jsonNumber(v).dump();
        const float back = std::strtof(text.c_str(), nullptr);
        ASSERT_EQ(std::bit_cast<uint32_t>(back), std::bit_cast<uint32_t>(v)) << text << " for " << nineDigits(v);
        // The 9 significant digits that always round-trip a float, or fewer, but where nlohmann's
        // Grisu2 misses the shortest text for the double (measured: 0.7 % of all floats, 0.09 %
        // of those in [1e-6, 1e6]).
        longer += significantDigits(text) > 9;
        ++checked;
    }
    EXPECT_GT(checked, 190000);
    EXPECT_LT(longer, checked / 100) << longer << " of " << checked << " floats written in more than 9 digits";
}

TEST(JsonNumber, ADoubleIsWrittenAsItsShortestRoundTripDecimal) {
    EXPECT_EQ(jsonNumber(0.1).dump(), "0.1");
    const double third = 1.0 / 3.0;
    EXPECT_EQ(std::strtod(jsonNumber(third).dump().c_str(), nullptr), third);
    EXPECT_EQ(jsonNumber(std::optional<double>(2.5)).dump(), "2.5");
}

TEST(JsonNumber, WhatJsonCannotHoldIsNull) {
    const float inf = std::numeric_limits<float>::infinity();
    EXPECT_TRUE(jsonNumber(std::numeric_limits<float>::quiet_NaN()).is_null());
    EXPECT_TRUE(jsonNumber(inf).is_null());
    EXPECT_TRUE(jsonNumber(-inf).is_null());
    EXPECT_TRUE(jsonNumber(std::numeric_limits<double>::quiet_NaN()).is_null());
    EXPECT_TRUE(jsonNumber(std::numeric_limits<double>::infinity()).is_null());
    EXPECT_TRUE(jsonNumber(std::optional<double>()).is_null());
    EXPECT_TRUE(jsonNumber(std::optional<double>(std::nan(""))).is_null());
    EXPECT_EQ(jsonNumbers(glm::vec3(1.5f, inf, 0.25f)).dump(), "[1.5,null,0.25]");
}

TEST(JsonText, KeepsTheKeysInOrderEscapesStringsAndEndsWithANewline) {
    const nlohmann::ordered_json doc = {{"z", 1}, {"a", "say \"hi\"\\\t"}};
    EXPECT_EQ(jsonText(doc), "{\n  \"z\": 1,\n  \"a\": \"say \\\"hi\\\"\\\\\\t\"\n}\n");
}

TEST(JsonText, BytesThatAreNotUtf8BecomeTheReplacementCharacter) {
    // A file name may hold any bytes; the writer must not throw on them.
    const nlohmann::ordered_json doc = {{"mesh_source", std::string("caf\xe9.glb")}};
    std::string text;
    ASSERT_NO_THROW(text = jsonText(doc));
    EXPECT_NE(text.find("caf\xef\xbf\xbd.glb"), std::string::npos) << text;
    const nlohmann::json sorted = {{"source", std::string("\xff")}};
    ASSERT_NO_THROW(text = jsonText(sorted));
    EXPECT_NE(text.find("\xef\xbf\xbd"), std::string::npos) << text;
}

struct Folder {
    fs::path path = fs::temp_directory_path() / ("stepmap-json-output-" + std::to_string(::getpid()) + "-" +
                                                 ::testing::UnitTest::GetInstance()->current_test_info()->name());
    Folder() {
        fs::remove_all(path);
        fs::create_directories(path);
    }
    ~Folder() {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
};

std::string readText(const fs::path& path) {
    std::ifstream f(path);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
}

TEST(WriteJsonFile, WritesTheTextAtomicallyAndLeavesNothingElse) {
    Folder dir;
    ASSERT_TRUE(writeJsonFile(dir.path / "a.json", nlohmann::ordered_json{{"first", true}}).ok());
    const nlohmann::json second = {{"n", jsonNumber(0.95f)}};
    ASSERT_TRUE(writeJsonFile(dir.path / "a.json", second).ok());
    EXPECT_EQ(readText(dir.path / "a.json"), "{\n  \"n\": 0.95\n}\n");
    int files = 0;
    for ([[maybe_unused]] const auto& entry : fs::directory_iterator(dir.path))
        ++files;
    EXPECT_EQ(files, 1);
}

TEST(WriteJsonFile, AMissingFolderFailsNamingThePath) {
    Folder dir;
    const Status s = writeJsonFile(dir.path / "absent" / "a.json", nlohmann::ordered_json::object());
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.error().message.find("a.json"), std::string::npos) << s.error().message;
    EXPECT_FALSE(fs::exists(dir.path / "absent"));
}

} // namespace
} // namespace stepmap
