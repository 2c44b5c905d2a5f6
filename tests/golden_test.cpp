// Whole-image regression: every scene in tests/golden/scenes.txt rendered at 256x256 against its
// golden PNG. Metric and tolerance: tests/golden/README.md.
#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "gpu_fixture.h"
#include "image_compare.h"
#include "render/image_io.h"
#include "render/renderer.h"
#include "scene/scene.h"
#include "test_assets.h"

namespace {

using namespace stepmap;

std::vector<std::string> goldenScenes() {
    std::vector<std::string> names;
    std::ifstream in(test::sourceDir() / "tests/golden/scenes.txt");
    std::string line;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#') continue;
        names.push_back(line.substr(0, line.rfind(".json")));
    }
    return names;
}

class GoldenImage : public test::GpuParamTest<std::string> {};

TEST_P(GoldenImage, MatchesWithinTolerance) {
    const std::string name = GetParam();
    auto scenePath = test::sourceDir() / "tests/data/scenes" / (name + ".json");
    auto scene = loadSceneFile(scenePath);
    ASSERT_TRUE(scene.ok()) << scene.error().message;
    scene->imageSize = {256, 256};

    auto renderer = Renderer::create(ctx(), *scene, {});
    ASSERT_TRUE(renderer.ok()) << renderer.error().message;
    ASSERT_TRUE((*renderer)->renderFrame().ok());
    std::vector<float> rendered;
    ASSERT_TRUE((*renderer)->readImage(rendered).ok());

    std::vector<float> golden;
    int w = 0, h = 0;
    Status read = readImage(test::sourceDir() / "tests/golden" / (name + ".png"), golden, w, h);
    ASSERT_TRUE(read.ok()) << read.error().message << " (create it with tools/update-goldens.sh " << name << ")";
    ASSERT_EQ(w, 256);
    ASSERT_EQ(h, 256);

    // Compare as 8-bit sRGB, the way the PNG stores it.
    ASSERT_EQ(rendered.size(), golden.size());
    const test::ImageDifference d = test::srgbDifference(rendered, golden);
    EXPECT_LE(d.rmse, test::kMaxRmse) << name << ": RMSE " << d.rmse;
    EXPECT_LE(d.badShare, test::kMaxBadShare) << name << ": " << d.badPixels << " pixels differ by more than " << test::kBadPixel;
    RecordProperty("rmse", std::to_string(d.rmse));
}

INSTANTIATE_TEST_SUITE_P(Scenes, GoldenImage, ::testing::ValuesIn(goldenScenes()),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

} // namespace
